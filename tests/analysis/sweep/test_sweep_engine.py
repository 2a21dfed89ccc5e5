"""The sweep engine: same results in-process, on a local pool and on a dask cluster; nothing lost
when a worker dies or the sweep is interrupted; failures recorded, not fatal; torn store lines."""
import json
import logging
import math

import numpy as np
import pytest

from analysis.sweep import (ERROR, FAILED, OK, JsonlStore, Normal, PointFailure, SimulationTask,
                            StoreBusyError, SweepInterrupted, Uniform, grid, point_key, point_list,
                            product, random_samples, run_sweep, task_identity)
from sweep_probe_tasks import ProbeTask, clear_executions, executions

pytestmark = pytest.mark.timeout(120)

XS = point_list([{"x": float(i)} for i in range(8)], axis="x")


def lines(path):
    return [json.loads(s) for s in path.read_text().splitlines() if s.strip()]


# ---- points and keys ----------------------------------------------------------------------

def test_sweep_points_grid_list_samples_product():
    g = grid(speed_m_s=[5, 10, 15], k_beta_Nm_rad=[4000.0, 5000.0])
    assert g.shape == (3, 2) and len(g) == 6
    assert g.points[1] == {"speed_m_s": 5, "k_beta_Nm_rad": 5000.0}  # last axis fastest
    assert list(g.coord("k_beta_Nm_rad")) == [4000.0, 5000.0]
    a = random_samples({"k": Normal(5000.0, 500.0), "m": Uniform(1.0, 2.0)}, 5, seed=7)
    b = random_samples({"k": Normal(5000.0, 500.0), "m": Uniform(1.0, 2.0)}, 5, seed=7)
    c = random_samples({"k": Normal(5000.0, 500.0), "m": Uniform(1.0, 2.0)}, 5, seed=8)
    assert a.points == b.points != c.points
    assert all(abs(p["k"] - 5000) <= 1500 and 1 <= p["m"] <= 2 for p in a.points)
    pr = product(grid(speed_m_s=[10.0, 20.0]), a)
    assert pr.shape == (2, 5) and pr.points[5]["speed_m_s"] == 20.0 and pr.points[5]["sample"] == 0
    with pytest.raises(ValueError, match="repeats"):
        grid(x=[1, 1])
    with pytest.raises(ValueError, match="finite"):
        point_list([{"x": float("nan")}])


def test_sweep_keys_are_stable():
    ident = task_identity(ProbeTask("/nowhere"))
    assert ident["name"] == "tests.sweep.probe" and ident["version"] == "1"
    k1 = point_key(ident, {"a": 1.5, "b": "x"})
    assert k1 == point_key(ident, {"b": "x", "a": np.float64(1.5)})  # order, numpy scalars
    assert k1 != point_key({**ident, "version": "2"}, {"a": 1.5, "b": "x"})
    assert k1 != point_key(task_identity(ProbeTask("/nowhere", error_on=3.0)), {"a": 1.5, "b": "x"})
    assert len(k1) == 20 and int(k1, 16) >= 0


# ---- same results everywhere --------------------------------------------------------------

@pytest.fixture(scope="module")
def dask_cluster():
    import distributed  # a test requirement (dask[distributed]): missing, it fails
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def _results(res):
    return [(r["point"], r["status"], r["result"], r["error"]) for r in res.records]


REAL_TASK = SimulationTask(duration_s=6.0, eigen=True)
REAL_POINTS = grid(speed_m_s=[10.0, 16.0], k_beta_Nm_rad=[4000.0, 5500.0])


@pytest.fixture(scope="module")
def serial_real(tmp_path_factory):
    store = tmp_path_factory.mktemp("serial") / "serial.jsonl"
    return run_sweep(REAL_TASK, REAL_POINTS, workers=1, store=store, progress=False), store


def test_sweep_identical_in_process_and_on_a_local_pool(tmp_path, serial_real):
    serial, _ = serial_real
    pool = run_sweep(REAL_TASK, REAL_POINTS, workers=2, store=tmp_path / "pool.jsonl", progress=False)
    assert serial.complete and pool.complete
    assert _results(serial) == _results(pool)
    assert all(r["result"]["linear_wobble_frequency_hz"] for r in serial.records)  # falls keep partial results
    import os

    assert all(not r["worker"].endswith(f":{os.getpid()}") for r in pool.records)  # ran in worker processes
    assert all(r["worker"].endswith(f":{os.getpid()}") for r in serial.records)  # ran here
    assert all(r["worker_time_s"] > 0 for r in pool.records)
    # the table from the store alone equals the table of the run
    again = run_sweep(REAL_TASK, REAL_POINTS, workers=1, store=tmp_path / "pool.jsonl", progress=False)
    assert again.stats["computed"] == 0
    np.testing.assert_array_equal(again.values("wobble_frequency_hz"), pool.values("wobble_frequency_hz"))
    assert again.values("wobble_frequency_hz").shape == (2, 2)


