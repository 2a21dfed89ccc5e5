"""Minimally augmented defining systems of fold (LPC) and Neimark-Sacker (NS) cycles.

A curve of LPC or NS points in two parameters ``(p1, p2)`` is continued by
pseudo-arclength on the collocation equations of the orbit (with free period
and both parameters) plus scalar conditions from a bordered variational
operator (:mod:`.bordered`), as MATCONT does:

* LPC: ``g(u) = 0`` where ``g`` borders ``d(collocation, periodicity,
  phase)/d(X, T)``: unknowns ``(X, T, p1, p2)``;
* NS: ``Re G = Im G = 0`` where ``G`` borders the operator with the boundary
  condition ``v(1) = e^{i theta} v(0)``: unknowns ``(X, T, p1, p2, theta)``,
  so ``e^{i theta}`` is a Floquet multiplier of the discretised orbit at
  every point of the curve.

Both are regular along the curve, through turning points in either
parameter.  The borders are the null vectors of the last accepted point.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .bordered import (fold_operator, initial_borders, operator_gradient, solve_bordered_pair,
                       torus_operator)
from .collocation import CollocationProblem
from .condensed import CondensedMatrix

__all__ = ["FoldCurveProblem", "TorusCurveProblem", "CurveReference"]


@dataclass
class CurveReference:
    """Data frozen at an accepted point: phase reference and the two borders."""

    phase: np.ndarray
    b: np.ndarray
    c: np.ndarray


class _CycleCurveProblem:
    """Shared parts: collocation rows, cached bordered solutions, references."""

    extra = 0            # unknowns beyond (X, T, p1, p2)
    dtype = float

    def __init__(self, system, parameters, free, mesh, ncol: int = 4, scales=None,
                 extra_weight: float = 1.0):
        """Collocation problem with the two parameters ``free = (i1, i2)`` free."""
        self.coll = CollocationProblem(system, parameters, free[0], mesh, ncol, scales,
                                       extra_free=tuple(free[1:]))
        self.size = self.coll.size + self.extra
        self.weights = np.concatenate([self.coll.weights, np.full(self.extra, extra_weight)])
        self.borders = None
        self._sol = (None, None, None)

    def unpack(self, u):
        """``(X, T, p_full)``."""
        X, T = self.coll.unpack(u)[:2]
        return X, T, self.coll.parameters_of(u)

    # --- to be provided by the subclasses ----------------------------------------
    def operator(self, u, phase, b, c):
        """Bordered operator at ``u``."""
        raise NotImplementedError

    def _conditions(self, sol) -> np.ndarray:
        raise NotImplementedError

    def _condition_rows(self, u, ref, sol) -> np.ndarray:
        raise NotImplementedError

    # --- problem protocol ------------------------------------------------------------
    def solution(self, u, ref):
        """Bordered null vectors at ``u`` with the borders of ``ref`` (cached)."""
        if self._sol[0] is u and self._sol[1] is ref:
            return self._sol[2]
        sol = solve_bordered_pair(self.operator(u, ref.phase, ref.b, ref.c))
        self._sol = (u, ref, sol)
        return sol

    def residual(self, u, ref):
        """Collocation, periodicity, phase and the defining conditions."""
        return np.concatenate([self.coll.residual(u, ref.phase),
                               self._conditions(self.solution(u, ref))])

    def jacobian(self, u, ref):
        """Sparse Jacobian ``(size - 1, size)`` (for checks; the driver uses :meth:`factorize`)."""
        c = self.coll
        top = sp.csr_matrix((c._jac_data(u, ref.phase), (c._rows, c._cols)),
                            shape=(c.nX + 1, self.size))
        rows = self._condition_rows(u, ref, self.solution(u, ref))
        return sp.vstack([top, sp.csr_matrix(rows)], format="csr")

    def factorize(self, u, ref, row) -> CondensedMatrix:
        """Condensed LU of ``[jacobian(u, ref); row]``: collocation, periodicity, phase, the
        defining conditions and ``row``."""
        c = self.coll
        cond = self._condition_rows(u, ref, self.solution(u, ref))
        zc = c.z_columns(u)
        if self.extra:
            zc = np.concatenate([zc, np.zeros(zc.shape[:2] + (self.extra,))], axis=2)
        k = zc.shape[2]
        dX = np.vstack([ref.phase[None, :], cond[:, :c.nX], row[None, :c.nX]])
        dz = np.vstack([np.zeros((1, k)), cond[:, c.nX:], row[None, c.nX:]])
        return CondensedMatrix(c.factors(u), 1.0, -1.0, zc, np.zeros((c.n, k)), dX, dz)

    def make_reference(self, u) -> CurveReference:
        """Phase reference at ``u`` and borders from the null vectors at ``u``."""
        phase = self.coll.phase_row(self.coll.unpack(u)[0])
        if self.borders is None:
            b, c = initial_borders(lambda b, c: self.operator(u, phase, b, c),
                                   self._border_size(), self.dtype)
        else:
            sol = solve_bordered_pair(self.operator(u, phase, *self.borders))
            b, c = np.conj(sol.psi), np.conj(sol.phi)
            b, c = b / np.linalg.norm(b), c / np.linalg.norm(c)
        self.borders = (b, c)
        return CurveReference(phase, b, c)

    def _border_size(self) -> int:
        raise NotImplementedError

    def _gradient_row(self, u, sol, phi_T=0.0):
        """``-psi' L_z phi`` over ``(X, T, p1, p2)`` (complex for the torus operator)."""
        c = self.coll
        psi_c = sol.psi[:c.n_coll].reshape(c.N, c.m, c.n)
        phi_c = c.at_points(sol.phi[:c.nX].reshape(-1, c.n))
        gX, gT, gp = operator_gradient(c, u, psi_c, phi_c, phi_T)
        return -np.concatenate([gX, [gT], gp])


