"""Generic pseudo-arclength predictor-corrector (Keller) with step control.

A *problem* has ``size`` (number of unknowns ``M``), ``weights`` (diagonal
arclength metric, length ``M``), ``residual(u, ref)`` (``M-1`` equations),
``jacobian(u, ref)`` (``(M-1, M)`` dense or scipy.sparse) and
``make_reference(u)`` (data frozen at an accepted point, e.g. the phase
reference of a periodic orbit).  The driver knows nothing else.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .settings import ContinuationSettings

# Minimum degree on A^T + A suits the almost block-bidiagonal collocation
# matrices: ~6x less fill and ~4x faster than the default COLAMD on a
# 12-state model with dense Jacobian blocks.
PERMC_SPEC = "MMD_AT_PLUS_A"

__all__ = ["ArcPoint", "NewtonResult", "PseudoArclength", "solve_bordered", "factorize_bordered",
           "locate_zero", "LocateResult", "join_directions"]


@dataclass
class NewtonResult:
    """Outcome of one Newton correction."""

    u: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float
    factor: Any = None
    chord: bool = False          # converged on the Jacobian of the starting point


@dataclass
class ArcPoint:
    """A converged point with its unit tangent and frozen reference.

    ``lin``: the problem's linearisation at ``u`` (problems with ``factorize(...,
    lin=...)``), reused as the chord Jacobian of the next correction."""

    u: np.ndarray
    tangent: np.ndarray
    ref: Any
    s: float
    newton_iterations: int
    lin: Any = None


def _augment(J, row: np.ndarray):
    """Stack the arclength row below ``J`` (sparse-aware)."""
    if sp.issparse(J):
        return sp.vstack([J, sp.csr_matrix(row[None, :])], format="csc")
    return np.vstack([J, row[None, :]])


class _DenseLU:
    """Dense LU with the ``solve`` interface of SuperLU."""

    def __init__(self, A):
        """Factorise ``A``."""
        self.lu = sla.lu_factor(A, check_finite=False)

    def solve(self, b):
        """Solve ``A z = b``."""
        return sla.lu_solve(self.lu, b, check_finite=False)


def factorize_bordered(problem, u, ref, row: np.ndarray, lin=None):
    """LU factors of ``[jacobian(u, ref); row]``.

    Uses ``problem.factorize`` when the problem factorises the bordered matrix
    itself (condensed collocation LU), else ``problem.augmented`` (the problem
    assembles it on a cached sparse pattern), otherwise stacks the row.
    Raises ``np.linalg.LinAlgError`` on a singular matrix.
    """
    if hasattr(problem, "factorize"):
        return problem.factorize(u, ref, row, lin=lin) if lin is not None else problem.factorize(u, ref, row)
    if hasattr(problem, "augmented"):
        A = problem.augmented(u, ref, row)
    else:
        A = _augment(problem.jacobian(u, ref), row)
    try:
        return spla.splu(A, permc_spec=PERMC_SPEC) if sp.issparse(A) else _DenseLU(A)
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise np.linalg.LinAlgError(str(exc)) from exc


def _checked_solve(factor, rhs: np.ndarray) -> np.ndarray:
    """Solve with a factorisation; non-finite results count as singular."""
    z = factor.solve(rhs)
    if not np.all(np.isfinite(z)):
        raise np.linalg.LinAlgError("non-finite solution")
    return z


def solve_bordered(J, row: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``[J; row] z = rhs`` (sparse LU or dense LU)."""
    A = _augment(J, row)
    try:
        f = spla.splu(A, permc_spec=PERMC_SPEC) if sp.issparse(A) else _DenseLU(A)
    except RuntimeError as exc:
        raise np.linalg.LinAlgError(str(exc)) from exc
    return _checked_solve(f, rhs)


