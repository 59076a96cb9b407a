"""The analysis benchmark still runs and agrees with its scipy reference (smoke mode: a few seconds of data)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_analysis.py"


@pytest.mark.slow  # four child processes (each imports scipy): ~6 s on an idle 2-core machine
def test_bench_analysis_smoke(capsys: pytest.CaptureFixture[str]) -> None:
    spec = importlib.util.spec_from_file_location("bench_analysis", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--smoke"]) == 0  # nonzero when HAVlab's figures differ from the reference's
    out = capsys.readouterr().out
    for line in ("benchmark 4", "time [s]", "peak memory above samples", "agreement", "scaling"):
        assert line in out
