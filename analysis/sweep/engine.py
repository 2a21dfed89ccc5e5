"""Run a task over many points on any `concurrent.futures.Executor`, losing nothing.

A *task* is a picklable callable ``task(point: dict) -> dict`` (a top-level function, or an instance
of a top-level class such as `analysis.sweep.tasks.BikeTask` subclasses) whose result is JSON-able.
Its identity, which enters every point's key, is

* ``name``: ``task.name`` if set, else ``module.qualname`` of the function or class;
* ``version``: ``task.version`` if set, else ``"1"`` (bump it when the task's code changes meaning);
* ``config``: ``task.config()`` if defined (a JSON dict of the task's settings), else {}.

A task reports an expected failure of a point (solver failure, fall, no convergence) by raising
`PointFailure(reason, partial=...)`; any other exception is recorded as an error. Neither stops the
sweep. Tasks may be plugged in from anywhere, e.g. a continuation task that returns the NS / LPC
points of a (k_beta, tyre) point: the engine only needs the callable and its identity.

Where the points run (`run_sweep`):

* ``workers=1``: in this process, one after the other;
* default: a local `ProcessPoolExecutor` with ``workers`` processes (all cores when None), started
  through a fork server (safe with threads in this process, cheap per worker). If a worker dies the
  pool is restarted and the points that were in flight are run again one at a time, so that the one
  that kills its worker is found; it is recorded as an error after ``max_point_attempts`` deaths;
* ``dask="tcp://host:port"`` or ``dask=Client``: a dask.distributed cluster through
  ``client.get_executor()`` (dask reruns the tasks of a lost worker itself, and reports a point that
  kills ``distributed.scheduler.allowed-failures`` workers as ``KilledWorker``, recorded as an error);
* ``executor=``: any other Executor, used as given and not shut down.

Every finished point goes to the store at once (`analysis.sweep.store`); a new run with the same
store skips every point already there (``retry_failed=True`` recomputes the failed and errored ones).
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import os
import pickle
import socket
import sys
import time
import traceback
from collections import deque
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Any, Callable, Mapping

import numpy as np

from analysis.sweep.points import PointSet, as_point_set, normalize_point
from analysis.sweep.store import as_store
from analysis.json_data import to_json_data as jsonable  # the one JSON encoding (re-exported)
from bikes.status import ERROR, FAILED, MISSING, OK  # the shared status vocabulary

WORKER_LOST = "WorkerLost"


class PointFailure(Exception):
    """Raised by a task when a point has no regular result (solver failure, fall, ...).

    `reason` is recorded as the error message, `partial` (a JSON dict, optional) as the result."""

    def __init__(self, reason: str, partial: Mapping | None = None, kind: str = "PointFailure"):
        super().__init__(reason)
        self.reason = reason
        self.partial = dict(partial) if partial is not None else None
        self.kind = kind


class SweepInterrupted(RuntimeError):
    """The sweep stopped before every point was done; what finished is in the store."""


# ---- task identity and keys -----------------------------------------------------------------

def task_identity(task: Callable) -> dict:
    """{"name", "version", "config"} of a task (see the module docstring)."""
    name = getattr(task, "name", None)
    if not isinstance(name, str) or not name:
        obj = task if callable(task) and hasattr(task, "__qualname__") else type(task)
        name = f"{obj.__module__}.{obj.__qualname__}"
    version = str(getattr(task, "version", "1"))
    config_of = getattr(task, "config", None)
    config = config_of() if callable(config_of) else {}
    return {"name": name, "version": version, "config": jsonable(config)}


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def point_key(identity: Mapping, point: Mapping) -> str:
    """Stable hash (hex, 20 characters) of the task identity and the point."""
    payload = _canonical({"task": identity["name"], "version": identity["version"],
                          "config": identity["config"], "point": normalize_point(point)})
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


# ---- what runs on a worker ------------------------------------------------------------------

def execute_point(task: Callable, point: dict) -> dict:
    """Run one point; never raises (except BaseExceptions such as KeyboardInterrupt).
    Returns {"status", "result", "error", "worker_time_s", "worker"}."""
    t0 = time.perf_counter()
    result = error = None
    try:
        out = task(dict(point))
        if not isinstance(out, Mapping):
            raise TypeError(f"task returned {type(out).__name__}, expected a dict")
        result = jsonable(out)
        _canonical(result)
        status = OK
    except PointFailure as exc:
        status = FAILED
        error = {"type": exc.kind, "message": exc.reason}
        try:
            result = jsonable(exc.partial) if exc.partial is not None else None
        except TypeError:
            result = None
    except Exception as exc:  # noqa: BLE001 - recorded, not fatal
        status = ERROR
        tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
        error = {"type": type(exc).__name__, "message": str(exc), "traceback": "".join(tb[-6:])[-3000:]}
    return {"status": status, "result": result, "error": error,
            "worker_time_s": time.perf_counter() - t0, "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _worker_init(started, main_pid: int | None = None) -> None:
    """Pool worker initializer: Ctrl-C is handled by the main process (which stops the workers);
    the worker ends with its parent and with the main process `main_pid` (`lifeline`); `started`
    tells the main process that a worker got through its start-up. tqdm gets a thread lock: its
    default multiprocessing lock is a named semaphore that a terminated worker would leave for the
    resource tracker to report as leaked."""
    import signal
    import threading

    from tqdm import tqdm

    from analysis.sweep.lifeline import die_with_parent, watch

    tqdm.set_lock(threading.RLock())
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()
    if main_pid is not None:
        watch(main_pid)
    started.value = 1


_GUARD_HINT = ("if you run a script, put its code under `if __name__ == \"__main__\":` (worker processes "
               "start from a fork server and import the main script)")


# ---- results --------------------------------------------------------------------------------

def _get(record_result: Any, path: str) -> Any:
    cur = record_result
    for part in path.split("."):
        if isinstance(cur, Mapping) and part in cur:
            cur = cur[part]
        else:
            return None
    return cur


@dataclass
class SweepResult:
    """The records of a sweep in point order (None where a point has no record)."""

    task: dict
    points: PointSet
    keys: list[str]
    records: list[dict | None]
    stats: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.points.shape

    def count(self, status: str) -> int:
        return sum(1 for r in self.records if r is not None and r["status"] == status)

    @property
    def n_missing(self) -> int:
        return sum(1 for r in self.records if r is None)

    @property
    def complete(self) -> bool:
        return self.n_missing == 0

    def status(self) -> np.ndarray:
        """"ok" / "failed" / "error" / "missing" per point, shaped like the point set."""
        return np.array([r["status"] if r else MISSING for r in self.records], dtype=object).reshape(self.shape)

    def values(self, field_path: str, default: Any = np.nan, statuses=(OK,), dtype=float) -> np.ndarray:
        """A result field (dotted path) over the point set, `default` where the point's status is
        not in `statuses` or the field is missing/None. Use ``statuses=("ok", "failed")`` to
        include the partial results of failed points, ``dtype=object`` for strings and lists."""
        out = []
        for r in self.records:
            v = _get(r.get("result"), field_path) if r is not None and r["status"] in statuses else None
            out.append(default if v is None else v)
        if dtype is object:
            arr = np.empty(len(out), dtype=object)
            for i, v in enumerate(out):
                arr[i] = v
        else:
            arr = np.array(out, dtype=dtype)
        return arr.reshape(self.shape)

    def errors(self) -> list[dict]:
        """{"point", "status", "type", "message"} for every failed or errored point."""
        return [{"point": r["point"], "status": r["status"], **{k: r["error"].get(k) for k in ("type", "message")}}
                for r in self.records if r is not None and r["status"] != OK]

    def rows(self) -> list[dict]:
        """One flat dict per point: the point, status, and the result's scalar fields."""
        rows = []
        for p, r in zip(self.points, self.records):
            row = dict(p)
            row["status"] = r["status"] if r else MISSING
            if r and isinstance(r.get("result"), Mapping):
                row.update({k: v for k, v in r["result"].items() if not isinstance(v, (dict, list))})
            if r and r.get("error"):
                row["reason"] = r["error"].get("message")
            rows.append(row)
        return rows

    def summary(self) -> dict:
        return {"n_points": len(self.records), "ok": self.count(OK), "failed": self.count(FAILED),
                "error": self.count(ERROR), "missing": self.n_missing, "outcomes": self.outcomes(), **self.stats}

    def outcomes(self) -> dict[str, int]:
        """What happened at the points, in words: "ran" (the task returned), "fell" (the bicycle fell:
        a result), "solver failed", "failed (<kind>)" for another reported failure, "error" (the
        task raised or its worker was lost), "missing"; only the words that occur."""
        words = {"Fall": "fell", "SolverFailure": "solver failed"}
        counts: dict[str, int] = {}
        for r in self.records:
            if r is None:
                word = MISSING
            elif r["status"] == FAILED:
                kind = (r.get("error") or {}).get("type") or "PointFailure"
                word = words.get(kind, f"failed ({kind})")
            else:
                word = {OK: "ran", ERROR: "error"}.get(r["status"], r["status"])
            counts[word] = counts.get(word, 0) + 1
        return counts

    def outcome_text(self) -> str:
        """'54 points: 30 ran, 24 fell' (every point counted once)."""
        parts = ", ".join(f"{n} {'errors' if w == 'error' and n != 1 else w}" for w, n in self.outcomes().items())
        n = len(self.records)
        return f"{n} point{'s' if n != 1 else ''}: {parts or 'none'}"

    def to_dict(self) -> dict:
        return {"task": self.task, "points": self.points.to_dict(), "summary": self.summary(),
                "records": [r if r is not None else {"key": k, "point": p, "status": MISSING}
                            for k, p, r in zip(self.keys, self.points, self.records)]}