def test_sweep_identical_on_a_dask_cluster(tmp_path, serial_real, dask_cluster):
    serial, _ = serial_real
    dask = run_sweep(REAL_TASK, REAL_POINTS, dask=dask_cluster, store=tmp_path / "dask.jsonl", progress=False)
    assert dask.complete and _results(serial) == _results(dask)
    assert all(r["worker_time_s"] > 0 for r in dask.records)


def test_sweep_dask_reruns_the_point_of_a_killed_worker(tmp_path, dask_cluster):
    task = ProbeTask(str(tmp_path), crash_once_on=2.0)
    pts = point_list([{"x": float(i)} for i in range(5)])
    res = run_sweep(task, pts, dask=dask_cluster, store=tmp_path / "s.jsonl", progress=False)
    assert res.complete and res.count(OK) == 5
    assert (tmp_path / "crashed-2.0").exists()
    assert executions(tmp_path)[2.0] == 2
    assert len(lines(tmp_path / "s.jsonl")) == 5


# ---- nothing lost ---------------------------------------------------------------------------

def test_sweep_failures_are_recorded_not_fatal(tmp_path):
    task = ProbeTask(str(tmp_path), error_on=3.0, fail_on=5.0)
    res = run_sweep(task, XS, workers=2, store=tmp_path / "s.jsonl", progress=False)
    assert res.complete and res.count(OK) == 6 and res.count(ERROR) == 1 and res.count(FAILED) == 1
    by_x = {r["point"]["x"]: r for r in lines(tmp_path / "s.jsonl")}
    assert by_x[3.0]["status"] == ERROR and by_x[3.0]["error"]["type"] == "ValueError"
    assert "bad point x=3.0" in by_x[3.0]["error"]["message"] and by_x[3.0]["result"] is None
    assert by_x[5.0]["status"] == FAILED and by_x[5.0]["error"]["message"] == "solver gave up at x=5.0"
    assert by_x[5.0]["result"] == {"y": None, "stage": "integration"}
    assert by_x[4.0]["result"] == {"y": 16.0, "label": "p4.0"} and by_x[4.0]["worker_time_s"] >= 0
    y = res.values("y")
    assert y[4] == 16.0 and math.isnan(y[3]) and math.isnan(y[5])
    # a resume recomputes nothing; retry_failed recomputes exactly the two failures
    clear_executions(tmp_path)
    assert run_sweep(task, XS, workers=1, store=tmp_path / "s.jsonl").stats["computed"] == 0
    again = run_sweep(task, XS, workers=1, store=tmp_path / "s.jsonl", retry_failed=True)
    assert executions(tmp_path) == {3.0: 1, 5.0: 1} and again.count(OK) == 6


def test_sweep_interrupted_then_resumed_loses_and_repeats_nothing(tmp_path):
    store = tmp_path / "s.jsonl"
    task = ProbeTask(str(tmp_path), sleep_s=0.05)
    seen = []

    def stop_after_three(rec):
        seen.append(rec["key"])
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(task, XS, workers=2, store=store, on_record=stop_after_three, progress=False)
    first = lines(store)
    assert [r["key"] for r in first] == seen and len(first) == 3
    done_first = {r["point"]["x"] for r in first}
    clear_executions(tmp_path)
    res = run_sweep(task, XS, workers=2, store=store, progress=False)
    assert res.complete and res.count(OK) == 8 and res.stats["reused"] == 3 and res.stats["computed"] == 5
    rerun = executions(tmp_path)
    assert not set(rerun) & done_first  # no finished point recomputed
    assert set(rerun) | done_first == {float(i) for i in range(8)} and all(n == 1 for n in rerun.values())
    assert sorted(r["key"] for r in lines(store)) == sorted(res.keys)  # one line per point


def test_sweep_worker_killed_pool_restarts_and_finishes(tmp_path):
    store = tmp_path / "s.jsonl"
    task = ProbeTask(str(tmp_path), crash_once_on=2.0, sleep_s=0.02)
    res = run_sweep(task, XS, workers=2, store=store, progress=False)
    assert res.complete and res.count(OK) == 8 and res.stats["pool_restarts"] == 1
    assert (tmp_path / "crashed-2.0").exists()
    n = executions(tmp_path)
    assert n[2.0] == 2 and all(v <= 2 for v in n.values())
    assert sum(n.values()) <= 8 + 4  # only what was in flight (window 2 x 2 workers) ran twice
    assert sorted(r["key"] for r in lines(store)) == sorted(res.keys)


def test_sweep_worker_killed_without_restart_resumes_missing_only(tmp_path):
    store = tmp_path / "s.jsonl"
    task = ProbeTask(str(tmp_path), crash_once_on=5.0, sleep_s=0.05)
    with pytest.raises(SweepInterrupted):
        run_sweep(task, XS, workers=2, store=store, max_restarts=0, progress=False)
    first = {r["point"]["x"] for r in lines(store)}
    assert 5.0 not in first and len(first) >= 2  # 5 is submitted after two points finished
    clear_executions(tmp_path)
    res = run_sweep(task, XS, workers=2, store=store, progress=False)
    assert res.complete and res.count(OK) == 8
    assert set(executions(tmp_path)) == {float(i) for i in range(8)} - first


