"""Speed profiles for rides: constant, linear ramps (up, down, there and back with a hold), tables.

Every profile satisfies the `bikes.speed.SpeedProfile` protocol (`speed_m_s(t)`,
`acceleration_m_s2(t)`), so any model's `simulate()` takes it. The ramps are `PiecewiseLinear`
profiles: speed linear between knots, acceleration the slope of the segment (piecewise constant,
right-continuous: at a knot the acceleration of the segment that starts there). Before the first
knot and after the last one the speed is held (acceleration 0).

Constructors validate their inputs and raise ValueError naming the field and the allowed range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikes.speed import ConstantSpeed, LinearRamp, SpeedProfile, as_profile

__all__ = [
    "ConstantSpeed", "LinearRamp", "SpeedProfile", "as_profile",
    "PiecewiseLinear", "TabulatedProfile", "Shifted",
    "constant", "ramp", "ramp_up_down", "ramp_down_up", "there_and_back", "from_table",
    "MAX_SPEED_M_S", "MAX_ACCELERATION_M_S2",
]

# Plausibility bounds of a bicycle ride: 40 m/s = 144 km/h (beyond any descent record on a road
# bicycle with a rider upright); 10 m/s^2 ~ 1 g (more than tyre friction allows on a bicycle).
from bikes.physical_ranges import MAX_ACCELERATION_M_S2, MAX_SPEED_M_S  # noqa: E402  (the one range table)


def check_number(value, name: str, low: float, high: float, low_open: bool = False,
                 high_open: bool = False, unit: str = "") -> float:
    """`value` as a float inside [low, high] (ends open when asked), else ValueError naming `name`."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = math.nan
    ok = math.isfinite(x) and (x > low if low_open else x >= low) and (x < high if high_open else x <= high)
    if not ok:
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ValueError(f"{name} must be a finite number in {lb}{low:g}, {high:g}{rb}{(' ' + unit) if unit else ''}, "
                         f"got {value!r}")
    return x


def _speed(value, name: str) -> float:
    return check_number(value, name, 0.0, MAX_SPEED_M_S, low_open=True, unit="m/s")


def _accel(value, name: str) -> float:
    return check_number(value, name, 0.0, MAX_ACCELERATION_M_S2, low_open=True, unit="m/s^2")


def _time(value, name: str, high: float = 1e6) -> float:
    return check_number(value, name, 0.0, high, unit="s")


class PiecewiseLinear:
    """Speed linear between knots (t_s[i], speed_m_s[i]); held outside. Knot times strictly increase.

    Queries are O(log n) (`np.searchsorted`); `speeds(t)` and `accelerations(t)` are vectorised."""

    def __init__(self, t_s, speed_m_s, label: str = "table"):
        t = np.asarray(t_s, float).ravel()
        v = np.asarray(speed_m_s, float).ravel()
        if t.size < 1 or t.size != v.size:
            raise ValueError(f"speed table: t_s and speed_m_s must have the same length >= 1, "
                             f"got {t.size} and {v.size}")
        if not np.all(np.isfinite(t)) or t[0] < 0:
            raise ValueError(f"speed table: t_s must be finite times >= 0 s, got {t.tolist()}")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            k = int(np.argmax(np.diff(t) <= 0))
            raise ValueError(f"speed table: t_s must strictly increase; t_s[{k + 1}] = {t[k + 1]:g} s "
                             f"follows t_s[{k}] = {t[k]:g} s")
        for i, vi in enumerate(v):
            _speed(vi, f"speed table: speed_m_s[{i}]")
        self.t_s = t
        self.v_m_s = v
        self.label = label
        self._slope = np.diff(v) / np.diff(t) if t.size > 1 else np.zeros(0)
        if self._slope.size and np.abs(self._slope).max() > MAX_ACCELERATION_M_S2:
            k = int(np.argmax(np.abs(self._slope)))
            raise ValueError(f"speed table: acceleration between t_s[{k}] and t_s[{k + 1}] is "
                             f"{self._slope[k]:.3g} m/s^2; allowed |a| <= {MAX_ACCELERATION_M_S2:g} m/s^2")

    @property
    def duration_s(self) -> float:
        """Time of the last knot (the profile is constant afterwards)."""
        return float(self.t_s[-1])

    def speeds(self, t_s) -> np.ndarray:
        return np.interp(np.asarray(t_s, float), self.t_s, self.v_m_s)

    def accelerations(self, t_s) -> np.ndarray:
        t = np.asarray(t_s, float)
        if self._slope.size == 0:
            return np.zeros_like(t)
        k = np.searchsorted(self.t_s, t, side="right") - 1  # segment starting at or before t
        inside = (k >= 0) & (k < self._slope.size)
        return np.where(inside, self._slope[np.clip(k, 0, self._slope.size - 1)], 0.0)

    def speed_m_s(self, t_s: float) -> float:
        return float(np.interp(t_s, self.t_s, self.v_m_s))

    def acceleration_m_s2(self, t_s: float) -> float:
        return float(self.accelerations(t_s))

    def to_dict(self) -> dict:
        return {"kind": "table", "label": self.label, "t_s": self.t_s.tolist(), "speed_m_s": self.v_m_s.tolist()}

    def __repr__(self) -> str:
        return (f"PiecewiseLinear({self.label}: {self.t_s.size} knots, "
                f"{self.v_m_s.min():.3g}..{self.v_m_s.max():.3g} m/s)")


