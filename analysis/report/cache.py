"""The report's results cache: what a section computed (its text, tables, figures and numbers),
stored under a key that hashes everything the result depends on.

Key: the entry format, the code version (a hash of every source and data file of shimmy's four
packages, so any change of the code invalidates every entry), the numerical libraries' versions,
the bike's parameter values (`analysis.sweep.tasks.bike_fingerprint`), the report mode and the
section. Entries live in ``$SHIMMY_CACHE_DIR/report`` (default ``~/.cache/shimmy/report``), one JSON
file each, written atomically. An entry is used only if it parses, names this format and this key,
and its payload matches its SHA-256: anything else (a truncated file, a file of another version or
another bike copied in) is ignored and recomputed, never trusted.
"""
from __future__ import annotations

import base64
import hashlib
import json
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from analysis.json_data import to_json_data, write_json

FORMAT = "shimmy-report-cache/1"
PACKAGES = ("tyres", "bikes", "scenarios", "analysis")
SOURCE_SUFFIXES = (".py", ".toml", ".json", ".j2")
LIBRARIES = ("numpy", "scipy", "sympy", "exudyn", "cyrk", "numba", "matplotlib")


@lru_cache(maxsize=1)
def code_version() -> str:
    """SHA-256 (hex, 16 characters) of every source and data file of the four packages."""
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*")):
            if path.suffix in SOURCE_SUFFIXES and "__pycache__" not in path.parts and path.is_file():
                h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def _library_versions() -> dict:
    out = {}
    for name in LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def default_cache_dir() -> Path:
    """``report`` under shimmy's cache folder ($SHIMMY_CACHE_DIR, else ~/.cache/shimmy)."""
    from bikes.derivation import _cache_dir  # the one definition of shimmy's cache folder

    return _cache_dir() / "report"


def _digest(payload) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


class ResultsCache:
    """Entries of one report run (one bike, one mode). `root=None`: the default folder;
    `enabled=False`: every lookup misses and nothing is stored."""

    def __init__(self, bike, mode: str, root: Path | None = None, enabled: bool = True):
        from analysis.sweep.tasks import bike_fingerprint

        self.root = Path(root) if root is not None else default_cache_dir()
        self.enabled = enabled
        self._identity = {"format": FORMAT, "code": code_version(), "libraries": _library_versions(),
                          "bike": bike_fingerprint(bike)["sha"], "mode": mode}
        self.ignored: list[str] = []  # why entries were not trusted (for the report's record)

    def key(self, section: str) -> str:
        return _digest({**self._identity, "section": section})[:24]

    def path(self, section: str) -> Path:
        return self.root / f"{section}-{self.key(section)}.json"

    def load(self, section: str) -> dict | None:
        """The payload stored for `section`, or None (no entry, or one that is not to be trusted)."""
        if not self.enabled:
            return None
        path = self.path(section)
        if not path.exists():
            return None
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
            ok = (entry.get("format") == FORMAT and entry.get("key") == self.key(section)
                  and entry.get("section") == section and entry.get("payload_sha256") == _digest(entry["payload"]))
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            ok = False
        if not ok:
            self.ignored.append(section)
            return None
        return entry["payload"]

    def store(self, section: str, payload: dict) -> None:
        if not self.enabled:
            return
        payload = to_json_data(payload, default=str)
        try:
            write_json(self.path(section), {"format": FORMAT, "key": self.key(section), "section": section,
                                            "payload_sha256": _digest(payload), "payload": payload}, indent=None)
        except OSError:  # a read-only or full cache folder costs the next run time, not this report
            pass


def encode_files(folder: Path, relative_paths) -> dict:
    """{relative path: base64 of the file} for the figures of a section."""
    return {rel: base64.b64encode((Path(folder) / rel).read_bytes()).decode("ascii") for rel in relative_paths}


def decode_files(folder: Path, files: dict) -> None:
    from bikes.atomic_files import write_bytes

    for rel, data in files.items():
        write_bytes(Path(folder) / rel, base64.b64decode(data))
