"""A long kicked downhill ride on the Exudyn multibody bicycle: one simulation against the former
chunked ride (a rebuild of the Exudyn system from the previous chunk's end state at every kick),
side by side.

The ride: the shipped `downhill` scenario (bike, start, kicks every 0.25 s, IMU) on a road that stays
steep enough to hold the speed above the weave's stability limit (6 deg for 130 m, then 3 deg: 12 ->
17.2 -> 15.5 m/s, wobbling), without the rider actions: the shipped 25 s ride brakes to 12 m/s, where
the uncontrolled bicycle's weave grows until it falls (multibody at 23.8 s, reduced model at 28.9 s).
The chunked path exists only here, for this comparison (it is what `scenarios.ride.simulate_ride`
did before it gave the kicks to the model). Times are CPU time (one core) and wall-clock time.

    python benchmarks/bench_ride.py [--duration 200] [--slope-deg 3] [--skip-chunked]
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
import tomllib

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402

from scenarios.profiles import Shifted  # noqa: E402
from scenarios.ride import simulate_ride  # noqa: E402
from scenarios.scenario import Scenario, scenario_path  # noqa: E402


def long_descent(duration_s: float, slope_deg: float) -> Scenario:
    path = scenario_path("downhill")
    data = tomllib.loads(path.read_text())
    data["speed"].update(duration_s=duration_s, road_s_m=[0.0, 130.0, 170.0, 1e5],
                         road_slope_deg=[6.0, 6.0, slope_deg, slope_deg])
    data["speed"].pop("actions", None)
    return Scenario.from_dict(data, where=f"{path} (long descent)")


def chunked_ride(model, sc: Scenario):
    """The former ride: one `simulate` per kick interval, each from the previous end state plus the kick."""
    kicks, step = sc.disturbance, sc.output_step_s
    chunk_s = max(1, int(round(kicks.interval_s / step))) * step
    n = int(math.ceil(sc.duration_s / chunk_s - 1e-9))
    dv = kicks.increments(n)
    state, t0, pieces = sc.initial, 0.0, []
    for k in range(n):
        length = min(chunk_s, sc.duration_s - t0)
        if length < 0.5 * step:
            break
        res = model.simulate(Shifted(sc.profile, t0), max(length, step), initial=state, output_step_s=step)
        pieces.append((t0, res))
        if res.status != "completed":
            break
        state = {name: float(x) for name, x in zip(res.state_names, res.states[:, -1])}
        state[kicks.state] += float(dv[k])
        t0 += length
    t = np.concatenate([t0 + r.t_s[:-1] for t0, r in pieces[:-1]] + [pieces[-1][0] + pieces[-1][1].t_s])
    steer = np.concatenate([r.steer_rad[:-1] for _, r in pieces[:-1]] + [pieces[-1][1].steer_rad])
    return pieces[-1][1], len(pieces), t, steer


def timed(fn):
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=200.0, help="ride length, s")
    ap.add_argument("--slope-deg", type=float, default=3.0, help="slope of the road after the first 170 m, deg")
    ap.add_argument("--skip-chunked", action="store_true", help="time the one-run ride only")
    args = ap.parse_args(argv)
    sc = long_descent(args.duration, args.slope_deg)
    model = sc.make_model("multibody")
    model.simulate(15.0, 0.1)  # loads the compiled tyre kernel
    one, cpu1, wall1 = timed(lambda: simulate_ride(model, sc.profile, sc.duration_s, initial=sc.initial,
                                                   kicks=sc.disturbance, output_step_s=sc.output_step_s))
    print(f"{sc.duration_s:g} s descent {sc.profile.speed_m_s(0):.1f} -> {np.max(one.speed_m_s):.1f} -> "
          f"{one.speed_m_s[-1]:.1f} m/s, kicks every {sc.disturbance.interval_s:g} s (std {sc.disturbance.std:g}), "
          f"{model.name}")
    print(f"one run:  {one.status:9s} CPU {cpu1:7.1f} s ({sc.duration_s / cpu1:5.1f}x real time), wall {wall1:7.1f} s; "
          f"steer amplitude over the last 20 s "
          f"{np.degrees(np.abs(one.steer_rad[one.t_s > one.t_s[-1] - 20]).max()):.2f} deg")
    if args.skip_chunked:
        return 0
    (last, n, t, steer), cpu2, wall2 = timed(lambda: chunked_ride(model, sc))
    late = t > t[-1] - 20
    print(f"chunked:  {last.status:9s} CPU {cpu2:7.1f} s ({sc.duration_s / cpu2:5.1f}x real time), "
          f"wall {wall2:7.1f} s; "
          f"steer amplitude over the last 20 s {np.degrees(np.abs(steer[late]).max()):.2f} deg; "
          f"{n} Exudyn systems built")
    print(f"ratio: the one run takes {cpu1 / cpu2:.2f}x the CPU time of the chunked ride "
          f"({wall1 / wall2:.2f}x the wall time)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
