"""Faults (issue 16.5): a sweep whose main process is killed (SIGKILL, SIGTERM, Ctrl-C) leaves no
process behind, and a result file is either the old one or the new one, whole.

The kill tests start a real sweep on two local workers in a session of its own, wait until its fork
server and workers run, signal the main process only, and then look for any process of that
session: none may survive.
"""
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bikes import atomic_files

ROOT = Path(__file__).resolve().parents[2]
SWEEP = [sys.executable, "-m", "analysis.cli", "sweep", "frequency-map", "--workers", "2", "--speeds", "5:25:1",
         "--k-betas", "4000:5000:500", "--source", "simulation", "--no-progress"]


def _session(sid: int) -> list[int]:
    """The live (not zombie) processes of session `sid`."""
    pids = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                fields = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[3]) == sid and fields[0] != "Z":
                pids.append(int(d))
    return pids


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("sig, status", [(signal.SIGKILL, -9), (signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_killed_sweep_leaves_no_process_behind(sig, status, tmp_path):
    store = tmp_path / "map.jsonl"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([*SWEEP, "--store", str(store)], cwd=tmp_path, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while len(_session(proc.pid)) < 4 and time.monotonic() < deadline:  # main, fork server, 2 workers
            assert proc.poll() is None, proc.stderr.read()
            time.sleep(0.2)
        assert len(_session(proc.pid)) >= 4, "the sweep's pool did not start"
        os.kill(proc.pid, sig)
        assert proc.wait(timeout=60) == status
        deadline = time.monotonic() + 10
        while _session(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = _session(proc.pid)
        assert not left, [Path(f"/proc/{p}/cmdline").read_bytes()[:90] for p in left]
    finally:
        for pid in _session(proc.pid):
            os.kill(pid, signal.SIGKILL)
    if sig != signal.SIGKILL:  # a stopped sweep says so in one line, and its store is intact
        err = proc.stderr.read().strip().splitlines()
        assert len(err) == 1 and "interrupted" in err[0] and "--resume" in err[0], err
    for line in store.read_bytes().splitlines() if store.exists() else ():
        json.loads(line)


def test_an_interrupted_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    target = tmp_path / "result.json"
    atomic_files.write_text(target, '{"old": true}')

    def interrupted(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic_files.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atomic_files.write_text(target, '{"new": "half written"' + " " * 100_000)
    assert target.read_text() == '{"old": true}'
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary file left


def test_results_are_written_with_mode_0644(tmp_path):
    old = os.umask(0o077)
    try:
        path = atomic_files.write_text(tmp_path / "r.json", "{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_the_older_writer_names_are_the_atomic_writer(tmp_path):
    from bikes import _io

    _io.atomic_write_text(tmp_path / "x.txt", "x")
    assert stat.S_IMODE((tmp_path / "x.txt").stat().st_mode) == 0o644
