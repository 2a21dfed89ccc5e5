"""Calibrate a bicycle to the paper's published numbers by bounded least squares from several starts.

The paper's parameter tables (Klinger 2014) are not available; `racing-hands-on` is built from
measured public data and its uncertain parameters are fitted here, each within stated plausible
bounds (`PLAUSIBLE_BOUNDS`, each with its source or reason). Linear targets enter the fit as smooth
residuals (real parts and frequencies of the weave and wobble eigenvalues at the target speeds, so
the objective stays defined when a Hopf point moves out of range); the record reports the exact
Hopf speeds of the result.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from analysis.stability import REDUCED_ANGLES, WEAVE, WOBBLE, hopf_points, modes
from analysis.json_data import write_json
from analysis.paper import linear_targets, nonlinear_targets
from bikes.parameters import Bike
from bikes.reduced import ReducedBicycle

# Tomiati, Colombo, Magnani (2018), all at k_beta = 4784.2 N m/rad (section 3), from the package's table
# of the paper's numbers: the Hopf speeds of wobble (unstable above) and weave (stable above), the wobble
# frequency of Figure 6 and the weave frequency of Figure 5.
PAPER_TARGETS = linear_targets()
# Nonlinear targets (section 3.2, from the continuation of the cycles born at the two Hopf points).
PAPER_NONLINEAR_TARGETS = nonlinear_targets()
_NONLINEAR_SCALE_M_S = 0.02

# Plausible bounds: (lower, upper, reason). Paths as in Bike.with_overrides.
PLAUSIBLE_BOUNDS = {
    "rider_arms.mass_kg": (0.93, 3.74, "between the rider's hands alone and hands + forearms (docs/racing-hands-on.md, "
                                       "Yeadon model of rider Jason, Moore 2012)"),
    "rider_arms.steer_damping_Nms_rad": (0.2, 8.0, "passive hands-on arm damping about the steer axis: order 1 "
                                                   "N m s/rad (relaxed grip) to several (firm grip); Tomiati 2018 "
                                                   "section 4 treats "
                                                   "a firm grip as extra steering damping"),
    "rider_arms.steer_stiffness_Nm_rad": (0.0, 40.0, "passive arm stiffness about the steer axis, small against the "
                                                     "trail-induced steer stiffness at speed"),
    "tyres.relaxation_length_alpha_m": (0.03, 0.30, "bicycle tyre relaxation lengths: ~0.1 m (first measurement) to "
                                                    "0.2-0.3 m (VTI Rapport 952); racing tyres at high pressure short"),
    "tyres.relaxation_length_gamma_m": (0.03, 0.30, "same range as the side-slip relaxation length"),
    "frame_twist.axis_height_m": (0.55, 0.75, "between the front hub region and the upper head-tube bearing of a "
                                              "700c racing frame (docs/racing-hands-on.md)"),
    "frame_twist.damping_Nms_rad": (0.0, 6.0, "structural damping of the head-tube/fork twist: damping ratio up to "
                                              "~0.1 of the ~23 Hz twist mode"),
    # The rider's posture (trunk 55 deg from vertical, hands on the hoods) is an assumption: a trunk
    # angle of 45-65 deg moves the rider's centre of mass by a few cm and the inertias by ~15 %.
    "rear_frame.com_x_m": (0.38, 0.45, "rider posture: trunk angle 45-65 deg (docs/racing-hands-on.md, "
                                       "measured 0.4155)"),
    "rear_frame.com_z_m": (-1.06, -0.97, "rider posture: trunk angle 45-65 deg (measured -1.014)"),
    "rear_frame.inertia_xx_kg_m2": (7.6, 10.3, "rider posture +-15 % of the Yeadon value 8.912"),
    "rear_frame.inertia_zz_kg_m2": (3.7, 5.0, "rider posture +-15 % of the Yeadon value 4.373"),
    "rear_frame.inertia_xz_kg_m2": (1.4, 2.6, "rider posture +-30 % of the Yeadon value 1.993"),
}
DEFAULT_FREE = ("rider_arms.mass_kg", "rider_arms.steer_damping_Nms_rad", "rider_arms.steer_stiffness_Nm_rad",
                "tyres.relaxation_length_alpha_m",
                "tyres.relaxation_length_gamma_m", "frame_twist.axis_height_m", "frame_twist.damping_Nms_rad",
                "rear_frame.com_z_m", "rear_frame.inertia_xx_kg_m2", "rear_frame.inertia_zz_kg_m2",
                "rear_frame.inertia_xz_kg_m2")

# Residual scales: what counts as one unit of misfit.
_SCALE = {"re_1_s": 0.05, "hz_wobble": 0.1, "hz_weave": 0.05, "slope": 0.5}
_BRACKET_M_S = 0.5  # the mode must change stability within +- this of its target speed


def _mode(model: ReducedBicycle, speed: float, label: str):
    """Least stable mode with `label` at `speed` (None if the model has none)."""
    cands = [m for m in modes(model.straight_running_jacobian(speed), REDUCED_ANGLES) if m.label == label]
    if label == WOBBLE:
        cands = [m for m in cands if 4.0 <= m.frequency_hz <= 15.0] or cands
    return max(cands, key=lambda m: m.eigenvalue.real) if cands else None


def residuals(bike: Bike, targets: dict = PAPER_TARGETS) -> np.ndarray:
    """Smooth misfit of a bike against the linear targets. A target missing from `targets` (left out by
    `analysis.holdout`) adds no residual; a left-out Hopf speed still places the wobble frequency
    residual at the paper's speed."""
    model = ReducedBicycle(bike)
    out = []
    for label, key, sign in ((WOBBLE, "H_wobble_m_s", +1), (WEAVE, "H_weave_m_s", -1)):
        v = targets.get(key, PAPER_TARGETS[key])
        with_speed = key in targets
        with_frequency = label == WOBBLE and "wobble_frequency_hz" in targets
        at = _mode(model, v, label)
        lo = _mode(model, v - _BRACKET_M_S, label)
        hi = _mode(model, v + _BRACKET_M_S, label)
        if at is None or lo is None or hi is None:
            out += [1e3] * (2 * with_speed + with_frequency)
            continue
        if with_speed:
            out.append(at.eigenvalue.real / _SCALE["re_1_s"])
            # unstable above for wobble (sign +1), stable above for weave (sign -1): hinge on the slope
            slope = sign * (hi.eigenvalue.real - lo.eigenvalue.real) / (2 * _BRACKET_M_S)
            out.append(max(0.0, 0.2 - slope) / _SCALE["slope"])
        if with_frequency:
            out.append((at.frequency_hz - targets["wobble_frequency_hz"]) / _SCALE["hz_wobble"])
    if "weave_frequency_13_5_hz" in targets:
        weave = _mode(model, 13.5, WEAVE)
        out.append(1e3 if weave is None else
                   (weave.frequency_hz - targets["weave_frequency_13_5_hz"]) / _SCALE["hz_weave"])
    return np.array(out)


