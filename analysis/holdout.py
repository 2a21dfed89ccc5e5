"""Held-out check of the calibration: fit with each of the paper's targets left out in turn and compare
the model's value of that target (a prediction: the fit never saw it) with the paper's.

`racing-hands-on` meets all seven published numbers because it was fitted to them (11 parameters), so
its agreement with them is no measure of fidelity. Leaving one target out and refitting from the
measured bicycle (`racing-hands-on-measured`) with the same method (`analysis.calibration.calibrate`:
same free parameters, bounds, starts, seed, prior) shows how well the others determine it.

Two stages, as in the calibration:

* ``stage="linear"``: stage 1 only (the four linear targets: Hopf speeds and frequencies). Each linear
  target is left out in turn; the three nonlinear targets (NS and LPC speeds of the continuation) are
  never fitted in this stage, so the fit to all four linear targets predicts them.
* ``stage="nonlinear"``: both stages with each of the seven targets left out in turn (~20-60 min a fit).

Every fit also predicts two numbers the calibration never fits: the frequency of the weave cycle at
13.5 m/s and of the wobble cycle at 15 m/s (the paper's time simulations, Figures 5 and 7: 0.91 and
7.77 Hz; note the fitted `weave_frequency_13_5_hz` is the linear eigenfrequency there, not the cycle's).

The record is written atomically after every finished fit; a run given the same record path resumes
(finished fits are kept, a nonlinear fit killed mid-way restarts stage 2 from its checkpoint).
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from analysis.calibration import (DEFAULT_FREE, PAPER_NONLINEAR_TARGETS, PAPER_TARGETS, PRIOR_WEIGHT,
                                  calibrate)
from analysis.paper import paper_targets
from bikes.parameters import Bike
from analysis.json_data import write_json

STAGES = ("linear", "nonlinear")
ALL_TARGETS = {**PAPER_TARGETS, **PAPER_NONLINEAR_TARGETS}
CYCLE_RUN_S = 500.0  # settled at 13.5 and 15 m/s (tests/analysis/test_calibration.py, SETTLE_S)
_KICK = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}


def paper_cycle_frequencies() -> dict[str, float]:
    """The paper's cycle frequencies from its time simulations (Hz), never fitted by the calibration."""
    sims = paper_targets()["time_simulations_k_beta_4784_2"]
    return {"weave_cycle_13_5_hz": sims["v13.5"]["frequency_hz"], "wobble_cycle_15_hz": sims["v15.0"]["frequency_hz"]}


def cycle_frequencies(bike: Bike) -> dict[str, float | None]:
    """Weave-cycle frequency at 13.5 m/s and wobble-cycle frequency at 15 m/s (Hz) of the reduced model,
    from 500 s runs after a small kick (`analysis.regimes.classify`); None where that cycle is not the
    attractor (e.g. the bicycle fell)."""
    from analysis.regimes import classify
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(bike)
    weave = classify(model.simulate(13.5, CYCLE_RUN_S, initial=_KICK))
    wobble = classify(model.simulate(15.0, CYCLE_RUN_S, initial=_KICK))
    return {"weave_cycle_13_5_hz": weave.weave_frequency_hz if "weave" in weave.regime else None,
            "wobble_cycle_15_hz": wobble.wobble_frequency_hz if "wobble" in wobble.regime else None,
            "regime_13_5": weave.regime, "regime_15": wobble.regime}


def missing_hopf_note(bike: Bike, achieved: dict) -> str:
    """Why a Hopf speed is None: the mode's growth rate (1/s) at both ends of the 5-25 m/s search."""
    from analysis.stability import REDUCED_ANGLES, WEAVE, WOBBLE, modes
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(bike)
    notes = []
    for key, label in (("H_wobble_m_s", WOBBLE), ("H_weave_m_s", WEAVE)):
        if achieved.get(key) is not None:
            continue
        rates = []
        for v in (5.0, 25.0):
            cands = [m for m in modes(model.straight_running_jacobian(v), REDUCED_ANGLES) if m.label == label]
            rates.append("none" if not cands else f"{max(m.eigenvalue.real for m in cands):+.3f} 1/s")
        notes.append(f"no {label} Hopf point in 5-25 m/s: growth rate {rates[0]} at 5 m/s, {rates[1]} at 25 m/s")
    return "; ".join(notes)


