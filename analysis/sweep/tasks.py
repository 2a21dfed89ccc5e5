"""Sweep tasks on the reduced bicycle: picklable callables ``task(point) -> dict`` (see `engine`).

A point names its parameters:

* ``speed_m_s``: the forward speed (required by the tasks that need one);
* ``variation``: the name of one of the task's `variations` (a dict name -> bike overrides);
* ``sample``: a sample index (a label, not a parameter);
* any other name: a bike override, as `Bike.with_overrides` takes it (``k_beta_Nm_rad``,
  ``front_frame.mass_kg``, ``tyres.coefficients.A4_m``, ``tyre_scale``, ``tyre_model`` ...).

The task carries the `Bike` itself (not a file name), so that workers on other machines need no
parameter file; its identity (`config`) holds a fingerprint of the bike's values, so a changed
parameter file gives new keys. A continuation task (NS / LPC points of cycles) fits the same mould:
subclass `BikeTask`, build `self.model_for(point)`, return the located points as a dict, and raise
`PointFailure` when the continuation does not converge.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, ClassVar, Mapping

import numpy as np

from analysis.sweep.engine import PointFailure, jsonable
from bikes.status import COMPLETED, FELL

LABELS = ("speed_m_s", "variation", "sample")


def bike_fingerprint(bike) -> dict:
    """{"name", "sha"}: a hash of every parameter value of the bike (not its sources or file path)."""
    d = bike.to_dict()
    for k in ("sources", "origin", "description"):
        d.pop(k, None)
    sha = hashlib.sha256(json.dumps(jsonable(d), sort_keys=True).encode()).hexdigest()[:16]
    return {"name": bike.name, "sha": sha}


@lru_cache(maxsize=8)
def _load(name: str):
    from bikes import load_bike

    return load_bike(name)


def resolve_bike(bike, overrides: Mapping | None = None):
    """A `Bike` from a shipped name, a TOML path or a Bike, with `overrides` applied."""
    from bikes import Bike

    base = bike if isinstance(bike, Bike) else _load(str(bike))
    return base.with_overrides(dict(overrides)) if overrides else base


@dataclass(frozen=True)
class BikeTask:
    """Base of the tasks on one bicycle: `bike` (name, path or Bike; stored as a Bike), fixed
    `overrides` applied to every point, named `variations` selected by a point's ``variation``."""

    bike: Any = "racing-hands-on"
    overrides: Mapping[str, Any] = field(default_factory=dict)
    variations: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    name: ClassVar[str] = "shimmy.bike-task"
    version: ClassVar[str] = "1"

    def __post_init__(self):
        object.__setattr__(self, "bike", resolve_bike(self.bike))
        object.__setattr__(self, "overrides", dict(self.overrides))
        object.__setattr__(self, "variations", {str(k): dict(v) for k, v in self.variations.items()})
        for name, changes in self.variations.items():  # fail early, in the main process
            resolve_bike(self.bike, {**self.overrides, **changes})
        if self.overrides:
            resolve_bike(self.bike, self.overrides)

    def config(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["bike"] = bike_fingerprint(self.bike)
        return jsonable(d)

    def point_overrides(self, point: Mapping[str, Any]) -> dict:
        """The bike overrides of a point: task overrides, its variation, its own parameters."""
        out = dict(self.overrides)
        if "variation" in point:
            name = point["variation"]
            if name not in self.variations:
                raise ValueError(f"unknown variation {name!r}; known: {sorted(self.variations)}")
            out.update(self.variations[name])
        out.update({k: v for k, v in point.items() if k not in LABELS})
        return out

    def bike_for(self, point: Mapping[str, Any]):
        return resolve_bike(self.bike, self.point_overrides(point))

    def model_for(self, point: Mapping[str, Any]):
        from bikes.reduced import ReducedBicycle

        return ReducedBicycle(self.bike_for(point))

    @staticmethod
    def speed(point: Mapping[str, Any]) -> float:
        if "speed_m_s" not in point:
            raise ValueError("the point has no speed_m_s")
        v = float(point["speed_m_s"])
        if not v > 0:
            raise ValueError(f"speed_m_s must be > 0, got {v}")
        return v

    def __call__(self, point: dict) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError


def linear_modes(model, speed_m_s: float) -> dict:
    """Frequency, real part and damping ratio of the least-damped weave and wobble modes of the
    straight-running Jacobian (eigenvalues; labels of `analysis.stability.label_mode`)."""
    from analysis.stability import REDUCED_ANGLES, modes

    out = {}
    ms = modes(model.straight_running_jacobian(speed_m_s), REDUCED_ANGLES)
    for label in ("weave", "wobble"):
        cands = [m for m in ms if m.label == label]
        best = max(cands, key=lambda m: m.eigenvalue.real) if cands else None
        out[f"linear_{label}_frequency_hz"] = None if best is None else float(best.frequency_hz)
        out[f"linear_{label}_real_1_s"] = None if best is None else float(best.eigenvalue.real)
        out[f"linear_{label}_damping_ratio"] = None if best is None else float(best.damping_ratio)
    return out


def simulate_regime(model, speed_m_s: float, duration_s: float, initial=None) -> tuple[dict, Any]:
    """(summary dict, SimulationResult) of a constant-speed run and its `classify` regime."""
    from analysis.regimes import classify

    res = model.simulate(speed_m_s, duration_s, initial=None if initial is None else dict(initial))
    reg = classify(res)
    out = {"status": res.status, "regime": reg.regime,
           "weave_frequency_hz": reg.weave_frequency_hz, "wobble_frequency_hz": reg.wobble_frequency_hz,
           "frequencies_hz": list(reg.frequencies_hz),
           "amplitudes": {k: float(v) for k, v in reg.amplitudes.items()},
           "message": res.message or reg.message}
    if res.fall_time_s is not None:
        out["fall_time_s"] = float(res.fall_time_s)
    return out, res


@dataclass(frozen=True)
class SimulationTask(BikeTask):
    """Time simulation at ``speed_m_s`` for `duration_s` + `analysis.regimes.classify`: regime and
    dominant (FFT) weave and wobble frequencies; with ``eigen=True`` also the linear modes.
    A fall or a solver failure raises `PointFailure` with the partial result (regime "diverging")."""

    duration_s: float = 20.0
    initial: Mapping[str, float] | None = None
    eigen: bool = False

    name: ClassVar[str] = "shimmy.simulate-classify"
    version: ClassVar[str] = "1"

    def __post_init__(self):
        super().__post_init__()
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"duration_s must be > 0, got {self.duration_s}")

    def __call__(self, point: dict) -> dict:
        v = self.speed(point)
        model = self.model_for(point)
        out = linear_modes(model, v) if self.eigen else {}
        sim, res = simulate_regime(model, v, self.duration_s, self.initial)
        out.update(sim)
        if res.status != COMPLETED:
            reason = res.message or res.status
            if not reason.startswith(res.status):
                reason = f"{res.status}: {reason}"
            raise PointFailure(reason, partial=out,
                               kind="Fall" if res.status == FELL else "SolverFailure")
        return out


