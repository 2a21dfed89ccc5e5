"""Sweep engine: speed-up of 2 local workers over 1, and the per-point overhead of the Dask path
against the local pool, measured side by side in one run.

Run:  python benchmarks/bench_sweep.py [--points 30] [--duration 20] [--repeats 3] [--null-points 200]

Realistic task: `SimulationTask` (a `duration` s time simulation of the reduced model + `classify`)
on a (v, k_beta) grid of about `points` points that do not fall (v 14-25 m/s, k_beta 3500-5500),
with a JSON-lines store (fsync per point) as a real sweep has. Configurations, each run `repeats`
times interleaved (best time kept, so that a burst of load from other processes hurts less):

  phase 1  serial  : workers=1 (in this process)
           pool-1  : a warm local ProcessPoolExecutor with 1 worker
           pool-2  : a warm local pool with 2 workers (the default on this 2-core machine)
  phase 2  dask-2  : a warm dask.distributed LocalCluster, 2 worker processes x 1 thread, via
                     client.get_executor(), side by side with pool-2 again (the LocalCluster's
                     scheduler runs in this process: it would slow the in-process serial run)

"time in the task" (summed worker_time_s) of pool-2 over pool-1 shows how much of the two cores
other processes took meanwhile (1.0: none).

Overhead per point: the engine with `null_task` (returns at once) and an in-memory store, local
pool vs dask; and the cost of one fsync'ed store line. Target (issue): pool-2 >= 1.8 x serial.
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import logging  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402


def _warm_worker():
    import analysis.sweep._warm  # noqa: F401

    return os.getpid()


def main() -> None:
    """Every measurement of the module docstring in one run, printed side by side (a benchmark script
    read top to bottom, hence its length)."""
    from analysis.sweep import JsonlStore, SimulationTask, grid, local_pool, null_task, point_list, run_sweep
    from analysis.sweep.engine import execute_point

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=30)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--null-points", type=int, default=200)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()

    n_k = 5
    n_v = max(1, round(args.points / n_k))
    pts = grid(speed_m_s=np.linspace(14.0, 25.0, n_v).round(3), k_beta_Nm_rad=np.linspace(3500.0, 5500.0, n_k))
    task = SimulationTask(duration_s=args.duration)
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} (other processes share them)")
    print(f"task: {args.duration:g} s simulation + classify, {len(pts)} points, store with fsync per line; "
          f"best of {args.repeats}")

    # ---- phase 1: serial vs local pools (no dask scheduler threads in this process yet) --------
    run_sweep(task, pts.points[:2], workers=1)  # warm this process (compiled code, derivation)
    pools = {1: local_pool(1), 2: local_pool(2)}
    for pool in pools.values():
        for f in [pool.submit(execute_point, task, p) for p in pts.points[:4]]:
            f.result()
    best: dict[str, float] = {}
    busy: dict[str, float] = {}
    counter = [0]

    def measure(configs: dict) -> None:
        for name in configs:
            best.setdefault(name, np.inf)
        for _ in range(args.repeats):
            for name, opts in configs.items():
                counter[0] += 1
                t0 = time.perf_counter()
                res = run_sweep(task, pts, store=tmp / f"{name}-{counter[0]}.jsonl", progress=False, **opts)
                wall = time.perf_counter() - t0
                assert res.complete and res.stats["computed"] == len(pts), res.summary()
                if wall < best[name]:
                    best[name] = wall
                    busy[name] = sum(r["worker_time_s"] for r in res.records)

    measure({"serial": dict(workers=1), "pool-1": dict(executor=pools[1]), "pool-2": dict(executor=pools[2])})

    # ---- phase 2: dask LocalCluster (its scheduler runs in this process) vs the 2-worker pool ---
    client = cluster = None
    if not args.no_dask:
        from distributed import Client, LocalCluster

        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
        client = Client(cluster)
        client.run(_warm_worker)
        run_sweep(task, pts.points[:4], dask=client)
        best_pool_phase1, busy_pool_phase1 = best["pool-2"], busy["pool-2"]
        best["pool-2 (phase 2)"] = np.inf
        measure({"pool-2 (phase 2)": dict(executor=pools[2]), "dask-2": dict(dask=client)})
        best["pool-2"], busy["pool-2"] = best_pool_phase1, busy_pool_phase1

    print("\nrealistic task, wall time of the sweep (best):")
    for name in best:
        print(f"  {name:17s} {best[name]:7.3f} s   {best[name] / len(pts) * 1e3:7.1f} ms/point   "
              f"(time in the task: {busy[name]:.3f} s)")
    contention = busy["pool-2"] / busy["pool-1"]
    print(f"time in the task per point, pool-2 / pool-1: {contention:.2f} (1.0 when both cores are free for "
          "this benchmark; more means other processes took CPU time)")
    s2 = best["serial"] / best["pool-2"]
    print(f"speed-up 2 local workers vs 1 (serial, in-process): {s2:.2f}x   target >= 1.8x: "
          f"{'met' if s2 >= 1.8 else 'NOT met'}")
    s21 = best["pool-1"] / best["pool-2"]
    print(f"speed-up 2 local workers vs a 1-worker pool       : {s21:.2f}x")
    if contention > 1.1:
        print(f"  (the cores were shared: on free cores about {s2 * contention:.2f}x and {s21 * contention:.2f}x; "
              "an estimate, not a measurement)")
    if "dask-2" in best:
        print(f"dask-2 / pool-2 wall time (side by side, phase 2) : "
              f"{best['dask-2'] / best['pool-2 (phase 2)']:.2f}x")

    # ---- per-point overhead -----------------------------------------------------------------
    nulls = point_list([{"i": i} for i in range(args.null_points)])
    over = {}
    paths = {"pool-2": dict(executor=pools[2])}
    if client is not None:
        paths["dask-2"] = dict(dask=client)
    for name, opts in paths.items():
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            run_sweep(null_task, nulls, progress=False, **opts)
            times.append(time.perf_counter() - t0)
        over[name] = min(times) / len(nulls)
    s = JsonlStore(tmp / "fsync.jsonl")
    rec = {"key": "0" * 20, "point": {"speed_m_s": 15.0}, "status": "ok", "result": {"x": 1.0}}
    with s:
        t0 = time.perf_counter()
        for i in range(100):
            s.append({**rec, "key": f"{i:020d}"})
        fsync = (time.perf_counter() - t0) / 100
    print(f"\nengine overhead per point (null task, in-memory store, best of {args.repeats}, {len(nulls)} points):")
    for name, t in over.items():
        print(f"  {name:7s} {t * 1e3:7.3f} ms/point")
    if "dask-2" in over:
        print(f"dask / local pool overhead per point: {over['dask-2'] / over['pool-2']:.1f}x")
    print(f"one store line (write + flush + fsync): {fsync * 1e3:.3f} ms")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")

    for pool in pools.values():
        pool.shutdown()
    if client is not None:
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