# Scales of the exact linear residuals of the nonlinear stage (what one unit of misfit is).
_EXACT_SCALE = {"H_wobble_m_s": 0.005, "H_weave_m_s": 0.005, "wobble_frequency_hz": 0.02,
                "weave_frequency_13_5_hz": 0.005}


def exact_residuals(bike: Bike, targets: dict = PAPER_TARGETS) -> np.ndarray:
    """Misfit of the exact Hopf speeds and frequencies (`achieved_values`) against the linear
    targets; a missing Hopf point counts 100 units."""
    got = achieved_values(bike)
    return np.array([1e2 if got.get(k) is None else (float(got[k]) - v) / _EXACT_SCALE[k] for k, v in targets.items()])


def nonlinear_points(bike: Bike, speeds=(5.0, 25.0)) -> dict[str, float | None]:
    """NS of the wobble and weave cycles and the fold (LPC) of the weave cycle, by continuing the cycles
    born at the wobble and weave Hopf points (orthogonal collocation, `analysis.continuation`)."""
    from analysis.continuation import continue_cycles
    from analysis.stability import labelled_hopf_points

    model = ReducedBicycle(bike)
    out: dict[str, float | None] = {k: None for k in PAPER_NONLINEAR_TARGETS}
    for hopf, mode in labelled_hopf_points(model, np.linspace(speeds[0], speeds[1], 81)):
        if mode not in (WOBBLE, WEAVE) or out.get(f"NS_{mode}_m_s") is not None:
            continue
        try:
            branch = continue_cycles(model, hopf, bounds=speeds, ntst=60, adapt_mesh=3, h_max=0.3, max_steps=250,
                                     progress=False)
        except Exception:  # a failed continuation is a missing target, not a crash of the fit
            continue
        ns = [sp.parameter for sp in branch.special_points if sp.type == "NS" and sp.located]
        if ns:
            out[f"NS_{mode}_m_s"] = float(ns[0])
        if mode == WEAVE:
            lpc = [sp.parameter for sp in branch.special_points if sp.type == "LPC" and sp.located]
            out["LPC_weave_m_s"] = float(lpc[0]) if lpc else None
    return out