@dataclass
class HeldOutFit:
    """One fit. `left_out`: the target it did not see (None: the fit to every target of the stage).
    `achieved`: the model's value of every target at the fitted parameters (speeds m/s, frequencies
    Hz); `fitted` names those that were fitted, all others are predictions."""

    left_out: str | None
    fitted: list[str]
    achieved: dict[str, float | None]
    # weave_cycle_13_5_hz, wobble_cycle_15_hz (None: not that regime), regime_13_5, regime_15
    cycle_frequencies_hz: dict
    values: dict[str, float]
    residual_norm: float
    on_bound: list[str]
    run_time_s: float
    resumed: bool = False
    note: str = ""  # e.g. why a Hopf speed is missing

    @property
    def predicted(self) -> float | None:
        return None if self.left_out is None else self.achieved.get(self.left_out)

    @property
    def error(self) -> float | None:
        """Predicted minus paper, in the target's unit (m/s or Hz)."""
        p = self.predicted
        return None if p is None else p - ALL_TARGETS[self.left_out]

    def worst_fitted_miss(self) -> tuple[str, float] | None:
        """The fitted target farthest from the paper (name, achieved - paper)."""
        misses = [(k, self.achieved[k] - ALL_TARGETS[k]) for k in self.fitted if self.achieved.get(k) is not None]
        return max(misses, key=lambda kv: abs(kv[1]) / _tolerance(kv[0])) if misses else None


def _tolerance(name: str) -> float:
    """The project's tolerance for a target: 0.05 m/s on speeds, 3 % on frequencies."""
    return 0.03 * ALL_TARGETS.get(name, 1.0) if name.endswith("_hz") else 0.05


@dataclass
class HoldoutResult:
    stage: str
    bike: str
    fits: list[HeldOutFit]
    settings: dict
    paper: dict = field(default_factory=lambda: {**ALL_TARGETS, **paper_cycle_frequencies()})

    def fit(self, left_out: str | None) -> HeldOutFit | None:
        return next((f for f in self.fits if f.left_out == left_out), None)

    def prediction(self, target: str) -> tuple[float | None, HeldOutFit | None]:
        """The held-out value of `target`: from the fit that left it out, or (a linear-stage NS / LPC
        speed, never fitted there) from the fit to every linear target."""
        fit = self.fit(target) or (self.fit(None) if target not in PAPER_TARGETS else None)
        return (None, None) if fit is None else (fit.achieved.get(target), fit)

    def to_dict(self) -> dict:
        return {"stage": self.stage, "bike": self.bike, "settings": self.settings, "paper": self.paper,
                "fits": [asdict(f) for f in self.fits]}

    @classmethod
    def from_dict(cls, data: dict) -> "HoldoutResult":
        return cls(stage=data["stage"], bike=data["bike"], settings=data["settings"], paper=data["paper"],
                   fits=[HeldOutFit(**f) for f in data["fits"]])

    @classmethod
    def load(cls, path: str | Path) -> "HoldoutResult":
        return cls.from_dict(json.loads(Path(path).read_text()))

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        write_json(path, self.to_dict(), indent=1, default=float)
        return path


def _left_outs(stage: str) -> list[str | None]:
    if stage == "linear":  # the NS / LPC speeds are never fitted here: the all-linear fit predicts them
        return [None, *PAPER_TARGETS]
    return list(ALL_TARGETS)


def _one_fit(bike: Bike, stage: str, left_out: str | None, settings: dict, checkpoint: Path | None,
             progress: bool) -> HeldOutFit:
    linear = {k: v for k, v in PAPER_TARGETS.items() if k != left_out}
    nonlinear = ({k: v for k, v in PAPER_NONLINEAR_TARGETS.items() if k != left_out}
                 if stage == "nonlinear" else None)
    start = None
    if nonlinear and checkpoint is not None and checkpoint.exists():  # a killed fit resumes its stage 2
        start = json.loads(checkpoint.read_text())["values"]
    started = time.time()
    res = calibrate(bike, free=settings["free"], targets=linear, starts=settings["starts"], seed=settings["seed"],
                    prior_weight=settings["prior_weight"], nonlinear=nonlinear, start=start,
                    max_nfev_nonlinear=settings["max_nfev_nonlinear"], checkpoint=checkpoint if nonlinear else None,
                    progress=progress, record_nonlinear=True)
    achieved = {k: (None if res.achieved.get(k) is None else float(res.achieved[k])) for k in ALL_TARGETS}
    return HeldOutFit(left_out=left_out, fitted=[*linear, *(nonlinear or {})], achieved=achieved,
                      cycle_frequencies_hz=cycle_frequencies(res.bike), values=dict(res.values),
                      residual_norm=float(res.residual_norm), on_bound=list(res.on_bound),
                      run_time_s=time.time() - started, resumed=start is not None,
                      note=missing_hopf_note(res.bike, achieved))


