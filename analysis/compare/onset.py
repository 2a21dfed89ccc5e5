"""3. Wobble onset on a slow ramp: both models through the same `LinearRamp` from the same kick,
and the isolation runs (static loads, the multibody's ramp loads in the reduced model, a smaller
kick)."""
from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from analysis.compare.common import (DEFAULT_NORMAL_LOAD, DEFAULT_RAMP, DIFFERS, ONSET_BAND_HZ, ONSET_SMALL_KICK,
                                     ONSET_THRESHOLD_DEG, PERTURBATION, RAMP_HOLD_S, TOLERANCES, common_initial,
                                     envelope, say)
from analysis.compare.rows import Row, fmt, judge
from bikes.speed import LinearRamp
from bikes.status import COMPLETED


def wobble_onset(result, profile, threshold_deg: float = ONSET_THRESHOLD_DEG, skip_s: float = 1.0) -> dict:
    """Speed and time at which the wobble-band steer envelope, after its minimum past `skip_s` (the
    decay of the initial kick), first exceeds `threshold_deg`; None if it never does."""
    t = result.t_s
    out = {"threshold_deg": threshold_deg, "onset_speed_m_s": None, "onset_time_s": None,
           "status": result.status, "fall_time_s": result.fall_time_s, "message": result.message}
    if t.size < 400:
        return out
    env = np.degrees(envelope(t, result.steer_rad, ONSET_BAND_HZ))
    late = np.flatnonzero(t >= skip_s)
    i_min = late[np.argmin(env[late])]
    out["minimum_envelope_deg"] = float(env[i_min])
    out["minimum_speed_m_s"] = float(profile.speed_m_s(t[i_min]))
    above = np.flatnonzero(env[i_min:] > threshold_deg)
    if above.size:
        i = i_min + above[0]
        # linear interpolation between the samples around the crossing
        i0 = max(i - 1, 0)
        f = (threshold_deg - env[i0]) / (env[i] - env[i0]) if env[i] != env[i0] else 1.0
        tc = float(t[i0] + f * (t[i] - t[i0]))
        out["onset_time_s"] = tc
        out["onset_speed_m_s"] = float(profile.speed_m_s(tc))
        end = getattr(profile, "t_start_s", 0.0) + getattr(profile, "duration_s", math.inf)
        out["after_ramp_end"] = bool(tc > end)
    return out


def reduced_with_loads(bike, normal_loads_N: tuple[float, float]):
    """The reduced model with its tyres' normal loads (rear, front) replaced (e.g. the load transfer
    of an acceleration, which the constant-speed reduced model leaves out)."""
    import dataclasses

    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(bike)
    model.matrices = dataclasses.replace(model.matrices, normal_loads_N=tuple(float(x) for x in normal_loads_N))
    return model


def compare_onset(bike, ramp: LinearRamp = DEFAULT_RAMP, normal_load: str = DEFAULT_NORMAL_LOAD, isolate: bool = True,
                  thresholds_deg=(0.25, ONSET_THRESHOLD_DEG, 1.0), perturbation: dict | None = None,
                  progress: Callable[[str], None] | None = None) -> dict:
    """Both models through `ramp` (+ `RAMP_HOLD_S` at its end) from the same kick; onset speeds at each
    threshold. With `isolate`: the static-load multibody; the reduced model with the normal loads the
    multibody has during the ramp (mean over its middle: the longitudinal load transfer of the
    acceleration); and reduced, multibody and static-load multibody from a `ONSET_SMALL_KICK` times
    smaller kick with the thresholds as much smaller (a small weave through the onset)."""
    from bikes.multibody import MultibodyBicycle
    from bikes.reduced import ReducedBicycle

    kick = PERTURBATION if perturbation is None else perturbation
    duration = ramp.duration_s + RAMP_HOLD_S
    out = {"ramp": {"start_m_s": ramp.start_m_s, "end_m_s": ramp.end_m_s, "rate_m_s2": ramp.rate_m_s2,
                    "hold_s": RAMP_HOLD_S}, "band_hz": list(ONSET_BAND_HZ), "runs": {}}

    def run(key, model, scale=1.0):
        say(progress, f"ramp {ramp.start_m_s:g} -> {ramp.end_m_s:g} m/s at {ramp.rate_m_s2:g} m/s^2: {key}")
        t0 = time.perf_counter()
        res = model.simulate(ramp, duration, initial=common_initial({k: x * scale for k, x in kick.items()}),
                             output_step_s=0.005)
        quarter, three_quarters = (ramp.t_start_s + f * ramp.ramp_duration_s for f in (0.25, 0.75))
        mid = (res.t_s >= quarter) & (res.t_s <= three_quarters)
        out["runs"][key] = {"wall_time_s": time.perf_counter() - t0, "kick_scale": scale,
                            "onsets": [wobble_onset(res, ramp, th * scale) for th in thresholds_deg],
                            "mean_normal_loads_mid_ramp_N": ([float(res.Fz_rear_N[mid].mean()),
                                                              float(res.Fz_front_N[mid].mean())]
                                                             if mid.any() else None)}
        return out["runs"][key]

    run("reduced", ReducedBicycle(bike))
    mb = run("multibody", MultibodyBicycle(bike, contact="tyre", normal_load=normal_load))
    if isolate:
        static = MultibodyBicycle(bike, contact="tyre", normal_load="static")
        if normal_load != "static":
            run("multibody, static loads", static)
        loads = mb["mean_normal_loads_mid_ramp_N"]
        if loads is not None:
            run("reduced, multibody's ramp loads", reduced_with_loads(bike, loads))
        f = ONSET_SMALL_KICK
        run(f"reduced, kick x{f:g}", ReducedBicycle(bike), f)
        run(f"multibody, kick x{f:g}", MultibodyBicycle(bike, contact="tyre", normal_load=normal_load), f)
        if normal_load != "static":
            run(f"multibody, static loads, kick x{f:g}", static, f)
    return out


def _onset_rows(onset: dict) -> list[Row]:
    runs = onset["runs"]

    def at(key, th):
        return next((o for o in runs[key]["onsets"] if abs(o["threshold_deg"] - th) < 1e-12), None)

    red, mb = at("reduced", ONSET_THRESHOLD_DEG), at("multibody", ONSET_THRESHOLD_DEG)
    r = Row(f"wobble onset speed on the ramp (steer envelope > {ONSET_THRESHOLD_DEG:g} deg)", None, "m/s",
            red["onset_speed_m_s"], mb["onset_speed_m_s"], TOLERANCES["onset_m_s"], "absolute")
    r.verdict = judge(r.reduced, r.multibody, r.tolerance, "absolute")
    if red["onset_speed_m_s"] is not None and mb["onset_speed_m_s"] is None:
        r.verdict = DIFFERS
    parts = []
    for key in runs:
        ons = ", ".join(f"{o['threshold_deg']:g} deg: {fmt(o['onset_speed_m_s'])}"
                        + (f" (at {o['onset_time_s']:.1f} s, in the hold)" if o.get("after_ramp_end") else "")
                        for o in runs[key]["onsets"])
        o = runs[key]["onsets"][0]
        end = "" if o["status"] == COMPLETED else f"; {o['status']} at {o['fall_time_s']:.2f} s"
        loads = runs[key].get("mean_normal_loads_mid_ramp_N")
        if key.startswith("multibody") and loads is not None and "static" not in key:
            end += f"; normal loads mid-ramp {loads[0]:.1f} / {loads[1]:.1f} N (rear / front)"
        parts.append(f"{key}: {ons}{end}")
    r.reason = "; ".join(parts)
    return [r]
