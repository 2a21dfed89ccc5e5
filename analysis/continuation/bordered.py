"""Bordered collocation operators of the minimally augmented defining systems.

For a located orbit ``u`` of a :class:`~.collocation.CollocationProblem` the
variational operator ``v' - T fx(x(t)) v`` discretised by the same collocation
blocks is bordered by one column ``b`` and one row ``c``::

    [ L  b ] [phi]   [0]          [ L^T  c ] [psi]   [0]
    [ c' 0 ] [ g ] = [1],         [ b'   0 ] [ g ] = [1].

``g`` vanishes exactly where ``L`` is singular, and its derivative with
respect to any unknown z is ``-psi' (dL/dz) phi`` (Govaerts, *Numerical
methods for bifurcations of dynamical equilibria*, SIAM 2000, ch. 3).  Two
operators are used:

* ``fold``: ``L = d(collocation, periodicity, phase)/d(X, T)``, singular at a
  fold of cycles (LPC), where the nontrivial multiplier 1 forms a Jordan
  block with the trivial one;
* ``torus``: ``L_theta`` on complex profiles with ``v(1) = e^{i theta} v(0)``,
  singular where ``e^{i theta}`` is a Floquet multiplier (Neimark-Sacker).

Second derivatives of ``f`` enter the gradients only as directional
differences of ``fx`` (one pair of Jacobian evaluations per direction).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .condensed import CondensedMatrix
from .system import dfdp, jac_x

__all__ = ["BorderedSolution", "fold_operator", "torus_operator", "solve_bordered_pair",
           "directional_jacobian", "operator_gradient", "initial_borders"]


@dataclass
class BorderedSolution:
    """Right/left null vectors (``phi``, ``psi``, bordered parts removed) and ``g``."""

    phi: np.ndarray
    psi: np.ndarray
    g: complex
    psi_border: complex = 0.0


def fold_operator(coll, u, phase_row, b, c) -> CondensedMatrix:
    """The bordered fold operator (size nX + 2; rows: collocation, periodicity, phase, ``c``;
    columns: nodes, T, ``b``), condensed on the interval factors of ``u``."""
    nX, nc, n, N = coll.nX, coll.n_coll, coll.n, coll.N
    fc = coll._states(u)[5]
    zc = np.stack([-fc.reshape(N, -1), b[:nc].reshape(N, -1)], axis=2)
    zbc = np.stack([np.zeros(n), b[nc:nX]], axis=1)
    dX = np.stack([phase_row, c[:nX]])
    dz = np.array([[0.0, b[nX]], [c[nX], 0.0]])
    return CondensedMatrix(coll.factors(u), 1.0, -1.0, zc, zbc, dX, dz)


def torus_operator(coll, u, theta, b=None, c=None) -> CondensedMatrix:
    """The torus operator, boundary rows ``v(1) - e^{i theta} v(0)``: bordered by ``b``, ``c``
    (size nX + 1), or alone (size nX) without borders."""
    nX, nc, n, N = coll.nX, coll.n_coll, coll.n, coll.N
    alpha = -np.exp(1j * theta)
    if b is None:
        return CondensedMatrix(coll.factors(u), alpha, 1.0)
    return CondensedMatrix(coll.factors(u), alpha, 1.0, b[:nc].reshape(N, -1, 1), b[nc:nX].reshape(n, 1),
                           c[None, :nX], np.zeros((1, 1)))


def solve_bordered_pair(op) -> BorderedSolution:
    """Solve a (factorised) bordered operator for ``phi`` and ``psi``."""
    size = op.size
    e = np.zeros(size, dtype=op.dtype)
    e[-1] = 1.0
    z = op.solve(e)
    y = op.solve_T(e)
    return BorderedSolution(z[:-1], y[:-1], z[-1], y[-1])


def initial_borders(make_operator, size: int, dtype=float, seed: int = 0):
    """Borders ``(b, c)`` close to the left/right null vectors: two bordered solves
    started from random borders (the bordered matrix is regular for almost all)."""
    rng = np.random.default_rng(seed)
    b = rng.standard_normal(size).astype(dtype)
    c = rng.standard_normal(size).astype(dtype)
    for _ in range(2):
        sol = solve_bordered_pair(make_operator(b / np.linalg.norm(b), c / np.linalg.norm(c)))
        b, c = np.conj(sol.psi), np.conj(sol.phi)
    return b / np.linalg.norm(b), c / np.linalg.norm(c)


def directional_jacobian(system, xk, P, V, rel: float = 1e-6) -> np.ndarray:
    """``d/de fx(x_k + e V_k)`` at every point: ``xk`` (n, K), ``V`` (n, K) real or complex
    -> (K, n, n); central differences with a step relative to each point."""
    if np.iscomplexobj(V):
        return (directional_jacobian(system, xk, P, V.real, rel)
                + 1j * directional_jacobian(system, xk, P, V.imag, rel))
    nv = np.linalg.norm(V, axis=0)
    e = rel * (1.0 + np.linalg.norm(xk, axis=0)) / np.where(nv > 0, nv, 1.0)
    K = xk.shape[1]
    J = jac_x(system, np.concatenate([xk + e * V, xk - e * V], axis=1), P)
    return (J[:K] - J[K:]) / (2.0 * e)[:, None, None]


def _fx_dp(system, xk, P, i, rel: float = 1e-6):
    """``d fx / d p_i`` at every point (K, n, n), central differences."""
    h = rel * max(1.0, abs(float(P[i])))
    Pp, Pm = P.copy(), P.copy()
    Pp[i] += h
    Pm[i] -= h
    return (jac_x(system, xk, Pp) - jac_x(system, xk, Pm)) / (2.0 * h)


def operator_gradient(coll, u, psi_c, phi_c, phi_T=0.0):
    """Gradient of ``S(u) = sum_c psi_c . (-T fx(x_c) phi_c - f(x_c) phi_T)`` (the part
    of ``psi' L phi`` that depends on ``u``) with respect to ``(X nodes, T, p_free)``.

    ``psi_c``, ``phi_c``: values at the collocation points (N, m, n), real or complex.
    Returns ``(dS/dX (nX,), dS/dT, dS/dp (len(free),))``; ``g_u = -dS/du``.
    """
    X, T, P, xk, dxc, fc = coll._states(u)
    N, m, n = coll.N, coll.m, coll.n
    A = coll.point_jacobians(u).reshape(-1, n, n)
    ps, ph = psi_c.reshape(-1, n), phi_c.reshape(-1, n)
    H = directional_jacobian(coll.system, xk, P, ph.T)
    gx = -T * np.einsum("kab,ka->kb", H, ps)
    if np.any(phi_T != 0.0):
        gx = gx - phi_T * np.einsum("kab,ka->kb", A, ps)
    gX = coll.to_nodes(gx.reshape(N, m, n)).ravel()
    gT = -np.sum(ps * np.einsum("kab,kb->ka", A, ph))
    gp = []
    for i in coll.free:
        Ap = _fx_dp(coll.system, xk, P, i)
        val = -T * np.sum(ps * np.einsum("kab,kb->ka", Ap, ph))
        if np.any(phi_T != 0.0):
            val = val - phi_T * np.sum(ps * dfdp(coll.system, xk, P, i).T)
        gp.append(val)
    return gX, gT, np.array(gp)
