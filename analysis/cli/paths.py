"""Output paths, checked before any work (issue 16.2): an option declared with `output_option`
is checked by the entry point before the command runs, so a path that cannot be written fails in
a second, with one line, not after an hour of computation, and nothing is created first.

    file    a file to write (--plot, --out FILE.toml): its folder exists and is writable, the path
            itself is not a folder
    folder  a folder to write into (--out DIR): an existing writable folder, or a new one in an
            existing writable folder
    store   a results store to append to (--store FILE.jsonl): like file, and readable if it exists
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from analysis.cli.errors import UsageError

KINDS = ("file", "folder", "store")
_ALLOWED = {"file": "a file path in an existing folder you can write to",
            "folder": "a folder you can write to, or a new one in an existing folder you can write to",
            "store": "a file path in an existing folder you can write to"}


def output_option(parser, flag: str, kind: str, **kwargs):
    """`parser.add_argument(flag, **kwargs)` for an output path of `kind` (see the module doc)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    action = parser.add_argument(flag, **kwargs)
    action.output_kind = kind
    return action


def _probe(folder: Path) -> str | None:
    """None if a file can be created in `folder` (tried and removed at once), else why not. The
    try is the only sure test: root passes every permission check, a read-only mount refuses."""
    try:
        fd, name = tempfile.mkstemp(dir=folder, prefix=".shimmy-probe-")
    except OSError as exc:
        return exc.strerror or type(exc).__name__
    os.close(fd)
    os.unlink(name)
    return None


def check_output(field: str, path: str, kind: str) -> None:
    """A UsageError naming `field` unless `path` can be written as an output of `kind`."""
    allowed = _ALLOWED[kind]
    if not str(path).strip():
        raise UsageError(field, "empty path", allowed)
    p = Path(path)
    if kind == "folder":
        if p.exists() and not p.is_dir():
            raise UsageError(field, f"{path} is a file, not a folder", allowed)
        folder = p if p.exists() else p.parent
    else:
        if p.is_dir():
            raise UsageError(field, f"{path} is a folder", allowed)
        if p.exists() and not os.access(p, os.R_OK | os.W_OK):
            raise UsageError(field, f"{path}: permission denied", allowed)
        folder = p.parent
    folder = folder if str(folder) else Path(".")
    if not folder.exists():
        above = next((a for a in folder.parents if a.exists()), None)
        if above is not None and not above.is_dir():
            raise UsageError(field, f"{above} is a file, not a folder", allowed)
        raise UsageError(field, f"folder {folder} does not exist", allowed)
    if not folder.is_dir():
        raise UsageError(field, f"{folder} is a file, not a folder", allowed)
    why = _probe(folder)
    if why is not None:
        raise UsageError(field, f"cannot write in {folder} ({why})", allowed)


def check_outputs(args) -> None:
    """Every output option of the command `args` belongs to (`args._parser`), as declared."""
    parser = getattr(args, "_parser", None)
    for action in getattr(parser, "_actions", ()):
        kind = getattr(action, "output_kind", None)
        value = getattr(args, action.dest, None) if kind else None
        if value is not None:
            check_output(action.option_strings[0] if action.option_strings else action.dest, value, kind)
