"""The repository carries everything it needs: no tracked file names a path outside it or of a machine."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# What a user's clone cannot have: the development machine's folders, a sibling `shared` folder,
# home directories and virtual environments of one machine.
FORBIDDEN = re.compile(r"(/work/|\.\./shared|\bshared/reference\b|/root/|/home/[a-z]|\.?venv/bin/python)")


def _tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             cwd=ROOT, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: nothing to scan")  # an sdist or wheel has no .git
    return [ROOT / name for name in out.decode().split("\0") if name]


def test_no_file_names_a_machine_path_or_a_folder_outside_the_repository():
    offenders = []
    for path in _tracked_files():
        if not path.is_file() or path.name == Path(__file__).name:
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # binary files (figures) carry no paths
        rel = path.relative_to(ROOT).as_posix()
        offenders += [f"{rel}:{number}: {line.strip()[:120]}"
                      for number, line in enumerate(text.splitlines(), 1) if FORBIDDEN.search(line)]
    assert not offenders, "paths outside the repository:\n" + "\n".join(offenders)


def test_the_scanner_sees_a_machine_path():
    # the pattern must catch what it is meant to catch, or the test above could never fail
    for bad in ('REF = Path("/work/shared/reference/x.json")', 'p = root / "../shared/x"', "/root/.cache/x",
                "/home/alice/venv/bin/python run.py"):
        assert FORBIDDEN.search(bad), bad
    assert not FORBIDDEN.search('Path(__file__).parents[1] / "data" / "meijaard2007_benchmark.json"')


def test_test_references_are_in_the_repository():
    assert (ROOT / "tests" / "data" / "meijaard2007_benchmark.json").is_file()
    assert (ROOT / "analysis" / "data" / "tomiati2018_targets.json").is_file()
