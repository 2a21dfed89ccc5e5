"""Points of LPC / NS curves: multipliers, test functions, codim-2 events and curve ends.

Test functions (zero at the event, sign change between consecutive points):

* LPC: ``CPC`` numerator of the fold normal-form coefficient ``b_w``
  (:func:`.cycle_normal_forms.fold_coefficient`); ``R1`` ``int <phi*, w>`` (the
  Jordan chain of the multiplier 1 grows);
  ``LPNS`` ``|mu| - 1`` of the other complex multipliers; ``LPPD`` ``prod(mu + 1)``;
* NS: ``R1`` / ``R2`` ``sin theta`` where ``cos theta > 0`` / ``< 0`` (theta is
  continued unwrapped: at a Jordan block the curve would reflect into its mirror
  image theta -> -theta, so R1 and a defective R2 end the curve); ``R3`` ``cos theta + 1/2``; ``R4``
  ``cos theta``; ``CH`` ``Re d``;
  ``LPNS`` / ``PDNS`` ``prod(mu -+ 1)`` of the other multipliers; ``NSNS`` ``|mu| - 1``
  of another complex pair.

"Other multipliers" are the nontrivial Floquet multipliers without the
critical one(s) of the curve (the real one closest to 1 on LPC curves, the
pair closest to ``e^{+-i theta}`` on NS curves).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from .arclength import ArcPoint, locate_zero
from .collocation import profile_extrema
from .cycle_normal_forms import fold_coefficient, torus_coefficient
from .floquet import FloquetData, floquet_from_monodromy
from .results import Cycle, SpecialPoint

__all__ = ["CurveState", "analyse_curve_point", "detect_curve_events", "locate_curve_event",
           "locate_edge", "edge_end", "end_by_extrapolation", "pair_spread", "curve_special_point", "CURVE_EVENTS"]

CURVE_EVENTS = {"LPC": ("CPC", "R1", "LPNS", "LPPD"),
                "NS": ("R1", "R2", "R3", "R4", "CH", "LPNS", "PDNS", "NSNS")}
_SIGN_TESTS = {"LPC": ("CPC", "R1", "LPPD"), "NS": ("R1", "R2", "R3", "R4", "CH", "LPNS", "PDNS")}
# the NS coefficient d is singular where e^{2 i theta} is a multiplier too
_D_SINGULAR = ("R1", "R2", "R3")
# test functions that may change sign through a pole as well as through zero
_POLE_PRONE = ("CH", "CPC")


@dataclass
class CurveState:
    """An accepted point of an LPC / NS curve with its multipliers and test values."""

    arc: ArcPoint
    prob: object
    kind: str
    T: float
    p: np.ndarray
    p2d: np.ndarray
    theta: float
    floquet: FloquetData
    other: np.ndarray             # nontrivial multipliers without the critical one(s)
    amplitude: float              # largest scaled half peak-to-peak amplitude
    amplitude_vector: np.ndarray  # max_t |x_i(t)|
    deviation: np.ndarray         # profile minus its node mean
    unit_circle_error: float
    normal_form: float = np.nan
    tests: dict = field(default_factory=dict)
    coefficients: dict = field(default_factory=dict)

    @property
    def folded(self) -> float:
        """NS angle folded into [0, pi] (theta itself is continued unwrapped)."""
        return float(np.arccos(np.clip(np.cos(self.theta), -1.0, 1.0)))

    def vanished(self, prev: "CurveState", amp_min: float) -> bool:
        """Whether the orbit shrank to the equilibrium between ``prev`` and this point."""
        flip = float(np.sum(self.deviation * prev.deviation)) < 0.0
        return bool(self.amplitude < amp_min or flip)


def _other_multipliers(kind: str, mu: np.ndarray, theta: float):
    """(other multipliers, distance of the critical one(s) to the defining value)."""
    if mu.size == 0:
        return mu, np.nan
    if kind == "LPC":
        k = int(np.argmin(np.abs(mu - 1.0)))
        return np.delete(mu, k), float(abs(mu[k] - 1.0))
    e = np.exp(1j * theta)
    k1 = int(np.argmin(np.abs(mu - e)))
    rest = np.delete(mu, k1)
    if rest.size == 0:
        return rest, float(abs(abs(mu[k1]) - 1.0))
    k2 = int(np.argmin(np.abs(rest - np.conj(e))))
    err = max(abs(abs(mu[k1]) - 1.0), abs(abs(rest[k2]) - 1.0))
    return np.delete(rest, k2), float(err)


def _complex_test(other: np.ndarray) -> float:
    """|mu| - 1 of the complex multiplier closest to the unit circle (nan if none)."""
    c = other[other.imag != 0.0]
    if c.size == 0:
        return np.nan
    d = np.abs(c) - 1.0
    return float(d[np.argmin(np.abs(d))])


def analyse_curve_point(prob, arc: ArcPoint, kind: str, prev: Optional[CurveState],
                        normal_form: bool = True) -> CurveState:
    """Multipliers, extrema, normal form and test values of a curve point."""
    coll = prob.coll
    X, T, p = prob.unpack(arc.u)
    theta = float(arc.u[-1]) if kind == "NS" else np.nan
    fl = floquet_from_monodromy(coll.monodromy(arc.u), coll.rhs_at_start(arc.u))
    other, err = _other_multipliers(kind, fl.nontrivial, theta)
    lo, hi = profile_extrema(coll.scheme, coll.mesh, X)
    w = np.sqrt(coll.scales.state_weights(coll.n))
    st = CurveState(arc, prob, kind, float(T), p, p[coll.free].copy(), theta, fl, other,
                    float(np.max((hi - lo) * w) / 2.0), np.maximum(np.abs(lo), np.abs(hi)),
                    X - X.mean(axis=0), err)
    tests = {}
    real = other[other.imag == 0.0].real
    tests["LPPD" if kind == "LPC" else "PDNS"] = float(np.prod(other + 1.0).real)
    if kind == "LPC":
        tests["LPNS"] = _complex_test(other)
        if normal_form:
            nf = fold_coefficient(prob, arc.u, arc.ref)
            tests["CPC"], tests["R1"] = nf["numerator"], nf["r1"]
            st.normal_form, st.coefficients = nf["b_w"], nf
    else:
        tests["R1"] = float(np.sin(theta)) if np.cos(theta) > 0.0 else np.nan
        tests["R2"] = float(np.sin(theta)) if np.cos(theta) < 0.0 else np.nan
        tests["R3"] = float(np.cos(theta) + 0.5)
        tests["R4"] = float(np.cos(theta))
        tests["LPNS"] = float(np.prod(np.sign(real - 1.0))) * float(np.min(np.abs(real - 1.0),
                                                                           initial=np.inf))
        tests["NSNS"] = _complex_test(other)
        if normal_form:
            d = torus_coefficient(prob, arc.u, arc.ref)
            tests["CH"] = st.normal_form = float(d.real)
            st.coefficients = {"d": d}
    st.tests = tests
    return st


def detect_curve_events(A: CurveState, B: CurveState) -> List[str]:
    """Codim-2 events between consecutive curve points."""
    ev = []
    for kind in CURVE_EVENTS[A.kind]:
        a, b = A.tests.get(kind, np.nan), B.tests.get(kind, np.nan)
        if not (np.isfinite(a) and np.isfinite(b)):
            continue
        if kind in ("LPNS", "NSNS") and kind not in _SIGN_TESTS[A.kind]:
            # a complex pair of the other multipliers crossed the unit circle
            ua = int(np.sum(np.abs(A.other) > 1.0))
            ub = int(np.sum(np.abs(B.other) > 1.0))
            real_a = A.other[A.other.imag == 0.0]
            real_b = B.other[B.other.imag == 0.0]
            n_real = int(np.sum(np.abs(real_a) > 1.0) != np.sum(np.abs(real_b) > 1.0))
            if abs(ub - ua) - n_real >= 2 and np.sign(a) != np.sign(b):
                ev.append(kind)
        elif np.sign(a) != np.sign(b):
            ev.append(kind)
    return ev


def _special(st: CurveState, kind: str, k: int, located: bool, test: float, info: dict) -> SpecialPoint:
    """A codim-2 point (or curve end) as a SpecialPoint with the orbit there."""
    coll = st.prob.coll
    X, T, p = st.prob.unpack(st.arc.u)
    cyc = Cycle(coll.mesh.copy(), X.copy(), float(T), p.copy(), coll.index, coll.m)
    info = dict(info)
    info.update({"second_parameter": float(st.p2d[1]), "curve": st.kind,
                 "normal_form": st.normal_form, "unit_circle_error": st.unit_circle_error})
    if st.kind == "NS":
        info["angle"] = st.folded
    return SpecialPoint(kind, float(st.p2d[0]), p.copy(), float(T), st.floquet.multipliers.copy(),
                        X[0].copy(), int(k), cyc, bool(located), float(test), info,
                        st.arc.tangent.copy())


def edge_end(st: CurveState, k: int) -> SpecialPoint:
    """The curve end on the edge of the parameter box ('EP')."""
    return _special(st, "EP", k, True, 0.0, {"what": "edge of the parameter box"})


def curve_special_point(prob, st: CurveState, kind: str, k: int) -> SpecialPoint:
    """One regular point of the curve as a SpecialPoint of the curve's type."""
    return _special(st, kind, k, True, 0.0, {})