class PseudoArclength:
    """Pseudo-arclength continuation driver for a generic problem."""

    def __init__(self, problem, settings: ContinuationSettings):
        """Bind a problem (see module docstring) and its settings."""
        self.problem = problem
        self.settings = settings
        self.w = np.asarray(problem.weights, dtype=float)
        self.stop_reason = ""

    # --- basic operations -------------------------------------------------
    def wdot(self, a: np.ndarray, b: np.ndarray) -> float:
        """Weighted inner product of the arclength metric."""
        return float(np.dot(self.w * a, b))

    def tangent(self, u: np.ndarray, ref, t_prev: np.ndarray, factor=None) -> np.ndarray:
        """Unit tangent (null vector of the Jacobian) oriented along ``t_prev``.

        ``factor`` may be the LU of ``[J; w t_prev]`` from the last Newton
        iteration (Jacobian one tiny step away): it is reused, saving a
        factorisation per continuation step.
        """
        if factor is None:
            factor = factorize_bordered(self.problem, u, ref, self.w * t_prev)
        rhs = np.zeros(self.problem.size)
        rhs[-1] = 1.0
        t = _checked_solve(factor, rhs)
        return t / np.sqrt(self.wdot(t, t))

    def correct(self, u_pred: np.ndarray, base: np.ndarray, tangent: np.ndarray,
                sigma: float, ref, lin=None) -> NewtonResult:
        """Newton on ``F(u)=0, <t, u-base>_w = sigma`` starting at ``u_pred``.

        With ``lin`` (the linearisation at ``base``) the iteration starts as a chord
        method on that Jacobian and switches to Newton if it contracts by less than
        a factor ``chord_contraction`` per step.
        """
        s = self.settings
        wt = self.w * tangent
        u = u_pred.copy()
        chord = None
        if lin is not None:
            try:
                chord = factorize_bordered(self.problem, base, ref, wt, lin=lin)
            except (np.linalg.LinAlgError, ValueError):
                chord = None
        used_chord, size_prev = chord is not None, np.inf
        limit = s.max_newton_iter + (s.fast_chord_iter - s.fast_newton_iter if used_chord else 0)
        for it in range(1, limit + 1):
            F = self.problem.residual(u, ref)
            g = float(wt @ (u - base)) - sigma
            try:
                fac = chord if chord is not None else factorize_bordered(self.problem, u, ref, wt)
                du = _checked_solve(fac, -np.concatenate([F, [g]]))
            except (np.linalg.LinAlgError, ValueError):
                return NewtonResult(u, False, it, np.inf)
            u = u + du
            size = np.max(np.abs(du))
            if not np.isfinite(size) or size > 1e6 * (1.0 + np.max(np.abs(u))):
                return NewtonResult(u, False, it, np.inf)
            if size <= s.newton_tol * (1.0 + np.max(np.abs(u))):
                F = self.problem.residual(u, ref)
                res = float(np.max(np.abs(F)))
                return NewtonResult(u, bool(np.isfinite(res)), it, res, None if chord is not None else fac,
                                    used_chord)
            if chord is not None and size > s.chord_contraction * size_prev:
                chord = None                # slow: continue with Newton
            size_prev = size
        return NewtonResult(u, False, limit, np.inf)

    def make_point(self, u: np.ndarray, t_prev: np.ndarray, s: float,
                   iterations: int = 0, factor=None) -> ArcPoint:
        """Freeze the reference at ``u`` and compute the tangent (and linearisation) there."""
        ref = self.problem.make_reference(u)
        if factor is None:
            factor = factorize_bordered(self.problem, u, ref, self.w * t_prev)
        t = self.tangent(u, ref, t_prev, factor)
        return ArcPoint(u, t, ref, s, iterations, getattr(factor, "linearization", None))

    def point_at(self, start: ArcPoint, sigma: float) -> Optional[ArcPoint]:
        """Point at arclength ``sigma`` from ``start`` along its tangent, or None."""
        res = self.correct(start.u + sigma * start.tangent, start.u,
                           start.tangent, sigma, start.ref, start.lin)
        if not res.converged:
            return None
        try:
            return self.make_point(res.u, start.tangent, start.s + sigma, res.iterations,
                                   res.factor)
        except (np.linalg.LinAlgError, ValueError):
            return None

    # --- the continuation loop ------------------------------------------
    def run(self, start: ArcPoint, h0: Optional[float] = None):
        """Yield successive accepted points after ``start`` (caller stops the loop).

        Step control: halve on Newton failure or when the tangent turns by
        more than ``acos(min_cos_angle)``; grow after fast corrections.
        ``self.stop_reason`` tells why the generator ended by itself.
        """
        s = self.settings
        h = s.h0 if h0 is None else h0
        pt = start
        for _ in range(s.max_steps):
            while True:
                new = self.point_at(pt, h)
                if new is not None:
                    cos = self.wdot(new.tangent, pt.tangent)
                    if cos >= s.min_cos_angle or h <= s.h_min * 1.0001:
                        break
                if h <= s.h_min * 1.0001:
                    self.stop_reason = "step size below h_min"
                    return
                h = max(h * s.shrink, s.h_min)
            self.last_step = h
            yield new
            if new.newton_iterations <= (s.fast_chord_iter if new.lin is not None else s.fast_newton_iter):
                h = min(h * s.grow, s.h_max)
            pt = new
        self.stop_reason = "max_steps reached"