def nonlinear_residuals(bike: Bike, targets: dict = PAPER_NONLINEAR_TARGETS) -> np.ndarray:
    got = nonlinear_points(bike)
    return np.array([1e2 if got.get(k) is None else (got[k] - v) / _NONLINEAR_SCALE_M_S for k, v in targets.items()])


@dataclass
class CalibrationResult:
    bike: Bike
    free: tuple[str, ...]
    values: dict[str, float]
    bounds: dict[str, tuple[float, float, str]]
    targets: dict[str, float]
    achieved: dict[str, float | None]
    residual_norm: float
    on_bound: list[str]
    starts: int
    run_time_s: float
    history: list[dict] = field(default_factory=list)
    settings: dict = field(default_factory=dict)  # how to run it again (`calibrate_from_record`)

    def to_dict(self) -> dict:
        return {"free_parameters": {k: {"value": self.values[k], "lower": self.bounds[k][0], "upper": self.bounds[k][1],
                                        "reason": self.bounds[k][2]} for k in self.free},
                "targets": self.targets, "achieved": self.achieved,
                "differences": {k: (None if self.achieved.get(k) is None else self.achieved[k] - v)
                                for k, v in self.targets.items()},
                "residual_norm": self.residual_norm, "on_bound": self.on_bound, "starts": self.starts,
                "run_time_s": self.run_time_s, "settings": self.settings, "starts_detail": self.history}


def achieved_values(bike: Bike) -> dict[str, float | None]:
    """The exact linear quantities of a bike, comparable with PAPER_TARGETS."""
    model = ReducedBicycle(bike)
    pts = hopf_points(model.straight_running_jacobian, np.arange(5.0, 25.0001, 0.25), REDUCED_ANGLES)
    wob = [p for p in pts if p.mode == WOBBLE and not p.stable_above]
    wea = [p for p in pts if p.mode == WEAVE and p.stable_above]
    weave = _mode(model, 13.5, WEAVE)
    return {"H_wobble_m_s": wob[0].speed_m_s if wob else None,
            "H_weave_m_s": wea[0].speed_m_s if wea else None,
            "wobble_frequency_hz": wob[0].frequency_hz if wob else None,
            "weave_frequency_13_5_hz": None if weave is None else weave.frequency_hz,
            "hopf_points": [p.to_dict() for p in pts]}


# More free parameters than targets: a weak pull towards the measured values (per unit of the bound
# width) picks, among the parameter sets that meet the targets, the one closest to the measurements.
PRIOR_WEIGHT = 0.05
NONLINEAR_PRIOR_WEIGHT = 0.01
# Budget of the nonlinear stage in trust-region steps (scipy's max_nfev, which does not count the
# n finite-difference evaluations of each Jacobian: one step costs n + 1 evaluations, ~1 min for 11).
NONLINEAR_MAX_NFEV = 40
# The nonlinear stage stops as soon as every target is met to these (tighter than the aim of
# 0.05 m/s and 3 %): pushing the residual further only trades the prior against the last millimetres.
STOP_SPEED_M_S = 0.03
STOP_FREQUENCY_REL = 0.02