class TabulatedProfile:
    """Speed and acceleration tabulated on a time grid (e.g. integrated longitudinal dynamics).

    Both are linearly interpolated: queries are cheap. Outside the table the end values are held
    (acceleration 0 after the end, since the profile then stops changing)."""

    def __init__(self, t_s, speed_m_s, acceleration_m_s2, label: str = "tabulated"):
        self.t_s = np.asarray(t_s, float)
        self.v_m_s = np.asarray(speed_m_s, float)
        self.a_m_s2 = np.asarray(acceleration_m_s2, float)
        if not (self.t_s.ndim == 1 and self.t_s.size >= 2 and self.v_m_s.shape == self.t_s.shape
                and self.a_m_s2.shape == self.t_s.shape):
            raise ValueError("tabulated profile: t_s, speed_m_s, acceleration_m_s2 must be 1-D of equal length >= 2")
        if np.any(np.diff(self.t_s) <= 0):
            raise ValueError("tabulated profile: t_s must strictly increase")
        if not (np.all(np.isfinite(self.v_m_s)) and self.v_m_s.min() > 0):
            raise ValueError(f"tabulated profile: speeds must be finite and > 0 m/s, min {self.v_m_s.min():.3g}")
        self.label = label

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])

    def speeds(self, t_s) -> np.ndarray:
        return np.interp(np.asarray(t_s, float), self.t_s, self.v_m_s)

    def accelerations(self, t_s) -> np.ndarray:
        t = np.asarray(t_s, float)
        a = np.interp(t, self.t_s, self.a_m_s2)
        return np.where((t < self.t_s[0]) | (t > self.t_s[-1]), 0.0, a)

    def speed_m_s(self, t_s: float) -> float:
        return float(np.interp(t_s, self.t_s, self.v_m_s))

    def acceleration_m_s2(self, t_s: float) -> float:
        return float(self.accelerations(t_s))

    def __repr__(self) -> str:
        return (f"TabulatedProfile({self.label}: {self.t_s[0]:g}..{self.t_s[-1]:g} s, "
                f"{self.v_m_s.min():.3g}..{self.v_m_s.max():.3g} m/s)")


@dataclass(frozen=True)
class Shifted:
    """`profile` seen from time `offset_s` on: speed_m_s(t) = profile.speed_m_s(t + offset_s)."""

    profile: SpeedProfile
    offset_s: float

    def speed_m_s(self, t_s: float) -> float:
        return self.profile.speed_m_s(t_s + self.offset_s)

    def acceleration_m_s2(self, t_s: float) -> float:
        return self.profile.acceleration_m_s2(t_s + self.offset_s)


# ---- constructors ----------------------------------------------------------------------------

def constant(speed_m_s: float) -> ConstantSpeed:
    """Constant forward speed."""
    return ConstantSpeed(_speed(speed_m_s, "speed_m_s"))


def ramp(start_m_s: float, end_m_s: float, acceleration_m_s2: float, t_start_s: float = 0.0) -> LinearRamp:
    """Hold `start_m_s` until `t_start_s`, then change at |`acceleration_m_s2`| to `end_m_s` and hold
    (`bikes.speed.LinearRamp`, the one ramp type). Up if end > start, down if end < start (the
    acceleration is given as a magnitude)."""
    return LinearRamp(_speed(start_m_s, "start_m_s"), _speed(end_m_s, "end_m_s"),
                      _accel(acceleration_m_s2, "acceleration_m_s2"), _time(t_start_s, "t_start_s"))