# ---- the engine -----------------------------------------------------------------------------

def _resolve_workers(workers: int | None) -> int:
    if workers is None:
        return max(1, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return int(workers)


def local_pool(workers: int | None = None, preload: tuple[str, ...] = (), mp_context: str | None = None
               ) -> cf.ProcessPoolExecutor:
    """The default local pool: `workers` processes (all cores when None) from a fork server that
    has imported `preload` (and numpy, the bike models) once; workers ignore Ctrl-C."""
    import multiprocessing as mp

    n = _resolve_workers(workers)
    method = mp_context or ("forkserver" if "forkserver" in mp.get_all_start_methods() else None)
    ctx = mp.get_context(method)
    if method == "forkserver":
        mods = ["analysis.sweep.engine", "analysis.sweep._warm", *preload]
        ctx.set_forkserver_preload(list(dict.fromkeys(m for m in mods if m and m != "__main__")))
    # a lock-free shared flag: a multiprocessing Event takes a lock that a worker killed inside set()
    # (the broken pool terminates its workers) never releases, and the main process then hangs in
    # is_set() (seen once in a CI run of test_sweep_point_that_always_kills_its_worker_is_recorded)
    started = ctx.Value("b", 0, lock=False)
    pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=_worker_init,
                                  initargs=(started, os.getpid()))
    pool._shimmy_started = started
    return pool