@dataclass(frozen=True)
class EigenTask(BikeTask):
    """Linear modes of straight running at ``speed_m_s`` (no simulation; fast)."""

    name: ClassVar[str] = "shimmy.linear-modes"
    version: ClassVar[str] = "1"

    def __call__(self, point: dict) -> dict:
        v = self.speed(point)
        return linear_modes(self.model_for(point), v)


@dataclass(frozen=True)
class HopfTask(BikeTask):
    """Hopf points of straight running along the speed (`analysis.stability.hopf_points` on the
    grid `speed_start_m_s`:`speed_stop_m_s`:`speed_step_m_s`); with `amplitude_speeds`, also a time
    simulation at each of those speeds (regime, steady amplitudes), where the tyre's saturation acts.
    With `cycle_bifurcations`, also the NS speeds of the wobble and weave cycles and the fold (LPC)
    of the weave cycle, by continuation (`analysis.calibration.nonlinear_points`, ~5 s a point)."""

    speed_start_m_s: float = 1.0
    speed_stop_m_s: float = 40.0
    speed_step_m_s: float = 0.25
    amplitude_speeds: tuple = ()
    duration_s: float = 20.0
    cycle_bifurcations: bool = False

    name: ClassVar[str] = "shimmy.hopf-points"
    version: ClassVar[str] = "2"

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "amplitude_speeds", tuple(float(v) for v in self.amplitude_speeds))
        if not (0 < self.speed_start_m_s < self.speed_stop_m_s and self.speed_step_m_s > 0):
            raise ValueError("Hopf search speeds need 0 < start < stop and step > 0, got "
                             f"{self.speed_start_m_s}:{self.speed_stop_m_s}:{self.speed_step_m_s}")

    def speeds(self) -> np.ndarray:
        n = int(math.floor((self.speed_stop_m_s - self.speed_start_m_s) / self.speed_step_m_s + 1e-9)) + 1
        return self.speed_start_m_s + self.speed_step_m_s * np.arange(n)

    def __call__(self, point: dict) -> dict:
        from analysis.stability import REDUCED_ANGLES, hopf_points

        model = self.model_for(point)
        hp = hopf_points(model.straight_running_jacobian, self.speeds(), REDUCED_ANGLES)
        out: dict = {"hopf": [h.to_dict() for h in hp]}
        for mode in ("weave", "wobble"):
            out[f"{mode}_hopf_speeds_m_s"] = [h.speed_m_s for h in hp if h.mode == mode]
            out[f"{mode}_hopf_frequencies_hz"] = [float(h.frequency_hz) for h in hp if h.mode == mode]
        amps = []
        for v in self.amplitude_speeds:
            sim, _ = simulate_regime(model, v, self.duration_s)
            amps.append({"speed_m_s": v, "status": sim["status"], "regime": sim["regime"],
                         "steer_deg": sim["amplitudes"].get("steer_deg"),
                         "beta_deg": sim["amplitudes"].get("beta_deg"),
                         "roll_rate_deg_s": sim["amplitudes"].get("roll_rate_deg_s"),
                         "weave_frequency_hz": sim["weave_frequency_hz"],
                         "wobble_frequency_hz": sim["wobble_frequency_hz"]})
        if amps:
            out["amplitude"] = amps
        if self.cycle_bifurcations:
            from analysis.calibration import nonlinear_points

            out["cycle_bifurcations_m_s"] = nonlinear_points(self.bike_for(point))
        return out


def null_task(point: dict) -> dict:
    """Does nothing: measures the engine's own cost per point."""
    return {"echo": dict(point)}
