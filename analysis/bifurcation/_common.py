"""Helpers shared by the bifurcation diagrams: model input, parameter vectors, labels, files."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from analysis import json_data
from bikes.atomic_files import write_npz

# Parameter positions in the bicycle's continuation parameter vector (bikes.reduced.PARAMETERS).
IV, IK, IC = 0, 1, 2
ABBREVIATION = {"wobble": "wo", "weave": "we", "capsize": "ca", "other": "ot"}


def abbreviation(label: str) -> str:
    """Short form of a branch label for names: 'wobble' -> 'wo', 'weave 2T' -> 'we2T'."""
    base, _, suffix = str(label).partition(" ")
    return ABBREVIATION.get(base, base) + suffix
# Amplitudes shown in the paper's Figure 8: name -> (state name, default index, axis label).
FIGURE_STATES = (
    ("steer", "steer_rad", 6, r"$\delta$ [deg]"),
    ("beta", "beta_rad", 7, r"$\beta$ [deg]"),
    ("yaw_rate", "yaw_rate_rad_s", 1, r"$\dot\psi$ [deg/s]"),
    ("roll_rate", "roll_rate_rad_s", 2, r"$\dot\varphi$ [deg/s]"),
)


def as_model(model_or_bike):
    """A continuation system from a model (anything with ``f``/``fx``/``n``) or a `bikes` Bike."""
    if hasattr(model_or_bike, "f") and hasattr(model_or_bike, "fx") and hasattr(model_or_bike, "n"):
        return model_or_bike
    from bikes.parameters import Bike
    from bikes.reduced import ReducedBicycle

    if isinstance(model_or_bike, Bike):
        return ReducedBicycle(model_or_bike)
    raise TypeError(f"expected a bikes Bike or a model with n, f, fx; got {type(model_or_bike).__name__}")


def parameter_vector(model, speed: float, k_beta=None, c_delta=None) -> np.ndarray:
    """(v, k_beta, c_delta) with the model's own values where None."""
    if hasattr(model, "parameter_vector"):
        return np.asarray(model.parameter_vector(float(speed), k_beta, c_delta), float)
    if k_beta is None or c_delta is None:
        raise ValueError("this model has no parameter_vector(); give k_beta and c_delta explicitly")
    return np.array([float(speed), float(k_beta), float(c_delta)])


def state_indices(model) -> dict:
    """Positions of the Figure-8 states (by name when the model has ``state_names``)."""
    names = list(getattr(model, "state_names", ()))
    out = {}
    for key, name, default, _ in FIGURE_STATES:
        out[key] = names.index(name) if name in names else default
    return out


def angle_index_of(model) -> dict:
    """Roll/steer/beta positions for `analysis.stability.label_mode`."""
    from analysis.stability import REDUCED_ANGLES

    names = list(getattr(model, "state_names", ()))
    if {"roll_rad", "steer_rad", "beta_rad"} <= set(names):
        return {"roll": names.index("roll_rad"), "steer": names.index("steer_rad"),
                "beta": names.index("beta_rad")}
    return dict(REDUCED_ANGLES)


def bike_name(model) -> str:
    bike = getattr(model, "bike", None)
    return getattr(bike, "name", "") or getattr(model, "name", "")


def check_range(name: str, values, lo: float = -math.inf, hi: float = math.inf, strict_lo=False) -> tuple:
    """(a, b) from a 2-sequence with a < b inside [lo, hi]; ValueError naming ``name`` otherwise."""
    try:
        a, b = (float(values[0]), float(values[-1]))
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"{name} must be a pair (start, stop), got {values!r}") from None
    ok = math.isfinite(a) and math.isfinite(b) and a < b and a >= lo and b <= hi
    if strict_lo and a <= lo:
        ok = False
    if not ok:
        rng = f"{'(' if strict_lo else '['}{lo:g}, {hi:g}]"
        raise ValueError(f"{name} must be START < STOP inside {rng}, got {a:g}:{b:g}")
    return a, b


def write_json(path, data: dict) -> Path:
    """`data` as an atomic JSON file (`analysis.json_data`, unknown objects as their text)."""
    return json_data.write_json(path, data, default=str)


def save_npz(path, arrays: dict, meta: dict) -> Path:
    """Compressed NPZ (written atomically) with the arrays and a JSON metadata string ``meta_json``."""
    arrays = {k: np.asarray(v) for k, v in arrays.items() if v is not None}
    return write_npz(path, compressed=True, meta_json=np.array(json_data.dumps(meta, default=str)), **arrays)


def sidecar_paths(figure_path) -> tuple[Path, Path]:
    """(json, npz) paths beside a figure path ``F.png``."""
    p = Path(figure_path)
    return p.with_suffix(".json"), p.with_suffix(".npz")
