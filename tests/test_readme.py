"""The README's library example runs and its stated figure holds."""

from __future__ import annotations

import re
from pathlib import Path

from numpy.testing import assert_allclose

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(real_data: Path) -> None:
    (code,) = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    code = "\n".join(line[2:] if line.startswith("  ") else line for line in code.splitlines())
    lvm = real_data / "lvm" / "lvm_read__long_single_header_multi_ch.lvm"
    ns: dict[str, object] = {}
    exec(compile(code.replace('"ride.lvm"', repr(str(lvm))), "README.md", "exec"), ns)
    assert_allclose(ns["r"].metrics[0].peak_acceleration_m_per_s2, 3.719, atol=1e-3)  # the comment's figure
    m_1 = next(c for c in ns["a"].channels if c.name == "m_1")
    # SOURCES.md: m_1 mean 0.2306, std 0.171 m/s^2, so RMS = sqrt(mean^2 + std^2)
    assert_allclose(m_1.rms_m_per_s2, (0.2306**2 + 0.171**2) ** 0.5, rtol=5e-3)