def _evaluator(drv, prob, A: CurveState, fn, normal_form: bool):
    """``sigma -> (fn(state), state)`` along the arc from ``A`` (the normal form only if the
    test function needs it)."""
    def evaluate(sigma):
        arc = drv.point_at(A.arc, sigma)
        if arc is None:
            return np.nan, None
        st = analyse_curve_point(prob, arc, A.kind, A, normal_form)
        return fn(st), st
    return evaluate


def _complete(prob, st: CurveState, A: CurveState) -> CurveState:
    """A located state with its normal form (skipped while locating)."""
    if st.coefficients or st is A:
        return st
    return analyse_curve_point(prob, st.arc, st.kind, A, True)


# events whose test function is (part of) the normal form
_NEEDS_NORMAL_FORM = {"LPC": ("CPC", "R1"), "NS": ("CH",)}


def locate_curve_event(drv, prob, A: CurveState, B: CurveState, kind: str, k: int):
    """Locate a codim-2 event between ``A`` and ``B`` (Illinois on its test function);
    ``(SpecialPoint, CurveState)``, or None for a sign change through a pole."""
    test = _locator_test(kind, A.kind)
    fa, fb = test(A), test(B)
    if not (np.isfinite(fa) and np.isfinite(fb)) or np.sign(fa) == np.sign(fb):
        return None
    s = drv.settings
    res = locate_zero(_evaluator(drv, prob, A, test, kind in _NEEDS_NORMAL_FORM[A.kind]), 0.0, fa,
                      B.arc.s - A.arc.s, fb, s.locate_tol, s.locate_max_iter, payload_b=B)
    st = _complete(prob, res.payload if res.payload is not None else B, A)
    if kind in _POLE_PRONE and not _through_zero(st, A, B, res.value, fa, fb):
        return None          # the test function went through infinity, not through zero
    sp_ = _special(st, kind, k, res.converged, res.value,
                   {"sigma": res.sigma, "iterations": res.iterations})
    _add_coefficients(sp_, st, kind)
    return sp_, st


