"""The states of the reduced-order model (`bikes.reduced`): names, indices, the default start.

Its own module so that `bikes.reduced` (the model) and `bikes.simulate` (its time integration) both
read them without importing each other.
"""
from __future__ import annotations

import math

import numpy as np

STATE_NAMES = (
    "lateral_velocity_m_s", "yaw_rate_rad_s", "roll_rate_rad_s", "steer_rate_rad_s", "beta_rate_rad_s",
    "roll_rad", "steer_rad", "beta_rad",
    "slip_rear_rad", "slip_front_rad", "camber_rear_rad", "camber_front_rad",
)
N_STATES = len(STATE_NAMES)
IDX = {name: i for i, name in enumerate(STATE_NAMES)}
DEFAULT_PERTURBATION = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}


def initial_state(initial: dict | None) -> np.ndarray:
    """A 12-state vector from {state_name: value}; unknown names are an error naming the choices."""
    x0 = np.zeros(N_STATES)
    for name, value in (initial or {}).items():
        if name not in IDX:
            raise ValueError(f"initial condition {name!r} is not a state; states: {list(STATE_NAMES)}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"initial condition {name} = {value!r} must be finite")
        x0[IDX[name]] = value
    return x0
