"""Write a whole folder, then swap it in: the report is built in ``.<name>.partial-<pid>`` next to
the output folder and replaces it by two renames once complete. A run killed at any moment leaves
the old report whole (or, between the two renames, under ``.<name>.old-<pid>`` with no report at
the output path); never a mixture of old and new files. Partial folders of runs that are no
longer alive are removed by the next run."""
from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

REPORT_FILES = ("index.html", "results.json")  # what makes an existing folder a report we may replace


def is_replaceable(folder: Path) -> bool:
    """True if `folder` does not exist, is empty, or holds a shimmy report."""
    folder = Path(folder)
    if not folder.exists():
        return True
    if not folder.is_dir():
        return False
    return not any(folder.iterdir()) or all((folder / f).is_file() for f in REPORT_FILES)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def _remove_stale(parent: Path, name: str) -> None:
    for kind in ("partial", "old"):
        for path in parent.glob(f".{name}.{kind}-*"):
            pid = path.name.rsplit("-", 1)[-1]
            if pid.isdigit() and not _alive(int(pid)) and path.is_dir():
                shutil.rmtree(path, ignore_errors=True)


@contextlib.contextmanager
def staged_folder(out_dir):
    """Yields the staging folder; on normal exit it replaces `out_dir`, on an exception it is removed."""
    final = Path(out_dir).resolve()
    if not is_replaceable(final):
        raise FileExistsError(f"{out_dir}: exists and is not a shimmy report (no {' and '.join(REPORT_FILES)}); "
                              "choose a new folder or an old report's")
    final.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale(final.parent, final.name)
    work = final.parent / f".{final.name}.partial-{os.getpid()}"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir()
    try:
        yield work
        old = final.parent / f".{final.name}.old-{os.getpid()}"
        if final.exists():
            os.rename(final, old)
        os.rename(work, final)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