def _dask_executor(dask):
    """(executor, client to close or None) for a scheduler address or a Client."""
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover
        raise ValueError("--dask needs dask.distributed: pip install 'shimmy[dask]'") from exc
    if isinstance(dask, str):
        if "://" not in dask and ":" not in dask:
            raise ValueError(f"--dask: expected a scheduler address like tcp://host:8786, got {dask!r}")
        try:
            client = Client(dask, timeout="20s")
        except OSError as exc:
            raise ValueError(f"--dask: cannot reach the scheduler at {dask!r} ({exc})") from None
        return client.get_executor(pure=False), client
    if isinstance(dask, Client):
        return dask.get_executor(pure=False), None
    raise ValueError(f"dask must be a scheduler address or a distributed.Client, got {type(dask).__name__}")


def _is_dask_killed_worker(exc: BaseException) -> bool:
    return type(exc).__name__ == "KilledWorker"


def _is_infrastructure_error(exc: BaseException) -> bool:
    """Lost connection / cancelled: the point did not run; not recorded."""
    if isinstance(exc, (cf.CancelledError, cf.BrokenExecutor, ConnectionError, TimeoutError)):
        return True
    return type(exc).__name__ in ("CommClosedError", "FutureCancelledError", "CancelledError")


def run_sweep(task: Callable, points, *, store=None, workers: int | None = None,
              executor: cf.Executor | None = None, dask=None, resume: bool = True,
              retry_failed: bool = False, progress: bool | None = None, description: str | None = None,
              max_in_flight: int | None = None, max_restarts: int = 8, max_point_attempts: int = 2,
              on_record: Callable[[dict], None] | None = None, mp_context: str | None = None,
              preload: tuple[str, ...] = ()) -> SweepResult:
    """Run `task` on every point not yet in `store` and return all records in point order.

    points: a `PointSet` (`grid`, `point_list`, `random_samples`, `product`), a mapping of axis name
    -> values (grid) or a list of point dicts. store: None (memory only), a path (JSON lines) or a
    store object. resume=False refuses a store that already holds records of this task.
    on_record(record) is called in this process after each record is safely stored (an exception
    there, KeyboardInterrupt included, stops the sweep; what was stored stays)."""
    import multiprocessing as mp

    if getattr(mp.current_process(), "_inheriting", False):
        raise RuntimeError("run_sweep was called while a worker process was importing the main script; "
                           + _GUARD_HINT)
    pset = as_point_set(points)
    ident = task_identity(task)
    keys = [point_key(ident, p) for p in pset.points]
    if len(set(keys)) != len(keys):
        seen, dup = set(), None
        for k, p in zip(keys, pset.points):
            if k in seen:
                dup = p
                break
            seen.add(k)
        raise ValueError(f"duplicate point {dup}")
    if sum(x is not None for x in (executor, dask)) > 1:
        raise ValueError("pass either executor or dask, not both")
    if max_in_flight is not None and max_in_flight < 1:
        raise ValueError(f"max_in_flight must be >= 1, got {max_in_flight}")
    n_workers = _resolve_workers(workers) if executor is None and dask is None else None
    st = as_store(store)
    with st:  # locked from reading the records to writing the last one
        return _sweep_locked(task, pset, ident, keys, st, n_workers, executor, dask, resume, retry_failed,
                             progress, description, max_in_flight, max_restarts, max_point_attempts,
                             on_record, mp_context, preload)


