"""What sets the weave-cycle frequency at 13.5 m/s (paper 0.91 Hz) and the roll/yaw-rate phase on the wobble
cycle at 15 m/s (paper 180 deg): parameter sensitivities of these and of the seven calibration targets, and
the linearised trade-off of adding them to the calibration.

Quantities of a bike (`quantities`): the four linear targets (`analysis.calibration.achieved_values`), the
three NS / LPC speeds of the continuation (`nonlinear_points`), and from settled runs of the reduced model
(`cycle_measures`) the cycle frequencies, by the mean period between upward zero crossings (roll rate on the
weave cycle, steer rate on the wobble cycle: resolution ~1e-6 Hz, where a spectrum peak over the window
resolves ~1e-3), and the roll-rate vs yaw-rate phase at that frequency (`analysis.regimes.phase_lead_deg`); the
phase of the same pair in the linear wobble eigenvector at 15 m/s is recorded beside it.

Sensitivities (`sensitivities`): forward differences, one parameter at a time, from a base bike; each row
is written to a JSON record as soon as it is computed, so that a killed run resumes.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bikes.parameters import Bike
from bikes.status import COMPLETED
from analysis.json_data import write_json

WEAVE_RUN_S, WOBBLE_RUN_S = 500.0, 200.0
_KICK = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}

# Parameters and their finite-difference steps (unit of the parameter): the calibration's free parameters at
# 1 % of their bound width (as its nonlinear stage), and other candidates named in the issue.
STEPS = {
    "rider_arms.mass_kg": 0.0281, "rider_arms.steer_damping_Nms_rad": 0.078,
    "rider_arms.steer_stiffness_Nm_rad": 0.4, "tyres.relaxation_length_alpha_m": 0.0027,
    "tyres.relaxation_length_gamma_m": 0.0027, "frame_twist.axis_height_m": 0.002,
    "frame_twist.damping_Nms_rad": 0.06, "rear_frame.com_z_m": 0.0009, "rear_frame.inertia_xx_kg_m2": 0.027,
    "rear_frame.inertia_zz_kg_m2": 0.013, "rear_frame.inertia_xz_kg_m2": 0.012, "rear_frame.com_x_m": 0.0007,
    "geometry.trail_m": 0.001, "front_frame.inertia_zz_kg_m2": 0.005, "front_frame.inertia_xx_kg_m2": 0.005,
    "tyres.scale": 0.01,
}


def mean_frequency_hz(t_s: np.ndarray, x: np.ndarray) -> float | None:
    """Mean frequency from the upward zero crossings of x - mean(x) (linear interpolation); None if fewer
    than three crossings."""
    y = x - x.mean()
    i = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if i.size < 3:
        return None
    tc = t_s[i] - y[i] * (t_s[i + 1] - t_s[i]) / (y[i + 1] - y[i])
    return float((i.size - 1) / (tc[-1] - tc[0]))


def _cycle(model, speed_m_s: float, duration_s: float, signal: str) -> dict:
    from analysis.regimes import classify, phase_lead_deg

    res = model.simulate(speed_m_s, duration_s, initial=_KICK)
    reg = classify(res)
    late = res.t_s >= 0.6 * duration_s
    t = res.t_s[late]
    f = mean_frequency_hz(t, res.outputs[signal][late]) if res.status == COMPLETED else None
    phase = None if f is None else phase_lead_deg(t, res.roll_rate_rad_s[late], res.yaw_rate_rad_s[late], f)
    return {"regime": reg.regime, "frequency_hz": f, "phase_roll_vs_yaw_deg": phase,
            "amplitudes": dict(reg.amplitudes)}


def wobble_eigenvector_phase_deg(model, speed_m_s: float = 15.0) -> float | None:
    """Roll-rate vs yaw-rate phase (deg) in the least stable wobble eigenvector at `speed_m_s`."""
    from analysis.stability import REDUCED_ANGLES, WOBBLE, modes

    A = model.straight_running_jacobian(speed_m_s)
    cands = [m for m in modes(A, REDUCED_ANGLES) if m.label == WOBBLE and 4.0 <= m.frequency_hz <= 15.0]
    if not cands:
        return None
    lam = max(cands, key=lambda m: m.eigenvalue.real).eigenvalue
    w, V = np.linalg.eig(A)
    vec = V[:, int(np.argmin(np.abs(w - lam)))]
    from bikes.reduced import IDX

    return float(math.degrees(np.angle(vec[IDX["roll_rate_rad_s"]] / vec[IDX["yaw_rate_rad_s"]])))


def cycle_measures(bike: Bike) -> dict:
    """Weave cycle at 13.5 m/s and wobble cycle at 15 m/s of the reduced model (see the module doc)."""
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(bike)
    weave = _cycle(model, 13.5, WEAVE_RUN_S, "roll_rate_rad_s")
    wobble = _cycle(model, 15.0, WOBBLE_RUN_S, "steer_rate_rad_s")
    return {"weave_cycle_13_5_hz": weave["frequency_hz"] if weave["regime"] == "weave" else None,
            "weave_phase_13_5_deg": weave["phase_roll_vs_yaw_deg"],
            "wobble_cycle_15_hz": wobble["frequency_hz"] if wobble["regime"] == "wobble" else None,
            "wobble_phase_15_deg": wobble["phase_roll_vs_yaw_deg"],
            "wobble_eigvec_phase_15_deg": wobble_eigenvector_phase_deg(model),
            "regimes": [weave["regime"], wobble["regime"]],
            "wobble_amplitudes_15": wobble["amplitudes"], "weave_amplitudes_13_5": weave["amplitudes"]}


def quantities(bike: Bike) -> dict:
    """Linear targets, NS / LPC speeds and the cycle measures of a bike (numbers or None)."""
    from analysis.calibration import achieved_values, nonlinear_points

    lin = achieved_values(bike)
    out = {k: (None if v is None else float(v)) for k, v in lin.items() if k != "hopf_points"}
    out.update(nonlinear_points(bike))
    out.update(cycle_measures(bike))
    return out


@dataclass
class Sensitivities:
    base: dict
    rows: dict = field(default_factory=dict)  # parameter -> {"step": .., "value": .., "quantities": {..}, "time_s"}

    def derivative(self, parameter: str, quantity: str) -> float | None:
        row = self.rows.get(parameter)
        a, b = self.base.get(quantity), None if row is None else row["quantities"].get(quantity)
        if not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
            return None
        d = b - a
        if quantity.endswith("phase_15_deg") or quantity.endswith("phase_13_5_deg"):
            d = (d + 180.0) % 360.0 - 180.0  # phases wrap
        return d / row["step"]

    def to_dict(self) -> dict:
        return {"base": self.base, "rows": self.rows}


def sensitivities(bike: Bike, steps: dict = STEPS, record: str | Path | None = None,
                  progress: bool = True) -> Sensitivities:
    """Forward-difference sensitivities of `quantities` to each parameter of `steps` (record: resumes)."""
    from tqdm import tqdm

    record = None if record is None else Path(record)
    if record is not None and record.exists():
        data = json.loads(record.read_text())
        out = Sensitivities(base=data["base"], rows=data["rows"])
    else:
        out = Sensitivities(base=quantities(bike))
    for path in tqdm([p for p in steps if p not in out.rows], desc="sensitivities", disable=not progress):
        started = time.time()
        value = float(bike.get(path)) + steps[path]
        q = quantities(bike.with_overrides({path: value}))
        out.rows[path] = {"step": steps[path], "value": value, "quantities": q, "time_s": time.time() - started}
        if record is not None:
            write_json(record, out.to_dict(), indent=1, default=float)
    if record is not None:
        write_json(record, out.to_dict(), indent=1, default=float)
    return out


# Tolerances (one unit of misfit): the tests' 0.01 m/s on the Hopf speeds and 0.05 m/s on NS / LPC, 3 % on
# frequencies (0.05 Hz on the wobble frequency at the Hopf point), 20 deg on the wobble phase.
TOLERANCES = {"H_wobble_m_s": 0.01, "H_weave_m_s": 0.01, "wobble_frequency_hz": 0.05,
              "weave_frequency_13_5_hz": 0.02, "NS_wobble_m_s": 0.05, "NS_weave_m_s": 0.05, "LPC_weave_m_s": 0.05,
              "weave_cycle_13_5_hz": 0.0273, "wobble_phase_15_deg": 20.0}


def paper_values() -> dict:
    """The paper's value of every quantity of the trade-off (the wobble phase as -180, the side it is on)."""
    from analysis.calibration import PAPER_NONLINEAR_TARGETS, PAPER_TARGETS
    from analysis.holdout import paper_cycle_frequencies

    return {**PAPER_TARGETS, **PAPER_NONLINEAR_TARGETS,
            "weave_cycle_13_5_hz": paper_cycle_frequencies()["weave_cycle_13_5_hz"], "wobble_phase_15_deg": -180.0}


