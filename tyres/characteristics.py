"""Steady-state tyre characteristics normalised by the vertical load.

Each tyre maps side-slip ``alpha`` [rad] and camber ``gamma`` [rad] to

* ``fy = Fy/Fz`` [-]   lateral force over vertical load,
* ``mz_m = Mz/Fz`` [m] aligning torque over vertical load,

and their four partial derivatives, computed analytically.  The model is
separable (Tomiati, Colombo, Magnani 2018, eqs. 1-2)::

    Fy/Fz = F_camber(gamma) + F_sideslip(alpha)
    Mz/Fz = M_twisting(gamma) + M_selfaligning(alpha)

Sign convention
---------------
Axes of Meijaard et al. 2007: x forward, y to the right, z down.

* ``Fy`` acts along +y (to the right); ``Fz`` is the load magnitude (> 0).
* ``Mz`` is the moment about +z (down): positive Mz turns the heading to
  the right.
* ``alpha = -atan(V_y / V_x)`` with (V_x, V_y) the contact-point velocity in
  the wheel heading frame: alpha > 0 when the contact point moves to the
  LEFT of the heading, so alpha > 0 produces Fy > 0 (C_falpha > 0).
* ``gamma`` > 0 when the top of the wheel leans to the right (+y); camber
  thrust then pushes to the right (C_fgamma > 0) and the twisting torque
  turns the wheel into the lean (C_mgamma > 0).

With this convention the paper's coefficients keep the paper's signs:
C_malpha < 0 is the aligning effect (the torque turns the wheel towards its
velocity) and the pneumatic trail is -C_malpha/C_falpha = 0.3438/13.751
= 0.025 m behind the contact point.

Models
------
* :class:`LinearTyre` -- eq. 3, coefficients of Table 1.
* :class:`PaperTyre` -- eqs. 6-9 (11-12), parameters of Table 2.
* :class:`MagicFormulaTyre` -- eq. 13 per component, B from eq. 14.

Common options
--------------
``scale`` [-] multiplies all four characteristics (section 3.3, "softer or
less structured tyre": saturation values and slopes drop together).
``camber_torque=False`` removes the camber twisting torque M_twisting
(used by Whipple-limit checks).

``evaluate`` is vectorised over numpy arrays; ``evaluate_scalar`` is the
plain-float ``math`` path meant for Exudyn user functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from . import _validate as v
from .components import ATAN, SIN, TANH, Component, check_table, component_value

__all__ = [
    "Tyre",
    "ComponentTyre",
    "TyreResponse",
    "TyreSlopes",
    "LinearTyre",
    "PaperTyre",
    "MagicFormulaTyre",
]

# Upper bound for A5 and for the Magic Formula shape factor C times pi/2:
# keeping the sine argument below 2*pi lets a characteristic cross zero at
# most once for alpha > 0 (the paper's A5 = 3.23 > pi does cross once, as
# real aligning torques do at large slip); beyond it the curve oscillates.
_SINE_ARG_MAX = 2.0 * math.pi


@dataclass(frozen=True)
class TyreResponse:
    """Normalised tyre outputs and their analytic partial derivatives.

    Attributes: ``fy`` = Fy/Fz [-]; ``mz_m`` = Mz/Fz [m];
    ``dfy_dalpha``, ``dfy_dgamma`` [1/rad]; ``dmz_dalpha``, ``dmz_dgamma``
    [m/rad].  Each is a float for scalar inputs, otherwise an array of the
    broadcast input shape.
    """

    fy: Any
    mz_m: Any
    dfy_dalpha: Any
    dfy_dgamma: Any
    dmz_dalpha: Any
    dmz_dgamma: Any


class TyreSlopes(NamedTuple):
    """Small-angle slopes (derivatives at alpha = gamma = 0), scale applied."""

    C_falpha_1_rad: float
    C_fgamma_1_rad: float
    C_malpha_m_rad: float
    C_mgamma_m_rad: float


def _shaped(x, shape):
    """Broadcast one output to ``shape``; 0-d results become numpy floats."""
    x = np.asarray(x, dtype=float)
    if shape == ():
        return x[()]
    if x.shape != shape:
        x = np.broadcast_to(x, shape).copy()  # copy: callers may write into it
    return x


def _sech2(u: float) -> float:
    """1/cosh(u)^2 for a float: relative accuracy kept deep in saturation, no overflow.

    1 - tanh(u)^2 would cancel catastrophically where tanh -> 1, and
    math.cosh overflows beyond |u| ~ 710.
    """
    e = math.exp(-2.0 * abs(u))
    return 4.0 * e / ((1.0 + e) * (1.0 + e))


def _sech2_array(u: np.ndarray) -> np.ndarray:
    """Array version of :func:`_sech2`."""
    e = np.exp(-2.0 * np.abs(u))
    return 4.0 * e / ((1.0 + e) * (1.0 + e))


class Tyre:
    """Shared machinery of every tyre law: scale, camber-torque flag, broadcasting, slopes, the
    compiled form (`components`). A law implements `_components`, `_arrays`, `evaluate_scalar`,
    `parameters` (or derives from `ComponentTyre`, which needs only `_components` and `parameters`)."""

    def __init__(self, scale: float, camber_torque: bool) -> None:
        self._frozen = False
        self._scale = v.positive("scale", scale)
        self._camber_torque = v.flag("camber_torque", camber_torque)
        # Factor on the twisting torque; 0 switches M_twisting off.
        self._k_twist = 1.0 if self._camber_torque else 0.0

    def __setattr__(self, name: str, value: Any) -> None:
        # Immutable after construction: the hot-path constants are derived
        # from the parameters, so editing one in place would desync them.
        if getattr(self, "_frozen", False):
            raise AttributeError(f"{type(self).__name__} is immutable; use .replace({name}=...)")
        object.__setattr__(self, name, value)

    def _freeze(self) -> None:
        self._frozen = True

    # -- to be provided by subclasses ---------------------------------
    def _raw_slopes(self) -> tuple[float, float, float, float]:
        """Unscaled (C_falpha, C_fgamma, C_malpha, C_mgamma) [1/rad, 1/rad, m/rad, m/rad]; every model
        names its slopes alike (PaperTyre derives C_malpha from eq. 10)."""
        return (self.C_falpha_1_rad, self.C_fgamma_1_rad, self.C_malpha_m_rad, self.C_mgamma_m_rad)

    def _arrays(self, a: np.ndarray, g: np.ndarray) -> tuple:
        """Six outputs for float arrays ``a`` [rad], ``g`` [rad] (any broadcastable shapes)."""
        raise NotImplementedError

    def _components(self) -> tuple:
        """The four unscaled components (`tyres.components.Component`: F vs alpha, F vs gamma, M vs
        alpha, M vs gamma) of the characteristic."""
        raise NotImplementedError

    def evaluate_scalar(self, alpha: float, gamma: float) -> tuple[float, float, float, float, float, float]:
        """(fy, mz_m, dfy_dalpha, dfy_dgamma, dmz_dalpha, dmz_dgamma) for plain floats [rad]."""
        raise NotImplementedError

    def parameters(self) -> dict[str, Any]:
        """Constructor keyword arguments that rebuild this tyre."""
        raise NotImplementedError

    # -- common API ---------------------------------------------------
    @property
    def scale(self) -> float:
        """Factor [-] applied to all four characteristics."""
        return self._scale

    @property
    def camber_torque(self) -> bool:
        """False when the camber twisting torque is switched off."""
        return self._camber_torque

    def evaluate(self, alpha_rad, gamma_rad) -> TyreResponse:
        """Characteristics at side-slip ``alpha_rad`` and camber ``gamma_rad`` [rad].

        Inputs broadcast against each other like numpy operands; scalars in
        give floats out.
        """
        a = np.asarray(alpha_rad, dtype=float)
        g = np.asarray(gamma_rad, dtype=float)
        shape = np.broadcast_shapes(a.shape, g.shape)
        return TyreResponse(*(_shaped(x, shape) for x in self._arrays(a, g)))

    def components(self) -> np.ndarray:
        """(4, 5) table (B, C, D, inner, outer) of the compiled kernels (`tyres.components`), scale and
        camber_torque folded into D."""
        t = check_table(self._components()).copy()
        t[:, 2] *= self._scale
        t[3, 2] *= self._k_twist
        return t

    def slopes(self) -> TyreSlopes:
        """Effective small-angle slopes: scale applied, C_mgamma = 0 without camber torque."""
        cfa, cfg, cma, cmg = self._raw_slopes()
        s = self._scale
        return TyreSlopes(s * cfa, s * cfg, s * cma, s * self._k_twist * cmg)

    def linearised(self) -> "LinearTyre":
        """The linear tyre (eq. 3) with the same slopes, scale and camber_torque flag."""
        cfa, cfg, cma, cmg = self._raw_slopes()
        return LinearTyre(cfa, cfg, cma, cmg, scale=self._scale, camber_torque=self._camber_torque)

    def replace(self, **changes) -> "Tyre":
        """A new tyre of the same class with some constructor arguments changed."""
        return type(self)(**{**self.parameters(), **changes})

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={val!r}" for k, val in self.parameters().items())
        return f"{type(self).__name__}({args})"

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self.parameters() == other.parameters()

    def __hash__(self) -> int:
        return hash((type(self).__name__, tuple(self.parameters().items())))


_Tyre = Tyre  # the former private name


class ComponentTyre(Tyre):
    """A tyre law given by its four components alone: a subclass implements `_components()` (unscaled
    `Component` rows), `parameters()` and a constructor that calls ``super().__init__(scale,
    camber_torque)``, sets its coefficients and ends with ``self._freeze()``."""

    def _raw_slopes(self):
        return tuple(float(component_value(row, np.zeros(1))[1][0]) for row in check_table(self._components()))

    def _arrays(self, a, g):
        t = self.components()
        (fa, dfa), (fg, dfg) = component_value(t[0], a), component_value(t[1], g)
        (ma, dma), (mg, dmg) = component_value(t[2], a), component_value(t[3], g)
        return fa + fg, ma + mg, dfa, dfg, dma, dmg

    def evaluate_scalar(self, alpha, gamma):
        arrays = self._arrays(np.array([float(alpha)]), np.array([float(gamma)]))
        return tuple(float(np.reshape(x, -1)[0]) for x in arrays)


class LinearTyre(Tyre):
    """Linear characteristics, eq. 3 (Table 1 of the paper).

    Fy/Fz = C_falpha*alpha + C_fgamma*gamma;  Mz/Fz = C_malpha*alpha + C_mgamma*gamma.

    Parameters: ``C_falpha_1_rad`` > 0 [1/rad]; ``C_fgamma_1_rad`` [1/rad],
    ``C_malpha_m_rad`` [m/rad] (< 0 aligns), ``C_mgamma_m_rad`` [m/rad]: any
    finite values; ``scale`` > 0 [-]; ``camber_torque`` bool.
    """

    def __init__(
        self,
        C_falpha_1_rad: float,
        C_fgamma_1_rad: float,
        C_malpha_m_rad: float,
        C_mgamma_m_rad: float,
        scale: float = 1.0,
        camber_torque: bool = True,
    ) -> None:
        super().__init__(scale, camber_torque)
        self.C_falpha_1_rad = v.positive("C_falpha_1_rad", C_falpha_1_rad, "1/rad")
        self.C_fgamma_1_rad = v.finite("C_fgamma_1_rad", C_fgamma_1_rad)
        self.C_malpha_m_rad = v.finite("C_malpha_m_rad", C_malpha_m_rad)
        self.C_mgamma_m_rad = v.finite("C_mgamma_m_rad", C_mgamma_m_rad)
        # Effective (scaled) slopes, precomputed for the hot scalar path.
        self._s = self.slopes()
        self._freeze()

    def parameters(self):
        return dict(
            C_falpha_1_rad=self.C_falpha_1_rad,
            C_fgamma_1_rad=self.C_fgamma_1_rad,
            C_malpha_m_rad=self.C_malpha_m_rad,
            C_mgamma_m_rad=self.C_mgamma_m_rad,
            scale=self._scale,
            camber_torque=self._camber_torque,
        )

    def _arrays(self, a, g):
        cfa, cfg, cma, cmg = self._s
        return (cfa * a + cfg * g, cma * a + cmg * g, cfa, cfg, cma, cmg)

    def evaluate_scalar(self, alpha, gamma):
        cfa, cfg, cma, cmg = self._s
        return (cfa * alpha + cfg * gamma, cma * alpha + cmg * gamma, cfa, cfg, cma, cmg)

    def linearised(self) -> "LinearTyre":
        """Already linear: returns ``self`` (tyres are immutable)."""
        return self

    def _components(self):
        return tuple(Component(1.0, 1.0, slope) for slope in self._raw_slopes())


class PaperTyre(Tyre):
    """Nonlinear characteristics of the paper, eqs. 6-9 (11-12), Table 2.

    Fy/Fz = A1 tanh(C_fgamma gamma / A1) + A2 tanh(C_falpha alpha / A2)
    Mz/Fz = A3 tanh(C_mgamma gamma / A3) + A4 sin(A5 tanh(A6 alpha))

    Parameters (units): ``C_falpha_1_rad`` > 0 [1/rad]; ``C_fgamma_1_rad``
    [1/rad] and ``C_mgamma_m_rad`` [m/rad] finite; ``A1`` > 0 [-] and ``A2``
    > 0 [-] saturation of the camber and side-slip force; ``A3_m`` > 0 [m]
    saturation of the twisting torque; ``A4_m`` [m] finite, peak of the
    aligning torque (< 0 aligns); ``0 < A5 < 2*pi`` [-] shape; ``A6`` > 0 [1/rad].
    The aligning stiffness is derived, C_malpha = A4*A5*A6 (eq. 10).
    """

    def __init__(
        self,
        C_falpha_1_rad: float,
        C_fgamma_1_rad: float,
        C_mgamma_m_rad: float,
        A1: float,
        A2: float,
        A3_m: float,
        A4_m: float,
        A5: float,
        A6: float,
        scale: float = 1.0,
        camber_torque: bool = True,
    ) -> None:
        super().__init__(scale, camber_torque)
        self.C_falpha_1_rad = v.positive("C_falpha_1_rad", C_falpha_1_rad, "1/rad")
        self.C_fgamma_1_rad = v.finite("C_fgamma_1_rad", C_fgamma_1_rad)
        self.C_mgamma_m_rad = v.finite("C_mgamma_m_rad", C_mgamma_m_rad)
        self.A1 = v.positive("A1", A1)
        self.A2 = v.positive("A2", A2)
        self.A3_m = v.positive("A3_m", A3_m, "m")
        self.A4_m = v.finite("A4_m", A4_m)
        self.A5 = v.in_open_interval("A5", A5, 0.0, _SINE_ARG_MAX, "2*pi")
        self.A6 = v.positive("A6", A6, "1/rad")

        # Precomputed products for the hot scalar path (scale folded in).
        s, kt = self._scale, self._k_twist
        self._kg1 = self.C_fgamma_1_rad / self.A1  # tanh argument per rad of camber
        self._ka2 = self.C_falpha_1_rad / self.A2
        self._kg3 = self.C_mgamma_m_rad / self.A3_m
        self._sA1, self._sA2, self._sA3 = s * self.A1, s * self.A2, s * kt * self.A3_m
        self._sA4 = s * self.A4_m
        self._sCfg, self._sCfa = s * self.C_fgamma_1_rad, s * self.C_falpha_1_rad
        self._sCmg = s * kt * self.C_mgamma_m_rad
        self._sCma = s * self.C_malpha_m_rad
        self._freeze()

    def _components(self):
        return (Component(self.C_falpha_1_rad / self.A2, 1.0, self.A2, TANH),
                Component(self.C_fgamma_1_rad / self.A1, 1.0, self.A1, TANH),
                Component(self.A6, self.A5, self.A4_m, TANH, SIN),
                Component(self.C_mgamma_m_rad / self.A3_m, 1.0, self.A3_m, TANH))

    @property
    def C_malpha_m_rad(self) -> float:
        """Aligning stiffness [m/rad] (unscaled), eq. 10: A4*A5*A6."""
        return self.A4_m * self.A5 * self.A6

    def parameters(self):
        return dict(
            C_falpha_1_rad=self.C_falpha_1_rad,
            C_fgamma_1_rad=self.C_fgamma_1_rad,
            C_mgamma_m_rad=self.C_mgamma_m_rad,
            A1=self.A1,
            A2=self.A2,
            A3_m=self.A3_m,
            A4_m=self.A4_m,
            A5=self.A5,
            A6=self.A6,
            scale=self._scale,
            camber_torque=self._camber_torque,
        )

    def _arrays(self, a, g):
        ug, ua, um, uh = self._kg1 * g, self._ka2 * a, self._kg3 * g, self.A6 * a
        arg = self.A5 * np.tanh(uh)
        # d/dx A tanh(k x / A) = k sech^2(k x / A)
        return (
            self._sA1 * np.tanh(ug) + self._sA2 * np.tanh(ua),
            self._sA3 * np.tanh(um) + self._sA4 * np.sin(arg),
            self._sCfa * _sech2_array(ua),
            self._sCfg * _sech2_array(ug),
            self._sCma * np.cos(arg) * _sech2_array(uh),
            self._sCmg * _sech2_array(um),
        )

    def evaluate_scalar(self, alpha, gamma):
        tanh = math.tanh
        ug, ua, um, uh = self._kg1 * gamma, self._ka2 * alpha, self._kg3 * gamma, self.A6 * alpha
        arg = self.A5 * tanh(uh)
        return (
            self._sA1 * tanh(ug) + self._sA2 * tanh(ua),
            self._sA3 * tanh(um) + self._sA4 * math.sin(arg),
            self._sCfa * _sech2(ua),
            self._sCfg * _sech2(ug),
            self._sCma * math.cos(arg) * _sech2(uh),
            self._sCmg * _sech2(um),
        )


# Component names of the Magic Formula tyre, in slope order.
_MF_COMPONENTS = (
    ("falpha", "C_falpha_1_rad", "D_falpha"),
    ("fgamma", "C_fgamma_1_rad", "D_fgamma"),
    ("malpha", "C_malpha_m_rad", "D_malpha_m"),
    ("mgamma", "C_mgamma_m_rad", "D_mgamma_m"),
)


def _mf_B(slope_name: str, slope: float, D_name: str, D, C_name: str, C) -> tuple[float, float, float]:
    """Validate one Magic Formula component and return (B [1/rad], C [-], D)."""
    C = v.in_open_interval(C_name, C, 0.0, 2.0 * _SINE_ARG_MAX / math.pi, "4")
    D = v.finite(D_name, D)
    if slope == 0.0:
        return 0.0, C, D  # the component is identically zero
    if D == 0.0 or (D > 0.0) != (slope > 0.0):
        raise ValueError(
            f"{D_name} must be a nonzero finite number with the sign of {slope_name}={slope!r} "
            f"(so that B = slope/(C*D) > 0) (got {D!r})"
        )
    return slope / (C * D), C, D  # eq. 14: slope = D*C*B


class MagicFormulaTyre(Tyre):
    """Simplified Magic Formula per component, eqs. 13-14 of the paper.

    Each of the four components is y = D sin(C atan(B x)) with x = alpha or
    gamma [rad] and B = slope/(C*D) [1/rad] (eq. 14), so the small-angle
    slopes equal the given linear coefficients.

    Parameters: the four slopes (units and ranges as :class:`LinearTyre`);
    keyword-only peak factors ``D_falpha``, ``D_fgamma`` [-], ``D_malpha_m``,
    ``D_mgamma_m`` [m] (finite, nonzero, sign of the slope; free if the slope
    is 0) and shape factors ``C_shape_falpha`` ... ``C_shape_mgamma`` with
    0 < C < 4 [-].  Peak |D| is reached at B x = tan(pi/(2C)) when C > 1;
    the asymptote is D sin(C pi/2).
    """

    def __init__(
        self,
        C_falpha_1_rad: float,
        C_fgamma_1_rad: float,
        C_malpha_m_rad: float,
        C_mgamma_m_rad: float,
        *,
        D_falpha: float,
        C_shape_falpha: float,
        D_fgamma: float,
        C_shape_fgamma: float,
        D_malpha_m: float,
        C_shape_malpha: float,
        D_mgamma_m: float,
        C_shape_mgamma: float,
        scale: float = 1.0,
        camber_torque: bool = True,
    ) -> None:
        super().__init__(scale, camber_torque)
        self.C_falpha_1_rad = v.positive("C_falpha_1_rad", C_falpha_1_rad, "1/rad")
        self.C_fgamma_1_rad = v.finite("C_fgamma_1_rad", C_fgamma_1_rad)
        self.C_malpha_m_rad = v.finite("C_malpha_m_rad", C_malpha_m_rad)
        self.C_mgamma_m_rad = v.finite("C_mgamma_m_rad", C_mgamma_m_rad)
        given = {
            "D_falpha": D_falpha, "C_shape_falpha": C_shape_falpha,
            "D_fgamma": D_fgamma, "C_shape_fgamma": C_shape_fgamma,
            "D_malpha_m": D_malpha_m, "C_shape_malpha": C_shape_malpha,
            "D_mgamma_m": D_mgamma_m, "C_shape_mgamma": C_shape_mgamma,
        }  # fmt: skip
        self._bcd: dict[str, tuple[float, float, float]] = {}
        for comp, slope_name, D_name in _MF_COMPONENTS:
            C_name = f"C_shape_{comp}"
            self._bcd[comp] = _mf_B(
                slope_name, getattr(self, slope_name), D_name, given[D_name], C_name, given[C_name]
            )

        # Hot-path constants per component: (B, C, scaled D, scaled slope);
        # the slope is used as given rather than rebuilt as B*C*D.
        s, kt = self._scale, self._k_twist
        factor = {"falpha": s, "fgamma": s, "malpha": s, "mgamma": s * kt}
        self._hot = tuple(
            (*self._bcd[c][:2], factor[c] * self._bcd[c][2], factor[c] * getattr(self, slope_name))
            for c, slope_name, _ in _MF_COMPONENTS
        )
        self._freeze()

    @classmethod
    def matching(cls, paper_tyre: PaperTyre) -> "MagicFormulaTyre":
        """Magic Formula tyre equivalent to a :class:`PaperTyre` (our choice).

        The paper does not publish B, C, D; we take the same small-angle
        slopes (eq. 14) and:

        * the three tanh components: D = A_i, C = 1 -- monotonic saturation
          to the same asymptote A_i;
        * aligning torque: D = A4, C = 2*A5/pi -- the same extreme value A4
          (reached when A5 > pi/2) and the same asymptote A4*sin(A5).

        ``scale`` and ``camber_torque`` are copied.
        """
        if not isinstance(paper_tyre, PaperTyre):
            raise ValueError(f"paper_tyre must be a PaperTyre (got {type(paper_tyre).__name__})")
        p = paper_tyre
        return cls(
            p.C_falpha_1_rad,
            p.C_fgamma_1_rad,
            p.C_malpha_m_rad,
            p.C_mgamma_m_rad,
            D_falpha=p.A2,
            C_shape_falpha=1.0,
            D_fgamma=p.A1,
            C_shape_fgamma=1.0,
            D_malpha_m=p.A4_m,
            C_shape_malpha=2.0 * p.A5 / math.pi,
            D_mgamma_m=p.A3_m,
            C_shape_mgamma=1.0,
            scale=p.scale,
            camber_torque=p.camber_torque,
        )

    def coefficients(self) -> dict[str, tuple[float, float, float]]:
        """Unscaled (B [1/rad], C [-], D [-] or [m]) for falpha, fgamma, malpha, mgamma."""
        return dict(self._bcd)

    def _components(self):
        return tuple(Component(*self._bcd[comp], ATAN, SIN) for comp in ("falpha", "fgamma", "malpha", "mgamma"))

    def parameters(self):
        out: dict[str, Any] = dict(
            C_falpha_1_rad=self.C_falpha_1_rad,
            C_fgamma_1_rad=self.C_fgamma_1_rad,
            C_malpha_m_rad=self.C_malpha_m_rad,
            C_mgamma_m_rad=self.C_mgamma_m_rad,
        )
        for comp, _, D_name in _MF_COMPONENTS:
            _, C, D = self._bcd[comp]
            out[D_name] = D
            out[f"C_shape_{comp}"] = C
        out["scale"] = self._scale
        out["camber_torque"] = self._camber_torque
        return out

    def _arrays(self, a, g):
        (y_fa, d_fa), (y_fg, d_fg), (y_ma, d_ma), (y_mg, d_mg) = (
            self._component_arrays(hot, x) for hot, x in zip(self._hot, (a, g, a, g))
        )
        return (y_fa + y_fg, y_ma + y_mg, d_fa, d_fg, d_ma, d_mg)

    @staticmethod
    def _component_arrays(hot, x):
        B, C, sD, s_slope = hot
        u = B * x
        ct = C * np.arctan(u)
        # d/dx D sin(C atan(Bx)) = D C B cos(C atan(Bx)) / (1 + (Bx)^2)
        return sD * np.sin(ct), s_slope * np.cos(ct) / (1.0 + u * u)

    def evaluate_scalar(self, alpha, gamma):
        atan, sin, cos = math.atan, math.sin, math.cos
        (B1, C1, D1, k1), (B2, C2, D2, k2), (B3, C3, D3, k3), (B4, C4, D4, k4) = self._hot
        u1 = B1 * alpha
        u2 = B2 * gamma
        u3 = B3 * alpha
        u4 = B4 * gamma
        c1 = C1 * atan(u1)
        c2 = C2 * atan(u2)
        c3 = C3 * atan(u3)
        c4 = C4 * atan(u4)
        return (
            D1 * sin(c1) + D2 * sin(c2),
            D3 * sin(c3) + D4 * sin(c4),
            k1 * cos(c1) / (1.0 + u1 * u1),
            k2 * cos(c2) / (1.0 + u2 * u2),
            k3 * cos(c3) / (1.0 + u3 * u3),
            k4 * cos(c4) / (1.0 + u4 * u4),
        )