class FoldCurveProblem(_CycleCurveProblem):
    """Fold of cycles: unknowns ``(X, T, p1, p2)``, one condition ``g = 0``."""

    extra = 0

    def operator(self, u, phase, b, c):
        """Bordered ``d(collocation, periodicity, phase)/d(X, T)``."""
        return fold_operator(self.coll, u, phase, b, c)

    def _border_size(self) -> int:
        return self.coll.nX + 1

    def _conditions(self, sol):
        return np.array([sol.g.real])

    def _condition_rows(self, u, ref, sol):
        return self._gradient_row(u, sol, sol.phi[self.coll.nX])[None, :]

    def null_vectors(self, u, ref):
        """``(phi_X (nodes, n), phi_T, psi_coll (N, m, n))`` at ``u``."""
        c = self.coll
        sol = self.solution(u, ref)
        return (sol.phi[:c.nX].reshape(-1, c.n), float(sol.phi[c.nX]),
                sol.psi[:c.n_coll].reshape(c.N, c.m, c.n))


class TorusCurveProblem(_CycleCurveProblem):
    """Neimark-Sacker: unknowns ``(X, T, p1, p2, theta)``, conditions ``Re G = Im G = 0``."""

    extra = 1
    dtype = complex

    def operator(self, u, phase, b, c):
        """Bordered complex operator with ``v(1) = e^{i theta} v(0)``."""
        return torus_operator(self.coll, u, float(u[-1]), b, c)

    def _border_size(self) -> int:
        return self.coll.nX

    def _conditions(self, sol):
        return np.array([sol.g.real, sol.g.imag])

    def _condition_rows(self, u, ref, sol):
        c = self.coll
        g = self._gradient_row(u, sol)
        n = c.n
        dtheta = 1j * np.exp(1j * u[-1]) * np.dot(sol.psi[c.n_coll:c.n_coll + n], sol.phi[:n])
        row = np.concatenate([g, [dtheta]])
        return np.stack([row.real, row.imag])

    def eigenfunction(self, u, ref):
        """``(v (nodes, n) complex, psi_coll (N, m, n))``: ``v(1) = e^{i theta} v(0)``."""
        c = self.coll
        sol = self.solution(u, ref)
        return sol.phi[:c.nX].reshape(-1, c.n), sol.psi[:c.n_coll].reshape(c.N, c.m, c.n)