def _locator_test(kind: str, curve: str):
    """Scalar, continuous test function used to locate ``kind``."""
    if kind in ("LPNS", "NSNS") and kind not in _SIGN_TESTS[curve]:
        return lambda st: _complex_test(st.other)
    if kind == "LPNS" and curve == "NS":
        def real_test(st):
            real = st.other[st.other.imag == 0.0].real
            return float(np.prod(real - 1.0)) if real.size else np.nan
        return real_test
    return lambda st: st.tests.get(kind, np.nan)


def _through_zero(st: CurveState, A: CurveState, B: CurveState, value, fa, fb) -> bool:
    """Whether a sign change of a normal-form test is a zero, not a pole: the located value
    is small and the coefficient itself (``|d|`` for CH) did not blow up."""
    if not abs(value) < 1e-3 * max(abs(fa), abs(fb)):
        return False
    if st.kind == "NS":
        mags = [abs(z.coefficients.get("d", np.nan)) for z in (A, B)]
        return bool(abs(st.coefficients.get("d", np.inf)) <= 10.0 * max(mags))
    return True


def _add_coefficients(sp_: SpecialPoint, st: CurveState, kind: str) -> None:
    """Normal-form data that apply at a codim-2 point of a cycle curve."""
    sp_.info.update({k: v for k, v in st.coefficients.items() if k in ("b", "b_w", "kappa", "d")})
    if kind in _D_SINGULAR and st.kind == "NS":
        sp_.info.pop("d", None)
        sp_.info["normal_form"] = None
        sp_.info["d_note"] = "the NS coefficient d is singular at 1:1, 1:2 and 1:3 resonances"
    if st.kind == "NS":
        sp_.info["angle"] = st.folded