def linear_tradeoff(sens: Sensitivities, targets: list[str], base: Bike, weights: dict | None = None,
                    prior_weight: float = 0.01) -> tuple[dict, dict]:
    """Parameter change that fits `targets` (in units of TOLERANCES, times `weights`) in the linearised model
    q(p0 + dp) = q0 + S dp, each parameter kept inside its plausible bound (`PLAUSIBLE_BOUNDS`; parameters
    without one are not moved), with a weak pull towards dp = 0 per bound width (bounded least squares,
    `scipy.optimize.lsq_linear`). Returns ({parameter: change}, {quantity: predicted value})."""
    from scipy.optimize import lsq_linear

    from analysis.calibration import PLAUSIBLE_BOUNDS

    paper, weights = paper_values(), weights or {}
    params = [p for p in sens.rows if p in PLAUSIBLE_BOUNDS
              and all(sens.derivative(p, q) is not None for q in TOLERANCES)]
    S = np.array([[sens.derivative(p, q) for p in params] for q in targets])
    scale = np.array([weights.get(q, 1.0) / TOLERANCES[q] for q in targets])
    r0 = np.array([sens.base[q] - paper[q] for q in targets])
    lo = np.array([PLAUSIBLE_BOUNDS[p][0] - base.get(p) for p in params])
    hi = np.array([PLAUSIBLE_BOUNDS[p][1] - base.get(p) for p in params])
    A = np.vstack([S * scale[:, None], prior_weight * np.diag(1.0 / (hi - lo))])
    b = np.concatenate([-r0 * scale, np.zeros(len(params))])
    dp = lsq_linear(A, b, bounds=(np.minimum(lo, 0.0), np.maximum(hi, 0.0))).x
    predicted = {q: sens.base[q] + sum(sens.derivative(p, q) * d for p, d in zip(params, dp)) for q in TOLERANCES}
    return dict(zip(params, map(float, dp))), predicted