@dataclass
class _Problem:
    """The fit: free parameter paths, their bounds (lo, hi), the nominal values the prior pulls to."""

    bike: Bike
    free: tuple
    lo: np.ndarray
    hi: np.ndarray
    x_nominal: np.ndarray

    def candidate(self, z):
        """The bike with the free parameters at `z`, or None if that makes an impossible body."""
        from bikes.parameters import BikeParameterError

        try:
            return self.bike.with_overrides(dict(zip(self.free, map(float, z))))
        except BikeParameterError:
            return None

    def prior(self, z, weight):
        return weight * (z - self.x_nominal) / (self.hi - self.lo)

    def values(self, z) -> dict:
        return dict(zip(self.free, map(float, z)))


def _linear_stage(pb: _Problem, targets: dict, points, prior_weight: float, progress: bool):
    """Stage 1: bounded least squares on the smooth linear residuals from each start; (best, history)."""
    from tqdm import tqdm

    n_linear = residuals(pb.bike, targets).size

    def fun(z):
        b = pb.candidate(z)
        fit = np.full(n_linear, 1e2) if b is None else residuals(b, targets)
        return np.concatenate([fit, pb.prior(z, prior_weight)])

    best, history = None, []
    for x0 in tqdm(points, desc="calibration starts", disable=not progress):
        sol = least_squares(fun, x0, bounds=(pb.lo, pb.hi), x_scale=pb.hi - pb.lo, diff_step=1e-4, max_nfev=400)
        history.append({"start": pb.values(x0), "end": pb.values(sol.x), "cost": float(sol.cost),
                        "status": int(sol.status)})
        if best is None or sol.cost < best.cost:
            best = sol
    return best, history


def _nonlinear_stage(pb: _Problem, targets: dict, nonlinear: dict, x0, max_nfev: int, prior_weight: float,
                     checkpoint, progress: bool):
    """Stage 2: exact Hopf speeds and frequencies with the continuation's NS / LPC speeds, from `x0`,
    stopped once every target is met to STOP_SPEED_M_S / STOP_FREQUENCY_REL; the best point so far
    is kept in `checkpoint`. Returns scipy's solution."""
    from tqdm import tqdm

    best_seen = {"cost": math.inf}
    n_res = len(targets) + len(nonlinear)
    bar = tqdm(desc="nonlinear stage (evaluations)", unit="eval", disable=not progress)

    def fun2(z):
        b = pb.candidate(z)
        fit = (np.full(n_res, 1e2) if b is None else
               np.concatenate([exact_residuals(b, targets), nonlinear_residuals(b, nonlinear)]))
        r = np.concatenate([fit, pb.prior(z, prior_weight)])
        cost = 0.5 * float(r @ r)
        bar.update(1)
        bar.set_postfix_str(f"cost {min(cost, best_seen['cost']):.3g}")
        if checkpoint is not None and cost < best_seen["cost"]:  # a long fit can be stopped without loss
            write_json(checkpoint, {"cost": cost, "values": pb.values(z)}, indent=None)
        best_seen["cost"] = min(best_seen["cost"], cost)
        return r

    names = list(targets) + list(nonlinear)
    scales = np.array([_EXACT_SCALE.get(k, _NONLINEAR_SCALE_M_S) for k in names])
    wanted = {**targets, **nonlinear}
    limits = np.array([STOP_FREQUENCY_REL * wanted[k] if k.endswith("_hz") else STOP_SPEED_M_S for k in names])

    def good_enough(intermediate_result):
        if np.all(np.abs(intermediate_result.fun[:n_res] * scales) <= limits):
            raise StopIteration  # scipy ends the fit with status -2 and keeps this point

    # forward differences of 1 % of each bound width: the continuation's speeds are accurate to
    # ~1e-6 m/s, so this step is well above their noise
    span = pb.hi - pb.lo
    sol = least_squares(fun2, x0, bounds=(pb.lo, pb.hi), x_scale=span,
                        diff_step=1e-2 * span / np.maximum(np.abs(x0), 1.0), max_nfev=max_nfev, xtol=1e-5,
                        ftol=1e-4, callback=good_enough)
    bar.close()
    return sol


