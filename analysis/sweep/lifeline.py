"""No process of a local pool outlives the sweep's main process (issue 16.5).

When the main process ends without stopping its pool (SIGKILL, an OOM kill, a crash), the fork
server, its workers and multiprocessing's resource tracker used to stay alive. Two guards, both in
the pool's own processes (never in the main process, which must not die with the shell that
started it):

* `die_with_parent`: Linux's prctl(PR_SET_PDEATHSIG) asks the kernel to kill this process when
  its parent dies: the fork server with the main process (`_warm`, imported only there), each
  worker with the fork server (`engine._worker_init`);
* `watch(pid)`: a daemon thread that ends the worker once the main process is gone, for the
  cases the first misses (another platform, a worker whose parent is not the main process).

The resource tracker exits by itself once every process holding its pipe has ended.
"""
from __future__ import annotations

import ctypes
import os
import signal
import threading
import time

PR_SET_PDEATHSIG = 1
WATCH_INTERVAL_S = 0.5


def die_with_parent(sig: int = signal.SIGKILL) -> bool:
    """Ask the kernel for `sig` when the parent of this process dies (Linux; False elsewhere). A
    parent that died before the call is caught by the ppid check."""
    parent = os.getppid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        ok = libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False
    if ok and os.getppid() != parent:  # orphaned between the two calls
        os.kill(os.getpid(), sig)
    return ok


def _start_time(pid: int) -> str | None:
    """The start time of process `pid` (Linux /proc), to tell it from a later process with its pid."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def alive(pid: int, start_time: str | None = None) -> bool:
    """True while process `pid` runs (and is the one that started at `start_time`, where known)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return start_time is None or _start_time(pid) in (None, start_time)


def watch(pid: int, interval_s: float = WATCH_INTERVAL_S) -> threading.Thread:
    """A daemon thread that ends this process (exit status 1) once process `pid` has ended."""
    start = _start_time(pid)

    def run():
        while alive(pid, start):
            time.sleep(interval_s)
        os._exit(1)

    thread = threading.Thread(target=run, name="shimmy-lifeline", daemon=True)
    thread.start()
    return thread
