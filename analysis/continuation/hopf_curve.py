"""Two-parameter continuation of Hopf points with HH / ZH / GH detection.

Pseudo-arclength continuation of the standard extended Hopf system
(:class:`.hopf.HopfSystem`, unknowns x, Re v, Im v, omega, p1, p2) with the
eigenvector phase referred to the previous point.  Along the curve:

* HH (double Hopf): another complex pair crosses the imaginary axis; the
  number of unstable non-critical eigenvalues changes by two more than the
  real crossings explain (a real pair +-lambda does not count, unlike the
  bialternate-product test); located on the real part of the non-critical
  complex eigenvalue closest to the axis;
* ZH (zero-Hopf): a real eigenvalue through zero;
* GH (generalised Hopf / Bautin): the first Lyapunov coefficient changes sign;
* BT (Bogdanov-Takens): the Hopf frequency omega goes through zero (the curve
  would turn into its mirror image omega -> -omega there, so it ends).

HH and BT points carry their normal-form coefficients
(:mod:`.equilibrium_normal_forms`).  A curve that leaves the parameter box ends
on its edge (the crossing is located, type 'EP' in ``HopfCurve.ends``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence, Union

import numpy as np
from tqdm.auto import tqdm

from .arclength import ArcPoint, PseudoArclength, join_directions, locate_zero
from .equilibrium_normal_forms import bogdanov_takens_coefficients, double_hopf_coefficients
from .equilibria import sorted_eigenvalues
from .hopf import HopfSystem, _newton_dense, critical_eigenvector, first_lyapunov_coefficient
from .results import STOP_BOUNDS, STOP_CODIM2, HopfCurve, HopfPoint, SpecialPoint
from .settings import ContinuationSettings, make_settings
from .system import jac_x

__all__ = ["continue_hopf_curve", "HOPF_CURVE_EVENTS"]

HOPF_CURVE_EVENTS = ("HH", "ZH", "GH", "BT")


class _HopfCurveProblem:
    """Arclength-problem wrapper of the extended Hopf system with two free parameters.

    Metric: equilibrium change plus scaled parameter changes (the
    eigenvector is left out, omega enters with ``omega_weight``).
    """

    def __init__(self, system, parameters, indices, scales, omega_weight):
        """Set up the extended system and the arclength weights."""
        self.hs = HopfSystem(system, parameters, indices)
        n = system.n
        self.size = self.hs.size
        self.weights = np.concatenate([np.ones(n), np.zeros(2 * n), [omega_weight],
                                       1.0 / np.asarray(scales, float) ** 2])

    def residual(self, y, vref):
        """Extended-system residual."""
        return self.hs.residual(y, vref)

    def jacobian(self, y, vref):
        """Extended-system Jacobian (dense)."""
        return self.hs.jacobian(y, vref)

    def make_reference(self, y):
        """Eigenvector of an accepted point: phase reference for the next one."""
        return self.hs.unpack(y)[1].copy()


@dataclass
class _HopfState:
    """A Hopf-curve point with its spectrum and test-function values."""

    arc: ArcPoint
    x: np.ndarray
    omega: float
    p: np.ndarray
    eigenvalues: np.ndarray
    l1: float
    unstable: int
    sign_real: float
    tau_hh: float
    tau_zh: float
    omega2: float
    omega_signed: float


def _analyse(system, prob: _HopfCurveProblem, arc: ArcPoint) -> _HopfState:
    """Eigenvalues, non-critical test quantities and l1 at a Hopf-curve point."""
    x, v, w_signed, p = prob.hs.unpack(arc.u)
    w = abs(w_signed)
    A = jac_x(system, x, p)
    ev = sorted_eigenvalues(A)
    keep = np.ones(len(ev), bool)
    keep[np.argmin(np.abs(ev - 1j * w))] = False
    other = np.where(keep, np.abs(ev + 1j * w), np.inf)
    keep[np.argmin(other)] = False
    rest = ev[keep]
    real = rest[rest.imag == 0.0].real
    cplx = rest[rest.imag > 0.0]
    tau_hh = float(cplx.real[np.argmin(np.abs(cplx.real))]) if cplx.size else np.nan
    om2 = float(cplx.imag[np.argmin(np.abs(cplx.real))]) if cplx.size else np.nan
    tau_zh = float(real[np.argmin(np.abs(real))]) if real.size else np.nan
    l1 = first_lyapunov_coefficient(system, x, p, w)
    return _HopfState(arc, x.copy(), w, p.copy(), ev, l1, int(np.sum(rest.real > 0)),
                      float(np.prod(np.sign(real))), tau_hh, tau_zh, om2, float(w_signed))


def _test(kind: str, st: _HopfState) -> float:
    """Scalar test function of an event type."""
    return {"HH": st.tau_hh, "ZH": st.tau_zh, "GH": st.l1, "BT": st.omega_signed}[kind]


def _detect(A: _HopfState, B: _HopfState, kinds) -> List[str]:
    """Events between consecutive Hopf-curve points (see module docstring)."""
    ev = []
    zh = A.sign_real != B.sign_real
    if zh and "ZH" in kinds:
        ev.append("ZH")
    if abs(B.unstable - A.unstable) - int(zh) >= 2 and "HH" in kinds:
        ev.append("HH")
    if np.sign(A.l1) != np.sign(B.l1) and "GH" in kinds:
        ev.append("GH")
    if np.sign(A.omega_signed) != np.sign(B.omega_signed) and "BT" in kinds:
        ev.append("BT")
    return ev


def _special(kind, st: _HopfState, indices, k, located, test, extra=None) -> SpecialPoint:
    """Package a Hopf-curve point as a :class:`SpecialPoint`."""
    info = {"omega": st.omega, "second_parameter": float(st.p[indices[1]]),
            "lyapunov": st.l1}
    if kind == "HH":
        info["omega2"] = st.omega2
    info.update(extra or {})
    return SpecialPoint(kind, float(st.p[indices[0]]), st.p.copy(),
                        2 * np.pi / st.omega if st.omega > 0 else np.inf,
                        st.eigenvalues.copy(), st.x.copy(), int(k), None, bool(located),
                        float(test), info, st.arc.tangent.copy())


def _coefficients(system, kind, st: _HopfState) -> dict:
    """Normal-form coefficients that apply at a codim-2 point of a Hopf curve."""
    try:
        if kind == "HH":
            return {"normal_form": double_hopf_coefficients(system, st.x, st.p, st.omega, st.omega2)}
        if kind == "BT":
            return {"normal_form": bogdanov_takens_coefficients(system, st.x, st.p)}
    except np.linalg.LinAlgError:
        return {}
    return {}


def _evaluator(system, drv, prob, A: _HopfState, fn):
    """``sigma -> (fn(state), state)`` along the arc from ``A``."""
    def evaluate(sigma):
        arc = drv.point_at(A.arc, sigma)
        if arc is None:
            return np.nan, None
        st = _analyse(system, prob, arc)
        return fn(st), st
    return evaluate


def _locate(system, drv, prob, A: _HopfState, B: _HopfState, kind, indices, k):
    """Illinois location of ``kind`` between ``A`` and ``B``: (SpecialPoint, state)."""
    fa, fb = _test(kind, A), _test(kind, B)
    if not (np.isfinite(fa) and np.isfinite(fb)) or np.sign(fa) == np.sign(fb):
        return _special(kind, B, indices, k, False, fb, {"reason": "no sign change"}), B
    s = drv.settings
    res = locate_zero(_evaluator(system, drv, prob, A, lambda st: _test(kind, st)), 0.0, fa,
                      B.arc.s - A.arc.s, fb, s.locate_tol, s.locate_max_iter, payload_b=B)
    st = res.payload if res.payload is not None else B
    extra = {"sigma": res.sigma, "iterations": res.iterations, "bracket": res.bracket}
    extra.update(_coefficients(system, kind, st))
    return _special(kind, st, indices, k, res.converged, res.value, extra), st


def _edge(system, drv, prob, A: _HopfState, B: _HopfState, bounds, idx) -> _HopfState:
    """The point where the curve between ``A`` (inside) and ``B`` (outside) crosses the box edge."""
    best = None
    for c in range(2):
        for edge in bounds[c]:
            fa, fb = A.p[idx[c]] - edge, B.p[idx[c]] - edge
            if np.isfinite(edge) and np.sign(fa) != np.sign(fb) and (best is None or fa / (fa - fb) < best[0]):
                best = (fa / (fa - fb), c, edge)
    if best is None:
        return B
    _, c, edge = best
    res = locate_zero(_evaluator(system, drv, prob, A, lambda st: st.p[idx[c]] - edge), 0.0,
                      A.p[idx[c]] - edge, B.arc.s - A.arc.s, B.p[idx[c]] - edge, 1e-9,
                      drv.settings.locate_max_iter, payload_b=B)
    return res.payload if res.payload is not None else B


def _inside(bounds, p, idx) -> bool:
    """Whether both free parameters lie in the box."""
    return all(bounds[c][0] <= p[idx[c]] <= bounds[c][1] for c in (0, 1))


def _one_direction(system, prob, y0, t_prev, bounds, kinds, s, bar):
    """Continue from ``y0`` with initial orientation ``t_prev``; states, special points,
    stop reason and end point."""
    drv = PseudoArclength(prob, s)
    first = drv.make_point(y0, t_prev, 0.0, 0)
    states = [_analyse(system, prob, first)]
    specials: List[SpecialPoint] = []
    idx = prob.hs.free
    stop, end = "", None
    gen = drv.run(first)
    for arc in gen:
        st = _analyse(system, prob, arc)
        A = states[-1]
        for kind in _detect(A, st, kinds):
            sp_, at = _locate(system, drv, prob, A, st, kind, idx, len(states) - 1)
            if not _inside(bounds, sp_.parameters, idx):
                continue
            if kind == "BT" and sp_.located:
                states.append(at)
                stop, end = STOP_CODIM2, sp_        # the Hopf curve ends at the BT point
                break
            specials.append(sp_)
        if stop:
            break
        if not _inside(bounds, st.p, idx):
            states.append(_edge(system, drv, prob, A, st, bounds, idx))
            stop = STOP_BOUNDS
            end = _special("EP", states[-1], idx, len(states) - 1, True, 0.0,
                           {"what": "edge of the parameter box"})
            break
        states.append(st)
        bar.update(1)
    else:
        stop = drv.stop_reason
        if len(states) > 1 and states[-1].omega < 0.05 * states[0].omega:
            stop, end = STOP_CODIM2, _bt_by_extrapolation(system, states[-2:], idx, len(states) - 1)
    gen.close()
    return states, specials, stop, end


def _bt_by_extrapolation(system, pair, idx, k) -> SpecialPoint:
    """BT end where the continuation stalled with omega -> 0 (the parameters move like omega^2
    there): x and p extrapolated linearly in omega^2 to omega = 0."""
    A, B = pair
    w = A.omega ** 2 / (A.omega ** 2 - B.omega ** 2)
    x = A.x + w * (B.x - A.x)
    p = A.p + w * (B.p - A.p)
    st = _HopfState(B.arc, x, 0.0, p, sorted_eigenvalues(jac_x(system, x, p)), B.l1, B.unstable,
                    B.sign_real, B.tau_hh, B.tau_zh, B.omega2, 0.0)
    extra = {"method": "extrapolated to omega = 0 in omega^2", "omega_last": B.omega}
    extra.update(_coefficients(system, "BT", st))
    return _special("BT", st, idx, k, True, 0.0, extra)


def continue_hopf_curve(system, x_eq: Union[np.ndarray, HopfPoint], omega: Optional[float],
                        parameters, indices: Sequence[int], *,
                        bounds1: Sequence[float] = (-np.inf, np.inf),
                        bounds2: Sequence[float] = (-np.inf, np.inf),
                        direction: Union[int, str] = "both", scales: Sequence[float] = (1.0, 1.0),
                        omega_weight: float = 0.0, detect: Sequence[str] = HOPF_CURVE_EVENTS,
                        settings: Optional[ContinuationSettings] = None, progress: bool = False,
                        **overrides) -> HopfCurve:
    """Continue a Hopf point in the two parameters ``indices = (i1, i2)``.

    Parameters
    ----------
    x_eq, omega, parameters : a Hopf point (equilibrium, frequency, parameter
        vector), approximately; it is first refined with ``p[i2]`` fixed.
        ``x_eq`` may be a :class:`HopfPoint` (then ``omega`` and
        ``parameters`` may be None).
    bounds1, bounds2 : stop when ``p[i1]`` / ``p[i2]`` leave these intervals.
    direction : +1 / -1 (sign of the initial change of ``p[i2]``, or of
        ``p[i1]`` where the curve is nearly horizontal) or 'both'.
    scales : parameter scales in the arclength metric (steps are measured
        in ``dp/scale`` plus the equilibrium change).
    detect : subset of ('HH', 'ZH', 'GH', 'BT').
    settings, overrides : :class:`ContinuationSettings` and field overrides.

    Returns
    -------
    HopfCurve ordered along the curve (for 'both': from the -1 end to the +1 end).
    """
    if isinstance(x_eq, HopfPoint):
        omega = x_eq.omega if omega is None else omega
        parameters = x_eq.parameters if parameters is None else parameters
        x_eq = x_eq.x
    s = make_settings(settings, **overrides)
    i1, i2 = int(indices[0]), int(indices[1])
    p0 = np.array(parameters, dtype=float)
    x0 = np.array(x_eq, dtype=float)
    A = jac_x(system, x0, p0)
    q, _, lam = critical_eigenvector(A, omega)
    for free in ([i1], [i2]):
        hs = HopfSystem(system, p0, free)
        y1, ok, _ = _newton_dense(lambda z: hs.residual(z, q), lambda z: hs.jacobian(z, q),
                                  hs.pack(x0, q, abs(lam.imag), p0))
        if ok:
            xh, vh, wh, ph = hs.unpack(y1)
            break
    else:
        raise RuntimeError("could not converge to a Hopf point from the given guess")
    prob = _HopfCurveProblem(system, ph, (i1, i2), scales, omega_weight)
    y0 = prob.hs.pack(xh, vh, wh, ph)
    J = prob.jacobian(y0, vh)
    t = np.linalg.svd(J)[2][-1]
    n = system.n
    tp = t[3 * n + 1:] * np.sqrt(prob.weights[3 * n + 1:])
    comp = 3 * n + 2 if abs(tp[1]) >= 0.2 * abs(tp[0]) else 3 * n + 1
    t = t * np.sign(t[comp])
    bounds = (tuple(bounds1), tuple(bounds2))
    dirs = [-1, 1] if direction == "both" else [int(np.sign(direction))]
    bar = tqdm(total=s.max_steps * len(dirs), desc="hopf curve", disable=not progress, leave=False)
    parts = []
    for d in dirs:
        parts.append((d,) + _one_direction(system, prob, y0, d * t, bounds, detect, s, bar))
    bar.close()
    states, specials, stops, ends = join_directions(parts, len(dirs))
    return HopfCurve((i1, i2), np.array([z.p for z in states]), np.array([z.x for z in states]),
                     np.array([z.omega for z in states]),
                     np.array([z.eigenvalues for z in states]),
                     np.array([z.l1 for z in states]), specials, "; ".join(stops), ends)