def _bike_reference(bike: Bike) -> str:
    """How the record names the starting bike: a shipped one by its name, else its path."""
    from bikes.parameters import DATA_DIR

    origin = Path(bike.origin) if bike.origin else None
    return bike.name if origin is None else origin.stem if origin.parent == DATA_DIR else str(origin)


def _check_start(start, free, nonlinear) -> None:
    if start is None:
        return
    missing = set(free) - set(start)
    if missing:
        raise ValueError(f"start: no value for the free parameter(s) {sorted(missing)}")
    if not nonlinear:
        raise ValueError("start: a given start continues the nonlinear stage; use it with nonlinear targets")


def calibrate(bike: Bike, free=DEFAULT_FREE, targets: dict = PAPER_TARGETS, starts: int = 6, seed: int = 0,
              bounds: dict | None = None, progress: bool = True, prior_weight: float = PRIOR_WEIGHT,
              nonlinear: dict | None = None, max_nfev_nonlinear: int = NONLINEAR_MAX_NFEV,
              nonlinear_prior_weight: float = NONLINEAR_PRIOR_WEIGHT, nominal: dict | None = None,
              start: dict | None = None, checkpoint: str | Path | None = None,
              record_nonlinear: bool = True) -> CalibrationResult:
    """Fit the `free` parameters of `bike` within their bounds to the targets.

    Stage 1: the linear targets (smooth eigenvalue residuals) from `starts` starting points (the bike's
    own values and a seeded Latin hypercube), keeping the best least-squares solution. Stage 2 (with
    `nonlinear` targets): from that solution, the exact Hopf speeds and frequencies together with the
    continuation's NS / LPC speeds (~5 s per evaluation), by the same bounded trust-region least
    squares, at most `max_nfev_nonlinear` trust-region steps (each n + 1 evaluations). Both stages add
    a weak pull towards the `nominal` values (default: the bike's own, clipped to the bounds) per unit
    of bound width, which picks the admissible set closest to the measurements when there are more
    parameters than targets. A parameter set that makes an impossible body (e.g. inertias breaking
    the triangle inequality) is a large misfit, not an error.

    `start` ({path: value} of all free parameters, e.g. the checkpoint of an earlier run): skip
    stage 1 and start stage 2 there (a long nonlinear fit continued in a second run)."""
    bounds_override = {k: list(v) for k, v in (bounds or {}).items()}  # recorded: only the caller's bounds
    bounds = {**PLAUSIBLE_BOUNDS, **(bounds or {})}
    free = tuple(free)
    for name in free:
        if name not in bounds:
            raise ValueError(f"--free: no plausible bound is known for {name!r}; known: {sorted(bounds)}")
    lo = np.array([bounds[k][0] for k in free])
    hi = np.array([bounds[k][1] for k in free])
    started = time.time()
    settings = {"bike": _bike_reference(bike), "free": list(free), "starts": starts, "seed": seed,
                "prior_weight": prior_weight, "nominal": dict(nominal or {}), "bounds_override": bounds_override,
                "nonlinear": dict(nonlinear) if nonlinear else None, "max_nfev_nonlinear": max_nfev_nonlinear,
                "nonlinear_prior_weight": nonlinear_prior_weight, "start": dict(start) if start else None}
    _check_start(start, free, nonlinear)
    pb = _Problem(bike, free, lo, hi, np.clip([(nominal or {}).get(k, bike.get(k)) for k in free], lo, hi))
    points = [np.clip([bike.get(k) for k in free], lo, hi)]
    if starts > 1:
        points += list(qmc.scale(qmc.LatinHypercube(d=len(free), seed=seed).random(starts - 1), lo, hi))
    if start is not None:
        points = []
    best, history = _linear_stage(pb, targets, points, prior_weight, progress)
    n_fit = None if best is None else best.fun.size - len(free)
    if nonlinear:
        x0 = np.clip([start[k] for k in free], lo, hi) if start is not None else best.x
        best = _nonlinear_stage(pb, targets, nonlinear, x0, max_nfev_nonlinear, nonlinear_prior_weight,
                                checkpoint, progress)
        history.append({"start": "best linear fit" if start is None else pb.values(x0), "end": pb.values(best.x),
                        "cost": float(best.cost), "status": int(best.status), "nfev": int(best.nfev),
                        "stage": "nonlinear"})
        n_fit = len(targets) + len(nonlinear)
    return _result(pb, best, n_fit, targets, nonlinear, record_nonlinear, bounds, len(points), started, history,
                   settings)


