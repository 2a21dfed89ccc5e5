"""Longitudinal dynamics of a ride downhill: the speed profile that drives the lateral models.

    m dv/dt = m g sin(theta(s)) - 0.5 rho CdA(t) v^2 - Crr m g cos(theta(s)) - F_brake(t),   ds/dt = v

theta > 0 is downhill (a climb has theta < 0); s is the distance travelled. The slope is constant
or a table of (s, theta) interpolated linearly (held beyond its ends). Rider actions change the
parameters from a time on: `SitUp` (the rider raises the torso: CdA grows to the upright value) and
`Brake` (a rear braking force F_brake from `t_s` until `until_s`). These are the two remedies of
Tomiati et al. (2018), section 5: "gently using the rear brake and raising the upper body to
increase the aerodynamic drag".

The ODE is integrated once (scipy `solve_ivp`, DOP853, rtol 1e-10, restarted at every action time so
that the discontinuities are resolved exactly) onto a grid of `step_s`; the result is a
`scenarios.profiles.TabulatedProfile`, whose speed and acceleration queries are interpolations. The
acceleration is the right-hand side evaluated on the grid (not a finite difference).

What is neglected: the lateral models treat v(t) quasi-statically (no longitudinal inertia terms,
no load transfer from braking or slope in the tyre normal loads); wind; rotating-wheel inertia
(adds ~2 % to the effective mass of a racing bicycle: two 0.1 kg m^2 wheels / r^2 ~ 2 kg); drivetrain
losses (no pedalling on a descent).

Default parameters (all can be set; sources or reasons):
- `mass_kg` = 80 kg: a ~72 kg rider on a ~8 kg racing bicycle. (The shipped `racing-hands-on`
  model, bicycle + rider, has 90.6 kg; the descent scenario files set that value.)
- `cda_m2` = 0.30 m^2, rider crouched on the drops: drag areas of 0.25-0.35 m^2 are the usual range
  for road racing positions (Wilson, *Bicycling Science*, 3rd ed., MIT Press 2004, ch. 5;
  wind-tunnel data e.g. Defraeye et al., J. Biomech. 43 (2010) 1262, ~0.24-0.30 m^2 for
  "dropped"/"time-trial" positions).
- `SITTING_UP_CDA_M2` = 0.45 m^2, torso raised with hands on the tops/hoods: ~0.4-0.5 m^2 in the
  same sources (upright road positions); 0.45 taken in the middle.
- `air_density_kg_m3` = 1.2: ISA sea level is 1.225 kg/m^3 at 15 C; 1.20 at 20 C or ~200 m altitude
  (allowed 0-1.5; 0 switches the drag off, e.g. to check against v = v0 + g (sin - Crr cos) t).
- `crr` = 0.004: rolling resistance of good racing tyres on smooth asphalt, typically 0.003-0.005
  (Wilson 2004, ch. 6, drum and coast-down data).
- `gravity_m_s2` = 9.81.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from scenarios.profiles import MAX_SPEED_M_S, TabulatedProfile, check_number

DEFAULT_MASS_KG = 80.0
DEFAULT_CDA_M2 = 0.30
SITTING_UP_CDA_M2 = 0.45
DEFAULT_AIR_DENSITY_KG_M3 = 1.2
DEFAULT_CRR = 0.004
DEFAULT_GRAVITY_M_S2 = 9.81
# A ride that slows below this has stopped: the lateral models need v > 0 (side-slip is v-normalised).
MIN_SPEED_M_S = 0.5
MAX_SLOPE_DEG = 30.0  # ~58 % grade: steeper than any paved road


# ---- road --------------------------------------------------------------------------------------

class Road:
    """Slope theta (deg, > 0 downhill) along the distance s (m): constant, or a table interpolated
    linearly and held beyond its ends."""

    def __init__(self, s_m, slope_deg):
        s = np.atleast_1d(np.asarray(s_m, float))
        th = np.atleast_1d(np.asarray(slope_deg, float))
        if s.size != th.size or s.size < 1:
            raise ValueError(f"road: s_m and slope_deg must have the same length >= 1, got {s.size} and {th.size}")
        if not np.all(np.isfinite(s)) or s[0] < 0 or (s.size > 1 and np.any(np.diff(s) <= 0)):
            raise ValueError(f"road: s_m must be finite distances >= 0 m, strictly increasing, got {s.tolist()}")
        for i, x in enumerate(th):
            check_number(x, f"road: slope_deg[{i}]", -MAX_SLOPE_DEG, MAX_SLOPE_DEG, unit="deg")
        self.s_m = s
        self.slope_deg = th
        self._rad = np.radians(th)

    @classmethod
    def constant(cls, slope_deg: float) -> "Road":
        return cls([0.0], [check_number(slope_deg, "slope_deg", -MAX_SLOPE_DEG, MAX_SLOPE_DEG, unit="deg")])

    @classmethod
    def from_grade_percent(cls, s_m, grade_percent) -> "Road":
        """From road-sign grades (100 tan theta)."""
        g = np.atleast_1d(np.asarray(grade_percent, float))
        return cls(s_m, np.degrees(np.arctan(g / 100.0)))

    @property
    def is_constant(self) -> bool:
        return self.s_m.size == 1

    def slope_rad(self, s_m: float) -> float:
        if self.s_m.size == 1:
            return float(self._rad[0])
        return float(np.interp(s_m, self.s_m, self._rad))

    def to_dict(self) -> dict:
        if self.is_constant:
            return {"slope_deg": float(self.slope_deg[0])}
        return {"s_m": self.s_m.tolist(), "slope_deg": self.slope_deg.tolist()}

    def __repr__(self) -> str:
        if self.is_constant:
            return f"Road(slope {self.slope_deg[0]:g} deg)"
        return (f"Road({self.s_m.size} points over {self.s_m[-1]:g} m, "
                f"{self.slope_deg.min():g}..{self.slope_deg.max():g} deg)")


# ---- rider actions ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class SitUp:
    """From `t_s` on the rider sits up: drag area becomes `cda_m2`."""

    t_s: float
    cda_m2: float = SITTING_UP_CDA_M2

    def __post_init__(self):
        check_number(self.t_s, "sit_up.t_s", 0.0, 1e6, unit="s")
        check_number(self.cda_m2, "sit_up.cda_m2", 0.05, 2.0, low_open=True, unit="m^2")

    def to_dict(self) -> dict:
        return {"kind": "sit_up", "t_s": self.t_s, "cda_m2": self.cda_m2}


@dataclass(frozen=True)
class Brake:
    """A rear braking force `force_N` (at the contact, against the motion) from `t_s` until `until_s`."""

    t_s: float
    force_N: float
    until_s: float = math.inf

    def __post_init__(self):
        check_number(self.t_s, "brake.t_s", 0.0, 1e6, unit="s")
        check_number(self.force_N, "brake.force_N", 0.0, 3000.0, unit="N")
        if not (self.until_s > self.t_s):  # inf allowed
            raise ValueError(f"brake.until_s must be > brake.t_s = {self.t_s:g} s (or inf), got {self.until_s!r}")

    def to_dict(self) -> dict:
        d = {"kind": "brake", "t_s": self.t_s, "force_N": self.force_N}
        if math.isfinite(self.until_s):
            d["until_s"] = self.until_s
        return d


Action = SitUp | Brake


# ---- the ride --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Longitudinal:
    """Parameters of the longitudinal model (SI units); see the module docstring for the defaults."""

    mass_kg: float = DEFAULT_MASS_KG
    cda_m2: float = DEFAULT_CDA_M2
    air_density_kg_m3: float = DEFAULT_AIR_DENSITY_KG_M3
    crr: float = DEFAULT_CRR
    gravity_m_s2: float = DEFAULT_GRAVITY_M_S2

    def __post_init__(self):
        check_number(self.mass_kg, "mass_kg", 20.0, 300.0, unit="kg")
        check_number(self.cda_m2, "cda_m2", 0.05, 2.0, low_open=True, unit="m^2")
        check_number(self.air_density_kg_m3, "air_density_kg_m3", 0.0, 1.5, unit="kg/m^3 (0: no air drag)")
        check_number(self.crr, "crr", 0.0, 0.05)
        check_number(self.gravity_m_s2, "gravity_m_s2", 1.0, 20.0, unit="m/s^2")

    def acceleration(self, v_m_s: float, slope_rad: float, cda_m2: float, brake_N: float) -> float:
        """dv/dt in m/s^2 (the right-hand side)."""
        g = self.gravity_m_s2
        return (g * (math.sin(slope_rad) - self.crr * math.cos(slope_rad))
                - 0.5 * self.air_density_kg_m3 * cda_m2 * v_m_s * v_m_s / self.mass_kg
                - brake_N / self.mass_kg)

    def terminal_speed_m_s(self, slope_deg: float, cda_m2: float | None = None) -> float:
        """Steady speed on a constant slope (no braking): sqrt(2 m g (sin - Crr cos) / (rho CdA));
        0 if the slope cannot overcome rolling resistance."""
        th = math.radians(slope_deg)
        drive = math.sin(th) - self.crr * math.cos(th)
        if drive <= 0:
            return 0.0
        cda = self.cda_m2 if cda_m2 is None else cda_m2
        return math.sqrt(2 * self.mass_kg * self.gravity_m_s2 * drive / (self.air_density_kg_m3 * cda))


@dataclass(frozen=True)
class DownhillRide:
    """A ride from speed `v0_m_s` for `duration_s` on `road` with rider `actions` (in time).

    `profile()` integrates it (once, cached) into a `TabulatedProfile`; `table()` gives the
    time series (t, s, v, a, slope, CdA, brake force)."""

    v0_m_s: float
    duration_s: float
    road: Road = field(default_factory=lambda: Road.constant(5.0))
    params: Longitudinal = field(default_factory=Longitudinal)
    actions: tuple = ()
    step_s: float = 0.01

    def __post_init__(self):
        check_number(self.v0_m_s, "v0_m_s", MIN_SPEED_M_S, MAX_SPEED_M_S, unit="m/s")
        check_number(self.duration_s, "duration_s", 0.0, 3600.0, low_open=True, unit="s")
        check_number(self.step_s, "step_s", 1e-4, 1.0, unit="s")
        if not isinstance(self.road, Road):
            raise ValueError(f"road must be a scenarios.longitudinal.Road, got {type(self.road).__name__}")
        if not isinstance(self.params, Longitudinal):
            raise ValueError(f"params must be a scenarios.longitudinal.Longitudinal, got {type(self.params).__name__}")
        object.__setattr__(self, "actions", tuple(self.actions))
        for i, act in enumerate(self.actions):
            if not isinstance(act, (SitUp, Brake)):
                raise ValueError(f"actions[{i}] must be SitUp or Brake, got {type(act).__name__}")
            if act.t_s > self.duration_s:
                raise ValueError(f"actions[{i}] ({type(act).__name__}).t_s must lie in [0, duration_s = "
                                 f"{self.duration_s:g}] s, got {act.t_s:g}")
            if isinstance(act, Brake) and act.force_N > self.params.mass_kg * self.params.gravity_m_s2:
                raise ValueError(f"actions[{i}] brake.force_N must lie in [0, m g = "
                                 f"{self.params.mass_kg * self.params.gravity_m_s2:.0f}] N, got {act.force_N:g}")

    # -- rider state in time ----------------------------------------------------------------------
    def cda_at(self, t_s: float) -> float:
        cda = self.params.cda_m2
        for act in sorted((a for a in self.actions if isinstance(a, SitUp)), key=lambda a: a.t_s):
            if t_s >= act.t_s:
                cda = act.cda_m2
        return cda

    def brake_at(self, t_s: float) -> float:
        return sum(a.force_N for a in self.actions if isinstance(a, Brake) and a.t_s <= t_s < a.until_s)

    def _breaks(self) -> list[float]:
        times = {0.0, self.duration_s}
        for a in self.actions:
            times.add(a.t_s)
            if isinstance(a, Brake) and math.isfinite(a.until_s) and a.until_s < self.duration_s:
                times.add(a.until_s)
        return sorted(t for t in times if 0.0 <= t <= self.duration_s)

    # -- integration --------------------------------------------------------------------------------
    def table(self) -> dict[str, np.ndarray]:
        cached = self.__dict__.get("_table")
        if cached is not None:
            return cached
        p = self.params
        n = int(math.ceil(self.duration_s / self.step_s - 1e-9)) + 1
        t_grid = np.minimum(np.arange(n) * self.step_s, self.duration_s)
        s_out = np.empty(n)
        v_out = np.empty(n)
        y = np.array([0.0, self.v0_m_s])
        breaks = self._breaks()
        stopped = lambda t, y: y[1] - MIN_SPEED_M_S  # noqa: E731
        stopped.terminal, stopped.direction = True, -1
        for ta, tb in zip(breaks[:-1], breaks[1:]):
            if tb <= ta:
                continue
            cda, brake = self.cda_at(ta), self.brake_at(ta)

            def rhs(t, y, cda=cda, brake=brake):
                return [y[1], p.acceleration(y[1], self.road.slope_rad(y[0]), cda, brake)]

            sol = solve_ivp(rhs, (ta, tb), y, method="DOP853", rtol=1e-10, atol=1e-10, dense_output=True,
                            events=stopped, max_step=max(1.0, self.step_s))
            if sol.status == 1:
                raise ValueError(f"the ride stops (v < {MIN_SPEED_M_S:g} m/s) at t = {sol.t_events[0][0]:.2f} s, "
                                 f"before duration_s = {self.duration_s:g} s: reduce the braking or the climb, "
                                 "or shorten the ride")
            if sol.status != 0:
                raise ArithmeticError(f"longitudinal integration failed on [{ta:g}, {tb:g}] s: {sol.message}")
            last = tb == breaks[-1]
            sel = (t_grid >= ta) & ((t_grid <= tb) if last else (t_grid < tb))
            Y = sol.sol(t_grid[sel])
            s_out[sel], v_out[sel] = Y[0], Y[1]
            y = sol.y[:, -1]
        slope = np.array([self.road.slope_rad(si) for si in s_out])
        cda = np.array([self.cda_at(t) for t in t_grid])
        brake = np.array([self.brake_at(t) for t in t_grid])
        acc = np.array([p.acceleration(v, th, c, b) for v, th, c, b in zip(v_out, slope, cda, brake)])
        out = {"t_s": t_grid, "s_m": s_out, "speed_m_s": v_out, "acceleration_m_s2": acc,
               "slope_deg": np.degrees(slope), "cda_m2": cda, "brake_N": brake}
        if v_out.max() > MAX_SPEED_M_S:
            raise ValueError(f"the ride reaches {v_out.max():.1f} m/s, above the {MAX_SPEED_M_S:g} m/s a bicycle "
                             "model is meant for: shorten it or make it less steep")
        object.__setattr__(self, "_table", out)
        return out

    def profile(self) -> TabulatedProfile:
        tab = self.table()
        return TabulatedProfile(tab["t_s"], tab["speed_m_s"], tab["acceleration_m_s2"], label=self.label)

    @property
    def label(self) -> str:
        acts = ", ".join((f"sit up at {a.t_s:g} s" if isinstance(a, SitUp) else f"brake {a.force_N:g} N at {a.t_s:g} s")
                         for a in self.actions)
        return f"downhill from {self.v0_m_s:g} m/s, {self.road!r}" + (f", {acts}" if acts else "")

    def to_dict(self) -> dict:
        return {"kind": "downhill", "v0_m_s": self.v0_m_s, "duration_s": self.duration_s,
                "road": self.road.to_dict(), "mass_kg": self.params.mass_kg, "cda_m2": self.params.cda_m2,
                "air_density_kg_m3": self.params.air_density_kg_m3, "crr": self.params.crr,
                "gravity_m_s2": self.params.gravity_m_s2, "actions": [a.to_dict() for a in self.actions]}

    # profile protocol, so a DownhillRide can be passed to simulate() directly
    def speed_m_s(self, t_s: float) -> float:
        return self.profile_cached.speed_m_s(t_s)

    def acceleration_m_s2(self, t_s: float) -> float:
        return self.profile_cached.acceleration_m_s2(t_s)

    @property
    def profile_cached(self) -> TabulatedProfile:
        prof = self.__dict__.get("_profile")
        if prof is None:
            prof = self.profile()
            object.__setattr__(self, "_profile", prof)
        return prof


def downhill_profile(v0_m_s: float, duration_s: float, slope_deg: float | None = None, road: Road | None = None,
                     actions=(), step_s: float = 0.01, **params) -> TabulatedProfile:
    """Shortcut: the tabulated speed profile of a descent; `params` are `Longitudinal` fields."""
    if (slope_deg is None) == (road is None):
        raise ValueError("give exactly one of slope_deg (constant slope) or road (a Road table)")
    road = Road.constant(slope_deg) if road is None else road
    return DownhillRide(v0_m_s, duration_s, road, Longitudinal(**params), tuple(actions), step_s).profile()