def there_and_back(start_m_s: float, turn_m_s: float, acceleration_m_s2: float, hold_s: float = 0.0,
                   t_start_s: float = 0.0, deceleration_m_s2: float | None = None,
                   end_m_s: float | None = None, hold_end_s: float = 0.0) -> PiecewiseLinear:
    """Hold `start_m_s` until `t_start_s`; ramp at `acceleration_m_s2` to `turn_m_s`; hold it for
    `hold_s`; ramp back at `deceleration_m_s2` (default: the same magnitude) to `end_m_s` (default:
    `start_m_s`); hold that for `hold_end_s`. turn > start: up-then-down; turn < start: down-then-up.
    Rates are magnitudes (> 0)."""
    v0, vt = _speed(start_m_s, "start_m_s"), _speed(turn_m_s, "turn_m_s")
    ve = v0 if end_m_s is None else _speed(end_m_s, "end_m_s")
    a1 = _accel(acceleration_m_s2, "acceleration_m_s2")
    a2 = a1 if deceleration_m_s2 is None else _accel(deceleration_m_s2, "deceleration_m_s2")
    hold = _time(hold_s, "hold_s")
    hold_end = _time(hold_end_s, "hold_end_s")
    t0 = _time(t_start_s, "t_start_s")
    if vt == v0:
        raise ValueError(f"turn_m_s must differ from start_m_s ({v0:g} m/s)")
    if (vt - v0) * (vt - ve) <= 0:
        raise ValueError(f"end_m_s must lie on the same side of turn_m_s ({vt:g} m/s) as start_m_s ({v0:g} m/s), "
                         f"got {ve:g} m/s")
    t = [0.0, t0] if t0 > 0 else [0.0]
    v = [v0, v0] if t0 > 0 else [v0]
    t.append(t[-1] + abs(vt - v0) / a1)
    v.append(vt)
    if hold > 0:
        t.append(t[-1] + hold)
        v.append(vt)
    t.append(t[-1] + abs(vt - ve) / a2)
    v.append(ve)
    if hold_end > 0:
        t.append(t[-1] + hold_end)
        v.append(ve)
    kind = "up-down" if vt > v0 else "down-up"
    return PiecewiseLinear(t, v, label=f"{kind} {v0:g} -> {vt:g} -> {ve:g} m/s at {a1:g}/{a2:g} m/s^2, hold {hold:g} s")


def ramp_up_down(start_m_s: float, top_m_s: float, acceleration_m_s2: float, hold_s: float = 0.0,
                 t_start_s: float = 0.0, deceleration_m_s2: float | None = None,
                 end_m_s: float | None = None) -> PiecewiseLinear:
    """Accelerate from `start_m_s` to `top_m_s` (> start), hold `hold_s`, decelerate back."""
    if _speed(top_m_s, "top_m_s") <= _speed(start_m_s, "start_m_s"):
        raise ValueError(f"top_m_s must exceed start_m_s ({start_m_s:g} m/s), got {top_m_s!r}")
    return there_and_back(start_m_s, top_m_s, acceleration_m_s2, hold_s, t_start_s, deceleration_m_s2, end_m_s)


def ramp_down_up(start_m_s: float, bottom_m_s: float, acceleration_m_s2: float, hold_s: float = 0.0,
                 t_start_s: float = 0.0, deceleration_m_s2: float | None = None,
                 end_m_s: float | None = None) -> PiecewiseLinear:
    """Slow from `start_m_s` to `bottom_m_s` (< start), hold `hold_s`, speed up back."""
    if _speed(bottom_m_s, "bottom_m_s") >= _speed(start_m_s, "start_m_s"):
        raise ValueError(f"bottom_m_s must be below start_m_s ({start_m_s:g} m/s), got {bottom_m_s!r}")
    return there_and_back(start_m_s, bottom_m_s, acceleration_m_s2, hold_s, t_start_s, deceleration_m_s2, end_m_s)


def from_table(t_s, speed_m_s, label: str = "table") -> PiecewiseLinear:
    """Piecewise-linear speed through the knots (t_s, speed_m_s)."""
    return PiecewiseLinear(t_s, speed_m_s, label=label)