def _result(pb: _Problem, best, n_fit, targets, nonlinear, record_nonlinear, bounds, n_starts, started, history,
            settings) -> CalibrationResult:
    values = pb.values(best.x)
    fitted = pb.bike.with_overrides(values)
    tol = 1e-3 * (pb.hi - pb.lo)
    on_bound = [k for k, x, a, b, t in zip(pb.free, best.x, pb.lo, pb.hi, tol) if x - a < t or b - x < t]
    achieved = achieved_values(fitted)
    all_targets = dict(targets)
    if record_nonlinear or nonlinear:
        achieved.update(nonlinear_points(fitted))
        all_targets.update(nonlinear or PAPER_NONLINEAR_TARGETS)
    return CalibrationResult(bike=fitted, free=pb.free, values=values, bounds={k: bounds[k] for k in pb.free},
                             targets=all_targets, achieved=achieved,
                             residual_norm=float(np.linalg.norm(best.fun[:n_fit])), on_bound=on_bound,
                             starts=n_starts, run_time_s=time.time() - started, history=history,
                             settings=settings)


def calibrate_from_record(record_path: str | Path, progress: bool = True,
                          checkpoint: str | Path | None = None) -> CalibrationResult:
    """Re-run the calibration that wrote `record_path` (its `settings`: starting bike, free
    parameters, bounds, starts, seed, weights, nonlinear targets)."""
    from bikes import load_bike

    rec = json.loads(Path(record_path).read_text())
    st = rec.get("settings")
    if not st:
        raise ValueError(f"{record_path}: the record has no 'settings' (written by an older shimmy calibrate)")
    base = st["bike"]
    if not Path(base).exists():  # a shipped bike named by its file in another checkout
        base = Path(base).stem
    return calibrate(load_bike(base), free=st["free"], starts=st["starts"], seed=st["seed"],
                     bounds={k: tuple(v) for k, v in st.get("bounds_override", {}).items()} or None,
                     prior_weight=st["prior_weight"], nonlinear=st.get("nonlinear"),
                     max_nfev_nonlinear=st.get("max_nfev_nonlinear", NONLINEAR_MAX_NFEV),
                     nonlinear_prior_weight=st.get("nonlinear_prior_weight", NONLINEAR_PRIOR_WEIGHT),
                     nominal=st.get("nominal") or None, start=st.get("start"), progress=progress,
                     checkpoint=checkpoint)


def write_calibration(result: CalibrationResult, out_toml: str | Path) -> Path:
    """The calibrated bike (TOML, sources say what was fitted) and its record (JSON beside it)."""
    out_toml = Path(out_toml)
    sources = dict(result.bike.sources)
    when = time.strftime("%Y-%m-%d")
    for path, value in result.values.items():
        section, attr = path.split(".", 1)
        key = _toml_key(section, attr)
        lo, hi, reason = result.bounds[path]
        sources[f"{section}.{key}"] = (f"calibrated by `shimmy calibrate` ({when}) to Tomiati 2018 targets "
                                       f"{sorted(result.targets)}; bounds [{lo}, {hi}]: {reason}")
    bike = Bike(**{**result.bike.__dict__, "sources": sources, "name": out_toml.stem,
                   "description": f"{result.bike.description}; calibrated to Tomiati 2018 ({when})"})
    bike.save(out_toml)
    record = out_toml.with_suffix(".calibration.json")
    write_json(record, result.to_dict(), indent=1)
    return record


def _toml_key(section: str, attr: str) -> str:
    from bikes.parameters import _OPTIONAL_SECTIONS, _SECTIONS, _TYRE_FIELDS

    fields = _TYRE_FIELDS if section == "tyres" else {**_SECTIONS, **_OPTIONAL_SECTIONS}[section][1]
    return next(f.key for f in fields if f.attr == attr)