def pair_spread(st: CurveState, target: float) -> float:
    """Smallest singular value of the two (unit) eigenvectors of the monodromy whose
    multipliers are closest to ``target`` (+1: without the trivial one, -1).  As an NS pair
    meets at +-1 it tends to zero for a Jordan block (the generic strong resonance) and stays
    of order one for a semisimple pair (e.g. on an orbit with a spatio-temporal symmetry,
    whose monodromy is the square of a half-period map)."""
    coll = st.prob.coll
    ev, V = np.linalg.eig(coll.monodromy(st.arc.u))
    V = V / np.linalg.norm(V, axis=0)
    k = list(np.argsort(np.abs(ev - target))[:3 if target > 0 else 2])
    if target > 0:               # drop the trivial multiplier (eigenvector f(x(0)))
        f0 = coll.rhs_at_start(st.arc.u)
        k.pop(int(np.argmax(np.abs(V[:, k].conj().T @ (f0 / np.linalg.norm(f0))))))
    return float(np.linalg.svd(V[:, k], compute_uv=False)[-1])


def locate_edge(drv, prob, A: CurveState, B: CurveState, bounds, k: int) -> CurveState:
    """The point where the curve between ``A`` (inside) and ``B`` (outside) crosses the box edge."""
    best, target = None, None
    for c in range(2):
        for edge in bounds[c]:
            fa, fb = A.p2d[c] - edge, B.p2d[c] - edge
            if np.isfinite(edge) and np.sign(fa) != np.sign(fb):
                w = fa / (fa - fb)
                if best is None or w < best:
                    best, target = w, (c, edge)
    if target is None:
        return B
    c, edge = target
    s = drv.settings
    res = locate_zero(_evaluator(drv, prob, A, lambda st: st.p2d[c] - edge, False), 0.0, A.p2d[c] - edge,
                      B.arc.s - A.arc.s, B.p2d[c] - edge, 1e-9, s.locate_max_iter, payload_b=B)
    return _complete(prob, res.payload if res.payload is not None else B, A)


def end_by_extrapolation(prob, states: List[CurveState], beyond: Optional[CurveState], what: str,
                         k: int) -> SpecialPoint:
    """Curve end where the orbit vanishes (``what='amplitude'``: HH / GH, extrapolated linearly in
    amplitude^2) or at a strong resonance (``'R1'``, ``'R2'``: theta^2 or (pi - theta)^2
    extrapolated to zero along the arclength)."""
    last = states[-1]
    if what == "amplitude":
        A, B = last, beyond
        a2 = np.array([1.0, (float(np.sum(B.deviation * A.deviation))
                             / max(float(np.sum(A.deviation ** 2)), 1e-300)) ** 2])
        a2 = a2 * A.amplitude ** 2
        ys = np.array([np.append(A.p2d, [A.T, A.theta]), np.append(B.p2d, [B.T, B.theta])])
        w = a2[0] / (a2[0] - a2[1]) if a2[0] != a2[1] else 1.0
        y0 = ys[0] + w * (ys[1] - ys[0])
        kind = "HH" if last.kind == "NS" else "GH"
        info = {"method": "extrapolated to zero amplitude", "amplitude_last": B.amplitude}
    else:
        s = np.array([z.arc.s for z in states])
        th = np.array([z.folded if what == "R1" else np.pi - z.folded for z in states])
        deg = min(len(states) - 1, 2)
        c = np.polyfit(s - s[-1], th ** 2, deg)
        roots = np.roots(c)
        roots = roots[np.isreal(roots)].real
        ds = np.sign(s[-1] - s[0]) if len(s) > 1 else 1.0
        ahead = roots[roots * ds >= -1e-12] if roots.size else roots
        s0 = float(ahead[np.argmin(np.abs(ahead))]) if ahead.size else 0.0
        y0 = np.array([np.polyval(np.polyfit(s - s[-1], [z.p2d[i] for z in states], deg), s0)
                       for i in range(2)] + [np.polyval(np.polyfit(s - s[-1], [z.T for z in states],
                                                                   deg), s0), 0.0 if what == "R1" else np.pi])
        kind = what
        info = {"method": f"{'theta' if what == 'R1' else 'pi - theta'}^2 extrapolated to zero along "
                          "the arclength", "angle_last": last.theta,
                "arclength_beyond_last": abs(s0)}
    sp_ = _special(last, kind, k, True, 0.0, info)
    p = sp_.parameters.copy()
    i1, i2 = prob.coll.free
    p[i1], p[i2] = y0[0], y0[1]
    sp_.parameter, sp_.parameters, sp_.period = float(y0[0]), p, float(y0[2])
    sp_.info["second_parameter"] = float(y0[1])
    return sp_