def _sweep_locked(task, pset, ident, keys, st, n_workers, executor, dask, resume, retry_failed, progress,
                  description, max_in_flight, max_restarts, max_point_attempts, on_record, mp_context,
                  preload) -> SweepResult:
    known = st.load()
    mine = {k for k in keys if k in known}
    if mine and not resume:
        raise FileExistsError(f"store {st.path} already holds {len(mine)} record(s) of this sweep; "
                              "resume it or choose another store")

    def finished(k):
        rec = known.get(k)
        return rec is not None and (rec["status"] == OK or not retry_failed)

    todo = [(k, p) for k, p in zip(keys, pset.points) if not finished(k)]
    n_done = len(keys) - len(todo)
    n_failed_before = sum(1 for k in keys if finished(k) and known[k]["status"] != OK)
    stats = {"reused": n_done, "computed": 0, "pool_restarts": 0, "wall_time_s": 0.0}
    t_start = time.perf_counter()
    desc = description or ident["name"].rsplit(".", 1)[-1]

    def make_record(key, point, env):
        return {"key": key, "task": ident["name"], "version": ident["version"], "point": point,
                "status": env["status"], "result": env.get("result"), "error": env.get("error"),
                "worker_time_s": env.get("worker_time_s"), "worker": env.get("worker"),
                "finished_utc": datetime.now(timezone.utc).isoformat(timespec="milliseconds")}

    from tqdm.auto import tqdm

    # progress None: a bar only on a terminal (tqdm's disable=None); nothing to do: no bar
    bar = tqdm(total=len(keys), initial=n_done, desc=desc, unit="pt", smoothing=0.05, dynamic_ncols=True,
               file=sys.stderr, disable=(None if progress is None else not progress) if todo else True)
    failed = [n_failed_before]
    bar.set_postfix(failed=n_failed_before, refresh=False)

    def commit(key, point, env):
        rec = make_record(key, point, env)
        st.append(rec)
        known[key] = rec
        stats["computed"] += 1
        failed[0] += rec["status"] != OK
        bar.set_postfix(failed=failed[0], refresh=False)
        bar.update(1)
        if on_record is not None:
            on_record(rec)

    try:
        if todo and n_workers == 1:
            for key, point in todo:
                commit(key, point, execute_point(task, point))
        elif todo:
            _run_on_executor(task, todo, commit, executor=executor, dask=dask, n_workers=n_workers,
                             max_in_flight=max_in_flight, max_restarts=max_restarts,
                             max_point_attempts=max_point_attempts, stats=stats,
                             mp_context=mp_context, preload=(*preload, _task_module(task)))
    finally:
        bar.close()
        stats["wall_time_s"] = time.perf_counter() - t_start
    if st.path is not None:  # the table comes from what is on disk
        known = st.load()
    return SweepResult(ident, pset, keys, [known.get(k) for k in keys], stats)


