"""ruff is clean on the whole tree (configuration in pyproject.toml). Run as a test so that the
README's one test command, which .ci/run calls, is also the lint gate."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_ruff_is_clean():
    try:
        import ruff  # noqa: F401  (a test requirement: setup.cfg [test])
    except ImportError:
        if shutil.which("ruff") is None:
            pytest.fail("ruff is a test requirement (pip install -e '.[test]')")
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--output-format", "concise", "."], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-1000:]
