"""Real-time factor of the Exudyn multibody bicycle in tyre mode, side by side with the reduced model.

Runs the default bicycle (`racing-hands-on`, k_beta = 4784.2 N m/rad, the paper's tyres) for 20 s at
15 m/s with both models in the same process and prints simulated time / wall-clock time of each
(target for the multibody: >= 10, goal 20) and their ratio. Exudyn runs on one thread, so the
process's CPU time is its time on one core; it is printed next to the wall-clock time, which on a
shared machine also counts the time other processes held the core. The reduced model is run once before timing, so
its one-off compilation is not counted (it is printed separately); nor is the multibody's (its
compiled tyre-load kernel, loaded by a 0.1 s run first).

    python benchmarks/bench_multibody.py [--bike racing-hands-on] [--duration 20] [--speed 15] [--step 1e-3]
        [--normal-load compliant|constraint|static] [--repeat 3]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bikes import load_bike  # noqa: E402
from bikes.multibody import MultibodyBicycle  # noqa: E402
from bikes.multibody.model import DEFAULT_STEP_S, NORMAL_LOADS  # noqa: E402
from bikes.reduced import ReducedBicycle  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bike", default="racing-hands-on", help="bicycle name or TOML path")
    ap.add_argument("--duration", type=float, default=20.0, help="simulated time, s")
    ap.add_argument("--speed", type=float, default=15.0, help="forward speed, m/s")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP_S, help="solver step, s")
    ap.add_argument("--k-beta", type=float, default=4784.2, help="frame twist stiffness, N m/rad")
    ap.add_argument("--normal-load", choices=NORMAL_LOADS, default="compliant",
                    help="tyre normal loads of the multibody (default: the radial tyre springs)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="timed runs of each model, interleaved; the fastest counts (a shared machine only slows "
                         "runs down), the slowest is printed too")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")
    bike = load_bike(args.bike).with_overrides(k_beta_Nm_rad=args.k_beta)
    reduced = ReducedBicycle(bike)
    t0 = time.perf_counter()
    reduced.simulate(args.speed, 0.1)  # compile once
    compile_s = time.perf_counter() - t0
    model = MultibodyBicycle(bike, contact="tyre", normal_load=args.normal_load)
    t0 = time.perf_counter()
    model.simulate(args.speed, 0.1)  # loads (or compiles) the numba tyre-load kernel once
    warm_s = time.perf_counter() - t0
    walls, cpus_red, solves, cpus = [], [], [], []
    for _ in range(args.repeat):
        c0 = time.process_time()
        red = reduced.simulate(args.speed, args.duration)
        cpus_red.append(time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        res = model.simulate(args.speed, args.duration, step_s=args.step,
                             output_step_s=args.step * max(1, round(0.002 / args.step)))
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        solves.append(res.parameters["wall_time_s"])
    wall, cpu_red, solve, cpu = min(walls), min(cpus_red), min(solves), min(cpus)
    print(f"{model.name}, {args.normal_load} normal loads: {args.duration:g} s at {args.speed:g} m/s, "
          f"step {args.step:g} s, "
          f"k_beta {args.k_beta:g} N m/rad: {res.status}" + (f" ({res.message})" if res.message else ""))
    print(f"one core (CPU time) {cpu:.2f} s: real-time factor {args.duration / cpu:.1f}x "
          f"(slowest of {args.repeat} runs "
          f"{args.duration / max(cpus):.1f}x); target >= 10x, goal 20x")
    print(f"wall time {wall:.2f} s (solver {solve:.2f} s; slowest of {args.repeat} runs {max(walls):.2f} s): "
          f"real-time factor {args.duration / wall:.1f}x (solver only {args.duration / solve:.1f}x); first 0.1 s run "
          f"with the kernel's compilation or cache load {warm_s:.2f} s")
    print(f"reduced-order ODE: {red.status}; one core (CPU time) {cpu_red:.3f} s (first call with compilation "
          f"{compile_s:.2f} s): real-time factor {args.duration / cpu_red:.0f}x")
    print(f"ratio (CPU time): the reduced model runs {cpu / cpu_red:.0f}x faster than the multibody on this bicycle")
    return 0 if res.status != "failed" else 1


if __name__ == "__main__":
    raise SystemExit(main())