def _open_executor(task, executor, dask, n_workers, max_in_flight, mp_context, preload):
    """(executor, dask client or None, window of points in flight, whether the pool is ours)."""
    owned_pool = executor is None and dask is None
    client = None
    if dask is not None:
        executor, client = _dask_executor(dask)
        window = max_in_flight or max(4, 2 * _dask_n_workers(executor))
    elif owned_pool:
        try:
            pickle.dumps(task)
        except Exception as exc:
            raise ValueError(f"the task cannot be pickled for worker processes ({type(exc).__name__}: {exc}); "
                             "use a top-level function or class") from exc
        executor = local_pool(n_workers, preload=tuple(preload), mp_context=mp_context)
        window = max_in_flight or 2 * n_workers
    else:
        window = max_in_flight or 2 * max(1, getattr(executor, "_max_workers", os.cpu_count() or 1))
    return executor, client, window, owned_pool


def _envelope_of_failure(exc: Exception) -> dict:
    """The record envelope of a point whose future raised (a lost executor interrupts the sweep)."""
    if _is_dask_killed_worker(exc):
        return {"status": ERROR, "error": {"type": WORKER_LOST, "message": f"KilledWorker: {exc}"}}
    if _is_infrastructure_error(exc):
        raise SweepInterrupted(f"executor lost ({type(exc).__name__}: {exc}); the finished "
                               "points are stored, run again to resume") from exc
    return {"status": ERROR, "error": {"type": type(exc).__name__, "message": str(exc)}}