LINEARISED = ("NS_wobble_m_s", "NS_weave_m_s", "LPC_weave_m_s")  # from the sensitivities inside the fit loop


def fit_extra_targets(bike: Bike, sens: Sensitivities, targets: list[str], prior_weight: float = 0.05,
                      max_nfev: int = 8, checkpoint: str | Path | None = None, progress: bool = True) -> dict:
    """Refit the calibration's free parameters (`DEFAULT_FREE`, within `PLAUSIBLE_BOUNDS`) from `bike` to
    `targets` (misfits in TOLERANCES), by bounded trust-region least squares with forward differences of 1 %
    of each bound width, as the calibration's stage 2. Inside the loop the Hopf speeds, the linear
    frequencies and the cycle measures are exact, the NS / LPC speeds linearised with `sens` (a continuation
    per evaluation would cost ~20 s more; a missing sensitivity counts 0); the result is then evaluated
    exactly (`quantities`). `checkpoint`: the best point so far, written as the fit goes."""
    from scipy.optimize import least_squares
    from tqdm import tqdm

    from analysis.calibration import DEFAULT_FREE, PLAUSIBLE_BOUNDS, achieved_values
    from bikes.parameters import BikeParameterError

    paper, free = paper_values(), list(DEFAULT_FREE)
    lo = np.array([PLAUSIBLE_BOUNDS[p][0] for p in free])
    hi = np.array([PLAUSIBLE_BOUNDS[p][1] for p in free])
    x0 = np.array([bike.get(p) for p in free])
    best = {"cost": math.inf}
    bar = tqdm(desc="fit (evaluations)", unit="eval", disable=not progress)

    def fun(z):
        bar.update(1)
        try:
            b = bike.with_overrides(dict(zip(free, map(float, z))))
        except BikeParameterError:
            return np.full(len(targets) + len(free), 1e2)
        q = {k: v for k, v in achieved_values(b).items() if k != "hopf_points"}
        if any(k.startswith(("weave_cycle", "wobble_phase")) for k in targets):
            q.update(cycle_measures(b))
        for k in LINEARISED:
            q[k] = sens.base[k] + sum((sens.derivative(p, k) or 0.0) * (zi - xi) for p, zi, xi in zip(free, z, x0))
        r = [1e2 if q.get(k) is None else (float(q[k]) - paper[k]) / TOLERANCES[k] for k in targets]
        r = np.concatenate([r, prior_weight * (z - x0) / (hi - lo)])
        cost = 0.5 * float(r @ r)
        if checkpoint is not None and cost < best["cost"]:
            best["cost"] = cost
            write_json(Path(checkpoint), {"cost": cost, "values": dict(zip(free, map(float, z)))}, indent=None)
        return r

    sol = least_squares(fun, x0, bounds=(lo, hi), x_scale=hi - lo, max_nfev=max_nfev,
                        diff_step=1e-2 * (hi - lo) / np.maximum(np.abs(x0), 1.0), xtol=1e-5, ftol=1e-4)
    bar.close()
    values = dict(zip(free, map(float, sol.x)))
    achieved = quantities(bike.with_overrides(values))
    return {"targets": targets, "values": values, "cost": float(sol.cost), "nfev": int(sol.nfev),
            "status": int(sol.status), "achieved": {q: achieved.get(q) for q in TOLERANCES},
            "misfit_in_tolerances": {q: None if achieved.get(q) is None else (achieved[q] - paper[q]) / TOLERANCES[q]
                                     for q in TOLERANCES}}


def constrained_rate(sens: Sensitivities, quantity: str, keep: list[str]) -> tuple[float, dict]:
    """First-order rate of change of `quantity` per bound width of parameter move (the calibration's free
    parameters with a plausible bound, scaled by their widths) along the best direction that leaves the
    `keep` quantities unchanged: the norm of its gradient projected on the null space of their Jacobian.
    Returns (rate, {parameter: component of that unit direction})."""
    from analysis.calibration import PLAUSIBLE_BOUNDS

    params = [p for p in sens.rows if p in PLAUSIBLE_BOUNDS
              and all(sens.derivative(p, q) is not None for q in [quantity, *keep])]
    width = np.array([PLAUSIBLE_BOUNDS[p][1] - PLAUSIBLE_BOUNDS[p][0] for p in params])
    S = np.array([[sens.derivative(p, q) for p in params] for q in keep]) * width
    g = np.array([sens.derivative(p, quantity) for p in params]) * width
    _, sv, Vt = np.linalg.svd(S)
    N = Vt[int((sv > 1e-9 * sv[0]).sum()):].T
    gp = N @ (N.T @ g)
    rate = float(np.linalg.norm(gp))
    return rate, dict(zip(params, map(float, gp / rate))) if rate > 0 else {}
