"""Reading TOML input files (bike and scenario files) with one-line errors, and the older names of
the atomic writer (`bikes.atomic_files` is the one implementation: mode 0644, temp file + rename)."""
from __future__ import annotations

from pathlib import Path

from bikes.atomic_files import write_bytes, write_text

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib


def atomic_write_bytes(path, data: bytes) -> None:
    write_bytes(path, data)


def atomic_write_text(path, text: str) -> None:
    write_text(path, text)


def read_toml(path, error: type[Exception]) -> dict:
    """The parsed TOML file at `path`; an unreadable, binary or malformed file raises `error` with
    one line naming it."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or type(exc).__name__}); a readable TOML file") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not a text file (not UTF-8); a TOML file") from None
    if "\x00" in text:
        raise error(f"{path}: not a text file (it holds NUL bytes); a TOML file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML ({' '.join(str(exc).split())}); "
                    "see the shipped files for the format") from None
