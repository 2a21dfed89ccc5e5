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
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .arclength import PERMC_SPEC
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


def _blocks_coo(coll, blk):
    """COO entries of the collocation blocks."""
    return coll._rows_blk, coll._cols_blk, blk.ravel()


def fold_operator(coll, u, phase_row, b, c):
    """Square CSC matrix of the bordered fold operator (size nX + 2)."""
    nX, nc, n = coll.nX, coll.n_coll, coll.n
    X, T, P, xk, dxc, fc = coll._states(u)
    rb, cb, vb = _blocks_coo(coll, coll.blocks(u))
    M = nX + 2
    rows = np.concatenate([rb, np.arange(nc), coll._rows_per, np.full(nX, nc + n),
                           np.arange(nX + 1), np.full(nX + 1, nX + 1)])
    cols = np.concatenate([cb, np.full(nc, nX), coll._cols_per, np.arange(nX),
                           np.full(nX + 1, nX + 1), np.arange(nX + 1)])
    vals = np.concatenate([vb, -fc.ravel(), coll._per_vals, phase_row, b, c])
    return sp.csc_matrix((vals, (rows, cols)), shape=(M, M))


def torus_operator(coll, u, theta, b, c):
    """Square complex CSC matrix of the bordered torus operator (size nX + 1).

    Boundary rows ``v(1) - e^{i theta} v(0)``."""
    nX, nc, n = coll.nX, coll.n_coll, coll.n
    rb, cb, vb = _blocks_coo(coll, coll.blocks(u))
    M = nX + 1
    e = np.exp(1j * theta)
    rows = np.concatenate([rb, nc + np.arange(n), nc + np.arange(n), np.arange(nX),
                           np.full(nX, nX)])
    cols = np.concatenate([cb, nX - n + np.arange(n), np.arange(n), np.full(nX, nX),
                           np.arange(nX)])
    vals = np.concatenate([vb.astype(complex), np.ones(n), np.full(n, -e), b, c])
    return sp.csc_matrix((vals, (rows, cols)), shape=(M, M))


def solve_bordered_pair(A) -> BorderedSolution:
    """Factorise a bordered operator once and solve for ``phi`` and ``psi``."""
    M = A.shape[0]
    lu = spla.splu(A, permc_spec=PERMC_SPEC)
    e = np.zeros(M, dtype=A.dtype)
    e[-1] = 1.0
    z = lu.solve(e)
    y = lu.solve(e, trans="T")
    if not (np.all(np.isfinite(z)) and np.all(np.isfinite(y))):
        raise np.linalg.LinAlgError("singular bordered operator")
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