class _PoolRun:
    """The points of a sweep through an executor: a window of futures in flight, each result
    committed as it arrives. When a worker dies (the local pool breaks), what finished is kept, the
    points that were in flight are rerun one at a time on a new pool (`suspects`), and a point that
    kills its worker alone `max_point_attempts` times is recorded as an error."""

    def __init__(self, task, todo, commit, executor, window, owned_pool, n_workers, max_restarts,
                 max_point_attempts, stats, mp_context, preload):
        self.task, self.commit, self.executor, self.window = task, commit, executor, window
        self.owned_pool, self.n_workers, self.max_restarts = owned_pool, n_workers, max_restarts
        self.max_point_attempts, self.stats = max_point_attempts, stats
        self.mp_context, self.preload = mp_context, preload
        self.pending = deque(todo)
        self.suspects: deque = deque()  # points in flight when a worker died: rerun one at a time
        self.attempts: dict[str, int] = {}
        self.inflight: dict[cf.Future, tuple[str, dict]] = {}

    def run(self) -> None:
        while self.pending or self.suspects or self.inflight:
            broken = self._submit()
            done = cf.wait(list(self.inflight), return_when=cf.FIRST_COMPLETED)[0] if not broken else ()
            broken = self._collect(done) or broken
            if broken:
                self._recover()

    def _submit(self) -> bool:
        """Fill the window (one suspect at a time); True if the pool broke before a future showed it."""
        queue, limit = (self.suspects, 1) if self.suspects else (self.pending, self.window)
        while queue and len(self.inflight) < limit:
            key, point = queue.popleft()
            try:
                fut = self.executor.submit(execute_point, self.task, point)
            except cf.BrokenExecutor:
                queue.appendleft((key, point))
                return True
            self.inflight[fut] = (key, point)
        return False

    def _collect(self, done) -> bool:
        """Commit the finished futures; True if one of them found the pool broken."""
        broken = False
        for fut in done:
            key, point = self.inflight.pop(fut)
            try:
                env = fut.result()
            except cf.BrokenExecutor:
                broken = True
                self.inflight[fut] = (key, point)  # sorted out by _recover
                continue
            except Exception as exc:  # noqa: BLE001
                env = _envelope_of_failure(exc)
            self.commit(key, point, env)
        return broken

    def _recover(self) -> None:
        """After a worker died: keep what finished, queue the lost points, start a new pool."""
        if not self.owned_pool:
            raise SweepInterrupted("a worker process died and the executor is broken; the finished "
                                   "points are stored, run again to resume")
        started = getattr(self.executor, "_shimmy_started", None)
        if started is not None and not started.value:
            raise SweepInterrupted("the worker processes died while starting, before running any point; "
                                   + _GUARD_HINT)
        cf.wait(list(self.inflight))  # every other future of the broken pool completes now
        lost = []
        for fut, (key, point) in list(self.inflight.items()):
            try:
                env = fut.result()
            except Exception:  # noqa: BLE001
                lost.append((key, point))
                continue
            self.commit(key, point, env)
        self.inflight.clear()
        self._requeue(lost)
        self.stats["pool_restarts"] += 1
        if self.stats["pool_restarts"] > self.max_restarts:
            raise SweepInterrupted(f"the worker pool broke {self.stats['pool_restarts']} times; the finished "
                                   "points are stored, run again to resume")
        self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = local_pool(self.n_workers, preload=tuple(self.preload), mp_context=self.mp_context)

    def _requeue(self, lost) -> None:
        if len(lost) != 1:
            self.suspects.extend(lost)
            return
        key, point = lost[0]  # it was alone on the pool: it killed its worker
        self.attempts[key] = self.attempts.get(key, 0) + 1
        if self.attempts[key] >= self.max_point_attempts:
            self.commit(key, point, {"status": ERROR, "error": {
                "type": WORKER_LOST,
                "message": f"the worker process died while computing this point "
                           f"({self.attempts[key]} time(s), alone on the pool)"}})
        else:
            self.suspects.appendleft((key, point))


def _run_on_executor(task, todo, commit, *, executor, dask, n_workers, max_in_flight, max_restarts,
                     max_point_attempts, stats, mp_context, preload):
    executor, client, window, owned_pool = _open_executor(task, executor, dask, n_workers, max_in_flight,
                                                          mp_context, preload)
    run = _PoolRun(task, todo, commit, executor, window, owned_pool, n_workers, max_restarts, max_point_attempts,
                   stats, mp_context, preload)
    clean_exit = False
    try:
        run.run()
        clean_exit = True
    finally:
        for fut in run.inflight:
            fut.cancel()
        if owned_pool:
            if not clean_exit:
                _terminate_pool(run.executor)
            run.executor.shutdown(wait=True, cancel_futures=True)
        if client is not None:
            client.close()


def _task_module(task) -> str:
    mod = getattr(task, "__module__", None) if hasattr(task, "__qualname__") else type(task).__module__
    return mod or ""


def _dask_n_workers(executor) -> int:
    try:
        return max(1, sum(w.get("nthreads", 1) for w in executor._client.scheduler_info()["workers"].values()))
    except Exception:  # noqa: BLE001
        return 2


def _terminate_pool(executor: cf.ProcessPoolExecutor) -> None:
    """Stop the workers of an owned pool at once (interrupt: do not wait for their points)."""
    for proc in list(getattr(executor, "_processes", {}).values()):
        try:
            proc.terminate()
        except Exception:  # noqa: BLE001
            pass
