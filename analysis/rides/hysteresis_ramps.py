"""The ramps of the hysteresis study: one ride there and back per acceleration and its analysis
(`RampTask`), run one after the other or on the sweep engine's workers (`run_ramps`).

A `RampTask` is picklable (the bike, the settings, the wobble-cycle reference) and returns JSON:
the analysed `SweepRun` with its decimated trace, and the ride's states at the end of the settling
hold and of the hold at the turn speed (where `quasi_static_check` starts). With `workers` > 1 the
ramps run in parallel processes (`analysis.sweep.engine.run_sweep`, memory store): worth it for the
multibody, whose slow ramps take minutes each; the reduced model's take seconds.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from analysis.rides.hysteresis_result import SweepRun
from analysis.rides.onset import detect_wobble
from bikes.status import COMPLETED, FAILED
from scenarios.profiles import there_and_back
from scenarios.ride import Kicks, simulate_ride


def _phase(t, knots):
    t_turn, t_hold_end, t_back = knots
    if t < t_turn:
        return "approach"
    if t < t_hold_end:
        return "hold"
    if t <= t_back:
        return "return"
    return "end"


def _analyse_sweep_run(res, a, start, turn, hold_s, settle_s, threshold_g, band, min_duration_s, hopf_speed, slope,
                       reference=None, fraction=None):
    t, v = res.t_s, res.speed_m_s
    t_turn = settle_s + abs(turn - start) / a
    knots = (t_turn, t_turn + hold_s, t_turn + hold_s + abs(turn - start) / a)
    trace = {}
    if t.size < 64:
        return SweepRun(a, res.status, None, None, None, None, None, None, None, 0.0, None, None, None, trace,
                        fall_time_s=res.fall_time_s)
    ref = None if reference is None else reference.amplitude_at(v)
    ana = detect_wobble(t, res.lateral_acceleration_g, v, threshold_g, band, min_duration_s,
                        reference_g=ref, fraction=None if ref is None else fraction)
    level = ana.envelope_g if ref is None else ana.envelope_g / ref
    step = max(1, int(round(0.05 / float(np.median(np.diff(t))))))
    trace = {"speed_m_s": v[::step].tolist(), "envelope_g": ana.envelope_g[::step].tolist(),
             "level": level[::step].tolist(), "t_s": t[::step].tolist()}
    onset = ana.onset
    on_v = on_t = on_ph = off_v = off_t = off_ph = width = bound = None
    up = turn > start
    if onset is not None:
        on_t, on_v, on_ph = onset.t_start_s, onset.speed_start_m_s, _phase(onset.t_start_s, knots)
        after = [e for e in ana.episodes if e.t_start_s >= onset.t_start_s]
        last = after[-1]
        if res.status != COMPLETED:
            off_ph = res.status  # fell / failed: the loop is not closed
        elif last.t_end_s is not None:
            off_t, off_v, off_ph = last.t_end_s, last.speed_end_m_s, _phase(last.t_end_s, knots)
        else:
            off_ph = "never"
        if on_ph == "approach" and off_ph == "return":  # "end": still on after the ramp, loop not closed
            width = (on_v - off_v) if up else (off_v - on_v)
        else:
            on_eff = on_v if on_ph == "approach" else (turn if on_ph == "hold" else None)
            off_eff = off_v if off_ph == "return" else (start if off_ph in ("end", "never") else None)
            if on_eff is not None and off_eff is not None:
                bound = (on_eff - off_eff) if up else (off_eff - on_eff)
    # noise floor: median level on the approach while the ramp has not reached the Hopf speed (or,
    # if the ramp does not cross it, over the second half of the settling hold)
    crosses = hopf_speed is not None and min(start, turn) < hopf_speed < max(start, turn)
    crossing_t = (settle_s + abs(hopf_speed - start) / a) if crosses else None
    t_floor_end = crossing_t if crossing_t is not None else settle_s
    sel = (t > 0.5 * settle_s) & (t < t_floor_end)
    floor = float(np.median(ana.envelope_g[sel])) if sel.sum() > 16 else None
    pred = None
    if ref is None and crossing_t is not None and slope and floor and floor < threshold_g:
        pred = math.sqrt(2 * a * math.log(threshold_g / floor) / slope)
    return SweepRun(acceleration_m_s2=a, status=res.status, onset_speed_m_s=on_v, onset_time_s=on_t, onset_phase=on_ph,
                    disappearance_speed_m_s=off_v, disappearance_time_s=off_t, disappearance_phase=off_ph,
                    width_m_s=width, peak_g=ana.peak_g, frequency_hz=ana.dominant_frequency_hz,
                    noise_floor_g=floor, predicted_onset_delay_m_s=pred, trace=trace, width_lower_bound_m_s=bound,
                    fall_time_s=res.fall_time_s)




def _state_at(res, t: float) -> dict:
    k = int(np.clip(np.searchsorted(res.t_s, t), 0, res.t_s.size - 1))
    return {name: float(x) for name, x in zip(res.state_names, res.states[:, k])}


@dataclass
class RampTask:
    """One ramp of the study on `model_kind` ("reduced" | "multibody") of `bike`: `settings` are the
    resolved study's numbers (start/turn speeds m/s, hold/settle/hold_end s, threshold g, onset
    fraction, band Hz, min_duration s, initial state, kicks), `hopf` (speed m/s, growth slope 1/s per
    m/s) and the wobble-cycle `reference` of that model."""

    model_kind: str
    bike: Any
    settings: dict
    hopf_speed_m_s: float | None
    slope_per_m_s: float | None
    reference: Any = None
    progress: bool = False

    name = "shimmy.hysteresis-ramp"
    version = "1"

    def model(self):
        if self.model_kind == "multibody":
            from bikes.multibody import MultibodyBicycle

            return MultibodyBicycle(self.bike, contact="tyre")
        from bikes.reduced import ReducedBicycle

        return ReducedBicycle(self.bike)

    def __call__(self, point: dict, model=None) -> dict:
        s, a = self.settings, float(point["acceleration_m_s2"])
        prof = there_and_back(s["start_m_s"], s["turn_m_s"], a, s["hold_s"], t_start_s=s["settle_s"],
                              hold_end_s=s["hold_end_s"])
        options = {"progress": self.progress} if self.model_kind == "multibody" else {}
        model = self.model() if model is None else model
        res = simulate_ride(model, prof, prof.duration_s, initial=dict(s["initial"] or {}), kicks=Kicks(**s["kicks"]),
                            **options)
        run = _analyse_sweep_run(res, a, s["start_m_s"], s["turn_m_s"], s["hold_s"], s["settle_s"], s["threshold_g"],
                                 tuple(s["band_hz"]), s["min_duration_s"], self.hopf_speed_m_s, self.slope_per_m_s,
                                 self.reference, s["onset_fraction"])
        states = None
        if res.status == COMPLETED and res.states is not None:
            t_turn = s["settle_s"] + abs(s["turn_m_s"] - s["start_m_s"]) / a
            states = [_state_at(res, s["settle_s"]), _state_at(res, t_turn + s["hold_s"])]
        return {"run": dataclasses.asdict(run), "states": states, "message": res.message}


def _failed_run(a: float, message: str) -> SweepRun:
    """A ramp whose worker raised: recorded as a failed ride, the study goes on."""
    return SweepRun(a, FAILED, None, None, None, None, None, FAILED, None, 0.0, None, None, None,
                    trace={"error": message})


def run_ramps(task: RampTask, accelerations_m_s2, workers: int = 1, progress: bool = False, model=None):
    """(runs, states) of every acceleration, in order: in this process (`workers` 1; on `model` if
    given) or on `workers` processes of the sweep engine. states[k]: [below, above] state dicts, or
    None (ride not completed)."""
    from tqdm import tqdm

    accs = [float(a) for a in accelerations_m_s2]
    outs = []
    if workers <= 1 or len(accs) < 2:
        model = task.model() if model is None else model
        for a in tqdm(accs, desc=f"hysteresis ({task.model_kind})", unit="ramp", disable=not progress):
            outs.append(task({"acceleration_m_s2": a}, model))
    else:
        from analysis.sweep.engine import run_sweep

        sweep = run_sweep(dataclasses.replace(task, progress=False), [{"acceleration_m_s2": a} for a in accs],
                          workers=min(workers, len(accs)), progress=progress,
                          description=f"hysteresis ({task.model_kind})")
        for a, rec in zip(accs, sweep.records):
            ok = rec is not None and rec.get("result") is not None
            outs.append(rec["result"] if ok else {"run": None, "states": None,
                                                 "message": "no record" if rec is None else str(rec.get("error"))})
            if not ok:
                outs[-1]["acceleration_m_s2"] = a
    runs = [SweepRun(**o["run"]) if o["run"] is not None else _failed_run(o["acceleration_m_s2"], o["message"])
            for o in outs]
    return runs, [o["states"] for o in outs]

