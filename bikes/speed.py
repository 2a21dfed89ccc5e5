"""Speed profiles: anything with `speed_m_s(t)` and `acceleration_m_s2(t)` drives a model.

`scenarios/` builds rich profiles (downhill dynamics, rider actions); models depend only on this protocol.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from bikes.physical_ranges import MAX_ACCELERATION_M_S2, MAX_SPEED_M_S


@runtime_checkable
class SpeedProfile(Protocol):
    def speed_m_s(self, t_s: float) -> float: ...

    def acceleration_m_s2(self, t_s: float) -> float: ...


def _check_speed(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite speed > 0 m/s, got {value!r}")
    return value


@dataclass(frozen=True)
class ConstantSpeed:
    """Forward speed held exactly at `value_m_s`."""

    value_m_s: float

    def __post_init__(self):
        _check_speed(self.value_m_s, "speed_m_s")

    def speed_m_s(self, t_s: float) -> float:
        return self.value_m_s

    def acceleration_m_s2(self, t_s: float) -> float:
        return 0.0


@dataclass(frozen=True)
class LinearRamp:
    """The one ramp type: speed `start_m_s` until `t_start_s`, then changing at `rate_m_s2` (a
    magnitude, m/s^2) until it reaches `end_m_s`, held afterwards. The acceleration is
    right-continuous (0 from the moment the end speed is reached)."""

    start_m_s: float
    end_m_s: float
    rate_m_s2: float
    t_start_s: float = 0.0

    def __post_init__(self):
        for name in ("start_m_s", "end_m_s"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and 0 < value <= MAX_SPEED_M_S):
                raise ValueError(f"{name} must be a finite number in (0, {MAX_SPEED_M_S:g}] m/s, got {value!r}")
        if not (math.isfinite(self.rate_m_s2) and 0 < self.rate_m_s2 <= MAX_ACCELERATION_M_S2):
            raise ValueError(f"acceleration_m_s2 must be a finite number in (0, {MAX_ACCELERATION_M_S2:g}] m/s^2, "
                             f"got {self.rate_m_s2!r}")
        if not (math.isfinite(self.t_start_s) and self.t_start_s >= 0):
            raise ValueError(f"t_start_s must be a finite time >= 0 s, got {self.t_start_s!r}")

    @property
    def ramp_duration_s(self) -> float:
        """Length of the ramp itself (s)."""
        return abs(self.end_m_s - self.start_m_s) / self.rate_m_s2

    @property
    def duration_s(self) -> float:
        """Time at which the end speed is reached (s); the profile is constant afterwards."""
        return self.t_start_s + self.ramp_duration_s

    def speed_m_s(self, t_s: float) -> float:
        tau = min(max(t_s - self.t_start_s, 0.0), self.ramp_duration_s)
        return self.start_m_s + math.copysign(self.rate_m_s2 * tau, self.end_m_s - self.start_m_s)

    def acceleration_m_s2(self, t_s: float) -> float:
        tau = t_s - self.t_start_s
        if tau < 0 or tau >= self.ramp_duration_s:
            return 0.0
        return math.copysign(self.rate_m_s2, self.end_m_s - self.start_m_s)

    def to_dict(self) -> dict:
        return {"kind": "ramp", "start_m_s": self.start_m_s, "end_m_s": self.end_m_s,
                "acceleration_m_s2": self.rate_m_s2, "t_start_s": self.t_start_s}


def as_profile(speed) -> SpeedProfile:
    """A number becomes a ConstantSpeed; a profile passes through."""
    if isinstance(speed, (int, float)):
        return ConstantSpeed(float(speed))
    if isinstance(speed, SpeedProfile):
        return speed
    raise TypeError(f"speed must be a number in m/s or a speed profile, got {type(speed).__name__}")
