"""The console script exists and answers --version."""

import subprocess
import sys

from havlab import __version__


def test_version() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "havlab.cli", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == f"havlab {__version__}"