@dataclass
class LocateResult:
    """Root of a test function along an arc."""

    sigma: float
    value: float
    payload: Any
    iterations: int
    converged: bool
    bracket: float = np.nan     # width of the final sign-change bracket


def locate_zero(evaluate: Callable[[float], tuple], a: float, fa: float, b: float,
                fb: float, tol: float, max_iter: int = 40,
                payload_b: Any = None) -> LocateResult:
    """Illinois (modified regula falsi) root of ``evaluate(s) -> (value, payload)``.

    ``fa`` and ``fb`` must have opposite signs.  A failed evaluation
    (payload ``None``, e.g. Newton failing next to a branch point where the
    Jacobian is singular) falls back to bisection; if the failure is within
    ``max(tol, 1e-6 |b - a|)`` of the end point with the smaller test value,
    that end point is returned as the (converged) root.
    """
    width0 = abs(b - a)
    pa, pb = None, payload_b
    ta, tb = fa, fb            # undamped test values of the end points
    best = LocateResult(b, fb, payload_b, 0, False)
    c_old = b

    def closest_end(c_fail, it):
        """End point nearest in test value, converged if the failure pins the root."""
        end = (a, ta, pa) if (abs(ta) < abs(tb) and pa is not None) or pb is None else (b, tb, pb)
        pinned = abs(c_fail - end[0]) <= max(tol, 1e-6 * width0)
        return LocateResult(end[0], end[1], end[2], it, pinned, abs(b - a))

    for it in range(1, max_iter + 1):
        c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (min(a, b) < c < max(a, b)):
            c = 0.5 * (a + b)
        fc, pc = evaluate(c)
        if pc is None:
            res = closest_end(c, it)
            if res.converged:
                return res
            c = 0.5 * (a + b)
            fc, pc = evaluate(c)
            if pc is None:
                return closest_end(c, it)
        best = LocateResult(c, fc, pc, it, False, abs(b - a))
        if fc == 0.0 or abs(c - c_old) < tol or abs(b - a) < tol:
            best.converged = True
            return best
        if np.sign(fc) == np.sign(fb):
            fa *= 0.5          # Illinois: damp the retained end
        else:
            a, fa, pa, ta = b, fb, pb, tb
        b, fb, pb, tb = c, fc, pc, fc
        c_old = c
    return best


def join_directions(parts, ndirs: int):
    """One curve from ``parts = [(direction, states, specials, stop, end), ...]`` continued
    from the same start: the -1 part reversed and put first.  Returns
    ``(states, specials, stops, ends)``; ``branch_index`` of the special points renumbered."""
    states, specials, stops, ends = [], [], [], []
    for d, st, spc, stop, end in parts:
        if ndirs == 2 and d == -1:
            K = len(st)
            states.extend(st[::-1])
            for z in spc:
                z.branch_index = K - 2 - z.branch_index
                specials.append(z)
        else:
            off = len(states) - 1 if states else 0
            states.extend(st[1:] if states else st)
            for z in spc:
                z.branch_index += off
                specials.append(z)
        stops.append(stop)
        ends.append(end)
    specials.sort(key=lambda z: z.branch_index)
    return states, specials, stops, ends