def test_sweep_point_that_always_kills_its_worker_is_recorded(tmp_path):
    task = ProbeTask(str(tmp_path), crash_always_on=1.0)
    pts = point_list([{"x": float(i)} for i in range(4)])
    res = run_sweep(task, pts, workers=2, store=tmp_path / "s.jsonl", progress=False)
    assert res.complete and res.count(OK) == 3
    bad = [r for r in res.records if r["status"] == ERROR]
    assert len(bad) == 1 and bad[0]["point"] == {"x": 1.0} and bad[0]["error"]["type"] == "WorkerLost"


def test_sweep_torn_last_line_is_ignored_and_cut(tmp_path):
    store = tmp_path / "s.jsonl"
    task = ProbeTask(str(tmp_path))
    pts = point_list([{"x": float(i)} for i in range(4)])
    run_sweep(task, pts, workers=1, store=store)
    text = store.read_text().splitlines(keepends=True)
    store.write_text("".join(text[:3]) + text[3][: len(text[3]) // 2])  # crash in the middle of line 4
    assert len(JsonlStore(store).load()) == 3
    clear_executions(tmp_path)
    res = run_sweep(task, pts, workers=1, store=store)
    assert res.complete and executions(tmp_path) == {3.0: 1}
    assert len(lines(store)) == 4  # every line whole again


def test_sweep_store_guards(tmp_path):
    store = tmp_path / "s.jsonl"
    task = ProbeTask(str(tmp_path))
    run_sweep(task, XS, workers=1, store=store)
    with pytest.raises(FileExistsError):
        run_sweep(task, XS, workers=1, store=store, resume=False)
    with JsonlStore(store):
        with pytest.raises(StoreBusyError):
            JsonlStore(store).open()
    with pytest.raises(ValueError, match="duplicate point"):
        run_sweep(task, [{"x": 1.0}, {"x": 1.0}], workers=1)
    with pytest.raises(ValueError, match="pickled"):
        run_sweep(lambda p: {}, XS, workers=2)
    with pytest.raises(ValueError, match="workers"):
        run_sweep(task, XS, workers=0)


def test_sweep_progress_bar_shows_done_and_failed(tmp_path, capsys):
    task = ProbeTask(str(tmp_path), error_on=2.0)
    run_sweep(task, XS, workers=1, progress=True, description="probe")
    err = capsys.readouterr().err
    assert "probe" in err and "8/8" in err and "failed=1" in err


def test_sweep_task_failure_kinds_in_process(tmp_path):
    from analysis.sweep import execute_point

    env = execute_point(ProbeTask(str(tmp_path), fail_on=1.0), {"x": 1.0})
    assert env["status"] == FAILED and env["error"]["type"] == "PointFailure"
    env = execute_point(lambda p: {"bad": object()}, {})
    assert env["status"] == ERROR and env["error"]["type"] == "TypeError"
    env = execute_point(lambda p: {"v": np.float32(2.5), "a": np.arange(2), "nan": float("nan")}, {})
    assert env["status"] == OK and env["result"] == {"v": 2.5, "a": [0, 1], "nan": None}
    assert isinstance(PointFailure("x"), Exception)


def test_sweep_runs_on_any_executor_and_leaves_it_open(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as ex:
        res = run_sweep(ProbeTask(str(tmp_path)), XS, executor=ex, store=tmp_path / "s.jsonl")
        assert ex.submit(lambda: 1).result() == 1  # not shut down by the sweep
    assert res.complete and res.values("y").tolist() == [float(i * i) for i in range(8)]


def test_sweep_worker_killed_by_a_signal_mid_sweep(tmp_path):
    import os
    import signal

    store = tmp_path / "s.jsonl"
    task = ProbeTask(str(tmp_path), sleep_s=0.05)
    killed = []

    def kill_a_worker(rec):  # like the OOM killer: SIGKILL the worker that sent the 3rd result
        if len(killed) == 0 and len(lines(store)) == 3:
            pid = int(rec["worker"].rsplit(":", 1)[1])
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    res = run_sweep(task, XS, workers=2, store=store, on_record=kill_a_worker, progress=False)
    assert killed and res.complete and res.count(OK) == 8 and res.stats["pool_restarts"] >= 1
    assert sorted(r["key"] for r in lines(store)) == sorted(res.keys)
    assert {r["worker"] for r in lines(store)[3:]} - {f"{r['worker']}" for r in lines(store)[:3]}  # new workers


def test_local_pool_flags_its_workers_start_without_a_lock():
    """The flag that tells a pool broken during start-up from one broken by a point: 0 until a worker
    has started, 1 after, and a plain shared value (no lock a killed worker could leave taken)."""
    from analysis.sweep.engine import local_pool

    pool = local_pool(1)
    try:
        assert pool._shimmy_started.value == 0 and not hasattr(pool._shimmy_started, "get_lock")
        assert pool.submit(abs, -3).result(timeout=60) == 3
        assert pool._shimmy_started.value == 1
    finally:
        pool.shutdown(wait=True)
