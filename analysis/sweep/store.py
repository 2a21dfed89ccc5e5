"""The results store: one JSON line per finished point, appended and fsync'ed as soon as it is known.

Line format (one JSON object, keys):

    key            stable hash of (task name, task version, task config, point), see `point_key`
    task, version  the task's name and version
    point          the point {name: value}
    status         "ok" (task returned), "failed" (the task reported a failure: solver failure, fall,
                   ... via `PointFailure`), "error" (the task raised, or its worker was lost)
    result         the task's JSON dict ("ok"), or the partial result of a failure, else null
    error          null, or {"type", "message"[, "traceback"]}
    worker_time_s  time spent in the task on the worker
    worker         "host:pid" of the worker
    finished_utc   ISO time the main process recorded the line

Only the sweep's main process writes. A line is written whole, flushed and fsync'ed before the point
counts as done, so after any crash every line but possibly a torn last one is complete. Reading skips
a torn last line (no newline, or not JSON); opening for append first cuts such a tail off, so the
next line starts on a fresh line. A later line for a key supersedes an earlier one (a retried error).

Every line is checked when it is read (`check_record`: the keys above, their types, a known
status); a damaged line (edited by hand, binary junk, another program's JSON) is skipped and listed
in `damaged` as (line number, what is wrong), so a resumed sweep recomputes its point and says
which lines it skipped.
"""
from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from typing import Iterator

from bikes.status import OK, POINT_STATUSES

try:
    import fcntl
except ImportError:  # pragma: no cover - not on POSIX
    fcntl = None


class StoreBusyError(RuntimeError):
    """Another sweep holds the store open for writing."""


def check_record(rec) -> str | None:
    """None if `rec` is a valid store record, else what is wrong with it (one phrase)."""
    if not isinstance(rec, dict):
        return f"not a JSON object but {type(rec).__name__}"
    for key, kinds, what in (("key", str, "text"), ("task", str, "text"), ("version", str, "text"),
                             ("point", dict, "an object")):
        if not isinstance(rec.get(key), kinds) or (kinds is str and not rec[key]):
            return f"{key!r} is {'missing' if key not in rec else repr(rec[key])[:40]}, not {what}"
    status = rec.get("status")
    if status not in POINT_STATUSES:
        return f"'status' is {'missing' if 'status' not in rec else repr(status)[:40]}, not one of " \
               f"{', '.join(POINT_STATUSES)}"
    result, error = rec.get("result"), rec.get("error")
    if status == OK and not isinstance(result, dict):
        return "'result' of an ok record is not an object"
    if result is not None and not isinstance(result, dict):
        return "'result' is neither an object nor null"
    if status != OK and not (isinstance(error, dict) and isinstance(error.get("message", ""), str)):
        return f"'error' of a {status} record is not an object with a message"
    t = rec.get("worker_time_s")
    if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float))):
        return "'worker_time_s' is not a number"
    return None


def _parse_lines(data: bytes) -> tuple[list[dict], list[tuple[int, str]], int]:
    """(valid records, damaged complete lines as (line number, what is wrong), byte length of the
    intact prefix: up to the last newline)."""
    records, damaged = [], []
    good_end = pos = 0
    line_no = 0
    while pos < len(data):
        nl = data.find(b"\n", pos)
        if nl < 0:  # torn last line: no newline
            break
        line_no += 1
        line = data[pos:nl].strip()
        pos = good_end = nl + 1
        if not line:
            continue
        try:
            rec = json.loads(line)
        except (ValueError, UnicodeDecodeError):
            damaged.append((line_no, "not JSON"))
            continue
        why = check_record(rec)
        if why is None:
            records.append(rec)
        else:
            damaged.append((line_no, why))
    return records, damaged, good_end


def describe_damage(path, damaged: list[tuple[int, str]], limit: int = 3) -> str:
    """'map.jsonl: skipped 2 damaged lines: 3 (not JSON), 7 ('status' is 'banana', ...)'."""
    shown = ", ".join(f"{n} ({why})" for n, why in damaged[:limit])
    more = f", and {len(damaged) - limit} more" if len(damaged) > limit else ""
    return f"{path}: skipped {len(damaged)} damaged line{'s' if len(damaged) > 1 else ''}: {shown}{more}"


class MemoryStore:
    """A store that keeps the records in memory only (nothing survives the process)."""

    path = None

    def __init__(self):
        self._records: dict[str, dict] = {}
        self.damaged: list[tuple[int, str]] = []  # (line number, what is wrong) of the last read

    @property
    def bad_lines(self) -> int:
        return len(self.damaged)

    def load(self) -> dict[str, dict]:
        return dict(self._records)

    def open(self) -> None:
        pass

    def append(self, record: dict) -> None:
        self._records[record["key"]] = record

    def close(self) -> None:
        pass

    def __enter__(self):
        self.open()
        return self

    def __exit__(self, *exc):
        self.close()


class JsonlStore(MemoryStore):
    """The JSON-lines file at `path` (created with its folder when missing)."""

    def __init__(self, path: str | os.PathLike):
        super().__init__()
        self.path = Path(path)
        self._fh = None

    # -- reading ---------------------------------------------------------------------------
    def iter_records(self) -> Iterator[dict]:
        """Every intact record in file order (a torn last line is skipped)."""
        if not self.path.exists():
            return iter(())
        data = self.path.read_bytes()
        records, damaged, _ = _parse_lines(data)
        if damaged:
            warnings.warn(describe_damage(self.path, damaged), RuntimeWarning, stacklevel=2)
        self.damaged = damaged
        return iter(records)

    def load(self) -> dict[str, dict]:
        """key -> record, the last line of a key winning."""
        out: dict[str, dict] = {}
        for rec in self.iter_records():
            out[rec["key"]] = rec
        return out

    # -- writing ---------------------------------------------------------------------------
    def open(self) -> None:
        """Open for appending: take an exclusive lock, cut a torn tail off."""
        if self._fh is not None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+b")
        if fcntl is not None:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                fh.close()
                raise StoreBusyError(f"{self.path} is being written by another sweep") from None
        fh.seek(0)
        data = fh.read()
        _, _, good_end = _parse_lines(data)
        if good_end < len(data):
            fh.truncate(good_end)
            fh.flush()
            os.fsync(fh.fileno())
        fh.seek(0, os.SEEK_END)
        self._fh = fh

    def append(self, record: dict) -> None:
        line = json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n"
        if self._fh is None:
            self.open()
        self._fh.write(line.encode())
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        if self._fh is not None:
            try:
                self._fh.close()  # closing releases the lock
            finally:
                self._fh = None


def as_store(store) -> MemoryStore:
    """None -> in-memory store; a path -> JsonlStore; a store object as is."""
    if store is None:
        return MemoryStore()
    if isinstance(store, MemoryStore):
        return store
    return JsonlStore(store)
