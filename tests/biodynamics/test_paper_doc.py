"""The runnable example in docs/paper-reproduction.md runs and prints the documented figures."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "paper-reproduction.md"


def test_doc_example_runs(capsys: pytest.CaptureFixture[str]) -> None:
    text = DOC.read_text(encoding="utf-8")
    (block,) = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    exec(compile(block, str(DOC), "exec"), {})
    out = capsys.readouterr().out
    assert "5-DOF upper-arm peak 3.719 m/s^2, rest (2 %) at 0.224 s" in out
    assert "4-DOF upper-arm peak 3.719 m/s^2" in out
    # the table in the doc states the same numbers
    assert "| 5-DOF peak acceleration | about 3.7 m/s^2 (Fig. 3a, 3b) | 3.719 m/s^2 at 7.1 ms |" in text