def holdout_settings(bike: Bike, stage: str = "linear", free=DEFAULT_FREE, starts: int = 8, seed: int = 0,
                     prior_weight: float = PRIOR_WEIGHT, max_nfev_nonlinear: int = 20) -> dict:
    """What a leave-one-out run records as its settings (and compares when it resumes)."""
    if stage not in STAGES:
        raise ValueError(f"stage must be one of {STAGES}, got {stage!r}")
    return {"stage": stage, "bike": bike.name, "free": list(free), "starts": int(starts), "seed": int(seed),
            "prior_weight": float(prior_weight), "max_nfev_nonlinear": int(max_nfev_nonlinear),
            "cycle_run_s": CYCLE_RUN_S, "cycle_kick": dict(_KICK)}


def leave_one_out(bike: Bike, stage: str = "linear", free=DEFAULT_FREE, starts: int = 8, seed: int = 0,
                  prior_weight: float = PRIOR_WEIGHT, max_nfev_nonlinear: int = 20,
                  record: str | Path | None = None, only: list[str] | None = None,
                  progress: bool = True) -> HoldoutResult:
    """Refit `bike` (the measured bicycle) with each target left out in turn (see the module doc).

    `record`: JSON file written after every finished fit; if it exists with the same settings, its
    fits are kept and only the missing ones run (a nonlinear fit's stage-2 checkpoint sits beside it,
    ``RECORD.<target>.checkpoint.json``). `only`: the left-out targets to run (default: all of the
    stage; "all" names the fit to every target)."""
    from tqdm import tqdm

    settings = holdout_settings(bike, stage, free, starts, seed, prior_weight, max_nfev_nonlinear)
    result = HoldoutResult(stage=stage, bike=bike.name, fits=[], settings=settings)
    record = None if record is None else Path(record)
    if record is not None and record.exists():
        old = HoldoutResult.load(record)
        if old.settings != settings:
            raise ValueError(f"{record}: recorded with other settings {old.settings}; use another record path")
        result.fits = old.fits
    wanted = _left_outs(stage)
    if only is not None:
        names = [None if k == "all" else k for k in only]
        unknown = [k for k in names if k not in wanted]
        if unknown:
            raise ValueError(f"only: {unknown} not left out in the {stage} stage; choose from "
                             f"{['all' if k is None else k for k in wanted]}")
        wanted = [k for k in wanted if k in names]
    todo = [k for k in wanted if result.fit(k) is None]
    for left_out in tqdm(todo, desc=f"leave-one-out ({stage})", disable=not progress):
        checkpoint = None if record is None else record.with_name(f"{record.stem}.{left_out}.checkpoint.json")
        result.fits.append(_one_fit(bike, stage, left_out, settings, checkpoint, progress))
        if record is not None:
            result.save(record)
            if checkpoint is not None and checkpoint.exists():
                checkpoint.unlink()
    return result


def _fmt(value: float | None, signed: bool = False) -> str:
    """m/s and Hz to the third decimal (the targets' tolerances are 0.05 m/s and 3 %)."""
    return "none" if value is None else f"{value:+.3f}" if signed else f"{value:.3f}"


def _cycle(c: dict, key: str, regime: str) -> str:
    return _fmt(c[key]) if c.get(key) is not None else f"none ({c.get(regime)})"


def markdown_table(result: HoldoutResult) -> str:
    """The leave-one-out table: per target its paper value, the held-out prediction (never fitted in
    that fit), the error, the worst miss among the fitted targets of the same fit, and the two
    never-fitted cycle frequencies of that fit (predictions)."""
    cyc_paper = paper_cycle_frequencies()
    rows = ["| left-out target | paper | predicted (held out) | error | worst fitted target of that fit (miss) "
            f"| weave cycle 13.5 m/s, predicted (paper {cyc_paper['weave_cycle_13_5_hz']} Hz) "
            f"| wobble cycle 15 m/s, predicted (paper {cyc_paper['wobble_cycle_15_hz']} Hz) | fit time |",
            "|---|---|---|---|---|---|---|---|"]
    for target, paper in ALL_TARGETS.items():
        predicted, fit = result.prediction(target)
        if fit is None:
            rows.append(f"| {target} | {paper} | not run | | | | | |")
            continue
        note = "" if fit.left_out == target else " (all-linear fit)"
        worst = fit.worst_fitted_miss()
        worst_txt = "none" if worst is None else f"{worst[0]} ({_fmt(worst[1], True)})"
        c = fit.cycle_frequencies_hz
        if predicted is None and fit.note:
            note += f" ({fit.note})"
        rows.append(f"| {target} | {paper} | {_fmt(predicted)}{note} | "
                    f"{_fmt(None if predicted is None else predicted - paper, True)} | {worst_txt} | "
                    f"{_cycle(c, 'weave_cycle_13_5_hz', 'regime_13_5')} | "
                    f"{_cycle(c, 'wobble_cycle_15_hz', 'regime_15')} | "
                    f"{fit.run_time_s:.0f} s |")
    return "\n".join(rows)
