"""Scheduled state increments ("kicks"), applied by a model inside one simulation.

A `KickSchedule` says: at time times_s[k], add increments[k] to the state `state` (a name of the
model's `STATE_NAMES`, in that state's unit). `scenarios.ride.Kicks` builds one from a seed; the
models apply it without restarting (`ReducedBicycle.simulate(..., kicks=)` restarts its integrator at
each kick time, `MultibodyBicycle.simulate(..., kicks=)` changes the velocities in its pre-step).
An output sample at a kick time holds the state just after the kick (as when a run restarts from the
kicked state).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class KickSchedule:
    """Add `increments[k]` to `state` at `times_s[k]` (s, strictly increasing, > 0)."""

    state: str
    times_s: tuple[float, ...]
    increments: tuple[float, ...]

    def __post_init__(self):
        object.__setattr__(self, "times_s", tuple(float(t) for t in self.times_s))
        object.__setattr__(self, "increments", tuple(float(x) for x in self.increments))
        if len(self.times_s) != len(self.increments):
            raise ValueError(f"kick schedule: {len(self.times_s)} times but {len(self.increments)} increments")
        if not all(math.isfinite(t) and t > 0 for t in self.times_s):
            raise ValueError("kick schedule: times_s must be finite and > 0 s")
        if any(b <= a for a, b in zip(self.times_s, self.times_s[1:])):
            raise ValueError("kick schedule: times_s must be strictly increasing")
        if not all(math.isfinite(x) for x in self.increments):
            raise ValueError("kick schedule: increments must be finite")

    def __len__(self) -> int:
        return len(self.times_s)

    def check_state(self, state_names, model_name: str) -> None:
        """ValueError naming the choices when `state` is not one of `state_names`."""
        if self.state not in state_names:
            raise ValueError(f"disturbance.state {self.state!r} is not a state the {model_name} can kick; "
                             f"states: {list(state_names)}")

    def steps(self, step_s: float) -> list[tuple[int, float]]:
        """(index of the grid point t = index * step_s, increment) of each kick; a kick time must lie on
        the grid of `step_s` (within 1e-6 of a step)."""
        out = []
        for t, dv in zip(self.times_s, self.increments):
            k = round(t / step_s)
            if abs(k * step_s - t) > 1e-6 * step_s:
                raise ValueError(f"kick time {t!r} s is not a multiple of the step {step_s!r} s")
            out.append((int(k), dv))
        return out
