"""Orthogonal collocation of periodic orbits (AUTO/MATCONT style).

Scaled time t in [0, 1], mesh of ``N`` intervals, on each interval a
polynomial of degree ``m`` given by its values at ``m + 1`` equally spaced
nodes (end nodes shared between intervals), collocation at the ``m``
Gauss-Legendre points.  Unknowns ``u = [X.ravel(), T, p]`` with ``X`` of
shape ``(N*m + 1, n)``.  Equations: collocation ``x' = T f(x, p)``,
periodicity ``x(0) = x(1)`` and the integral phase condition
``int_0^1 x . x_ref' dt = 0``.  The Jacobian is assembled as scipy.sparse
from dense per-interval blocks, which are reused to condense the monodromy
matrix interval by interval.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numba
import numpy as np
import scipy.sparse as sp

from .condensed import CondensedMatrix, IntervalFactors
from .system import dfdp, jac_x, rhs

__all__ = ["CollocationScheme", "CollocationProblem", "ArclengthScales", "node_times", "evaluate_profile",
           "profile_extrema", "remesh_profile", "adapted_mesh"]

_SCHEMES: dict = {}


@dataclass(frozen=True, eq=False)
class CollocationScheme:
    """Reference-interval data for degree ``m`` collocation.

    ``L[k, i]``/``D[k, i]``: Lagrange basis ``l_i`` and its derivative at
    Gauss point ``zeta[k]``; ``coef`` maps nodal values to monomial
    coefficients in the local variable s in [0, 1]; ``node_weights`` are
    the Newton-Cotes weights of the nodes.
    """

    m: int
    nodes: np.ndarray
    zeta: np.ndarray
    gauss_weights: np.ndarray
    L: np.ndarray
    D: np.ndarray
    coef: np.ndarray
    node_weights: np.ndarray

    @classmethod
    def make(cls, m: int) -> "CollocationScheme":
        """Build (and cache) the scheme of degree ``m`` (1 <= m <= 7)."""
        m = int(m)
        if m in _SCHEMES:
            return _SCHEMES[m]
        if not 1 <= m <= 7:
            raise ValueError("collocation degree must be between 1 and 7")
        nodes = np.linspace(0.0, 1.0, m + 1)
        xg, wg = np.polynomial.legendre.leggauss(m)
        zeta, wg = 0.5 * (xg + 1.0), 0.5 * wg
        V = nodes[:, None] ** np.arange(m + 1)[None, :]
        coef = np.linalg.inv(V)                      # coef[d, i]
        powers = zeta[:, None] ** np.arange(m + 1)[None, :]
        dpowers = np.zeros_like(powers)
        dpowers[:, 1:] = np.arange(1, m + 1) * zeta[:, None] ** np.arange(m)[None, :]
        L = powers @ coef
        D = dpowers @ coef
        nw = coef.T @ (1.0 / np.arange(1, m + 2))
        sch = cls(m, nodes, zeta, wg, L, D, coef, nw)
        _SCHEMES[m] = sch
        return sch

    def basis(self, s: np.ndarray) -> np.ndarray:
        """Lagrange basis values ``(len(s), m+1)`` at local points ``s``."""
        s = np.asarray(s, dtype=float)
        return (s[:, None] ** np.arange(self.m + 1)[None, :]) @ self.coef


@numba.njit(cache=True)
def _assemble_blocks(A, L, D, h, T):
    """``blk[j, k, a, i, b] = D[k, i] / h_j delta_ab - T L[k, i] A[j, k, a, b]``."""
    N, m, n = A.shape[0], A.shape[1], A.shape[2]
    blk = np.empty((N, m, n, m + 1, n))
    for j in range(N):
        for k in range(m):
            for a in range(n):
                for i in range(m + 1):
                    c = -T * L[k, i]
                    for b in range(n):
                        blk[j, k, a, i, b] = c * A[j, k, a, b]
                    blk[j, k, a, i, a] += D[k, i] / h[j]
    return blk


def node_times(mesh: np.ndarray, m: int) -> np.ndarray:
    """Scaled times of the ``N*m + 1`` profile nodes."""
    h = np.diff(mesh)
    t = (mesh[:-1, None] + h[:, None] * (np.arange(m) / m)[None, :]).ravel()
    return np.append(t, mesh[-1])


def _node_index(N: int, m: int) -> np.ndarray:
    """Global node indices ``(N, m+1)`` of each interval's local nodes."""
    return np.arange(N)[:, None] * m + np.arange(m + 1)[None, :]


def evaluate_profile(scheme: CollocationScheme, mesh: np.ndarray, profile: np.ndarray,
                     t: np.ndarray) -> np.ndarray:
    """Evaluate the piecewise polynomial at scaled times ``t`` -> ``(n, len(t))``."""
    N, m = len(mesh) - 1, scheme.m
    j = np.clip(np.searchsorted(mesh, t, side="right") - 1, 0, N - 1)
    s = (t - mesh[j]) / (mesh[j + 1] - mesh[j])
    Xb = profile[_node_index(N, m)]                 # (N, m+1, n)
    return np.einsum("ti,tin->nt", scheme.basis(s), Xb[j])


def _refine_extremum(c: np.ndarray, s: np.ndarray, sign: float, iters: int = 12) -> np.ndarray:
    """Newton on p'(s) = 0 for polynomials with monomial coefficients ``c`` (K, m+1)."""
    d = np.arange(c.shape[1])
    for _ in range(iters):
        p1 = np.sum(c[:, 1:] * d[1:] * s[:, None] ** (d[1:] - 1), axis=1)
        p2 = np.sum(c[:, 2:] * d[2:] * (d[2:] - 1) * s[:, None] ** (d[2:] - 2), axis=1)
        ok = sign * p2 < 0                            # only move towards a true extremum
        step = np.where(ok, p1 / np.where(ok, p2, 1.0), 0.0)
        s = np.clip(s - step, 0.0, 1.0)
    return np.sum(c * s[:, None] ** d, axis=1)


def profile_extrema(scheme: CollocationScheme, mesh: np.ndarray, profile: np.ndarray,
                    points_per_interval: int | None = None):
    """``(x_min, x_max)`` per component, from the interpolating polynomials.

    A fine grid locates the extremal interval; Newton on the derivative of
    that interval's polynomial refines it (exact up to rounding).
    """
    N, m = len(mesh) - 1, scheme.m
    k = points_per_interval or 4 * m + 1
    Xb = profile[_node_index(N, m)]                                  # (N, m+1, n)
    C = np.einsum("di,jin->jnd", scheme.coef, Xb)                    # (N, n, m+1)
    s = np.linspace(0.0, 1.0, k)
    vals = np.einsum("jnd,sd->jns", C, s[:, None] ** np.arange(m + 1)[None, :])
    n = profile.shape[1]
    out = []
    for sign in (-1.0, 1.0):
        v = sign * vals                                              # maximise sign*x
        flat = v.transpose(1, 0, 2).reshape(n, -1)                   # (n, N*k)
        arg = np.argmax(flat, axis=1)
        j, si = np.divmod(arg, k)
        grid = sign * flat[np.arange(n), arg]
        ref = _refine_extremum(C[j, np.arange(n)], s[si], sign)
        best = np.maximum(sign * grid, sign * ref) * sign
        out.append(best)
    return out[0], out[1]


def remesh_profile(scheme: CollocationScheme, mesh: np.ndarray, profile: np.ndarray,
                   new_mesh: np.ndarray) -> np.ndarray:
    """Interpolate a profile onto the nodes of ``new_mesh``."""
    t = node_times(new_mesh, scheme.m)
    return evaluate_profile(scheme, mesh, profile, t).T


def adapted_mesh(scheme: CollocationScheme, mesh: np.ndarray, profile: np.ndarray) -> np.ndarray:
    """Mesh of the same size equidistributing the collocation error estimate.

    The error on interval j behaves like h_j^(m+1) |x^(m+1)|; the (m+1)-th
    derivative is estimated from jumps of the m-th derivative (constant on
    each interval), as in AUTO, and ``|x^(m+1)|^(1/(m+1))`` is equidistributed.
    """
    N, m = len(mesh) - 1, scheme.m
    h = np.diff(mesh)
    Xb = profile[_node_index(N, m)]
    lead = np.einsum("i,jin->jn", scheme.coef[m], Xb)                # coefficient of s^m
    dm = lead * factorial(m) / h[:, None] ** m                      # m-th derivative
    nxt = np.roll(dm, -1, axis=0)
    mid = 0.5 * (h + np.roll(h, -1))
    jump = np.linalg.norm(nxt - dm, axis=1) / mid                    # at right ends
    d = 0.5 * (jump + np.roll(jump, 1))                              # periodic average
    phi = d ** (1.0 / (m + 1)) + 1e-12
    phi = np.maximum(phi, 0.05 * phi.max())                          # avoid empty regions
    cum = np.concatenate([[0.0], np.cumsum(phi * h)])
    cum /= cum[-1]
    new = np.interp(np.linspace(0.0, 1.0, N + 1), cum, mesh)
    new[0], new[-1] = 0.0, 1.0
    return new


@dataclass(frozen=True)
class ArclengthScales:
    """Scales of the arclength metric for orbits: ``sum_i (dp_i/parameter_i)^2 +
    (dT/period)^2 + int |dx/state|^2 dt`` (``parameter``: scalar or one per free
    parameter; ``state``: scalar or per component)."""

    parameter: object = 1.0
    period: float = 1.0
    state: object = None

    def state_weights(self, n: int) -> np.ndarray:
        """Per-component weights ``1/state_scale^2``."""
        if self.state is None:
            return np.ones(n)
        return 1.0 / np.broadcast_to(np.asarray(self.state, dtype=float), (n,)) ** 2

    def parameter_weights(self, k: int) -> np.ndarray:
        """Weights ``1/parameter_scale^2`` of ``k`` free parameters."""
        return 1.0 / np.broadcast_to(np.asarray(self.parameter, dtype=float), (k,)) ** 2

    def to_dict(self) -> dict:
        """Plain dict."""
        st = None if self.state is None else np.atleast_1d(self.state).tolist()
        par = self.parameter if np.ndim(self.parameter) == 0 else list(np.ravel(self.parameter))
        return {"parameter": par, "period": self.period, "state": st}


class CollocationProblem:
    """Collocation equations of a periodic orbit with free period and parameter(s).

    Unknowns ``u = [X.ravel(), T, p_free...]`` with ``free = (index, *extra_free)``
    (one free parameter for a branch of orbits, two for a curve of cycle
    bifurcations); ``residual``/``jacobian`` follow the generic problem protocol
    of :mod:`.arclength`.  The arclength metric is the (scaled) L2 norm of the
    profile over the period plus the scaled period and parameter changes, see
    :class:`ArclengthScales`.
    """

    def __init__(self, system, parameters, index: int, mesh, ncol: int = 4,
                 scales: ArclengthScales | None = None, extra_free=()):
        """Precompute weights and the sparsity pattern for this mesh."""
        self.system = system
        self.p = np.array(parameters, dtype=float)
        self.index = int(index)
        self.free = [self.index] + [int(i) for i in extra_free]
        self.mesh = np.array(mesh, dtype=float)
        self.scheme = CollocationScheme.make(ncol)
        self.N, self.m, self.n = len(self.mesh) - 1, self.scheme.m, int(system.n)
        self.h = np.diff(self.mesh)
        N, m, n = self.N, self.m, self.n
        nf = len(self.free)
        self.nX = (N * m + 1) * n
        self.size = self.nX + 1 + nf
        self.node_idx = _node_index(N, m)
        nw = np.zeros(N * m + 1)
        np.add.at(nw, self.node_idx, self.h[:, None] * self.scheme.node_weights[None, :])
        self.node_weights = nw
        self.scales = scales if scales is not None else ArclengthScales()
        sw = self.scales.state_weights(n)
        self.weights = np.concatenate([np.outer(nw, sw).ravel(), [1.0 / self.scales.period ** 2],
                                       self.scales.parameter_weights(nf)])
        # sparsity pattern of the per-interval blocks: (N, m, n, m+1, n)
        j = np.arange(N)[:, None, None, None, None]
        k = np.arange(m)[None, :, None, None, None]
        a = np.arange(n)[None, None, :, None, None]
        i = np.arange(m + 1)[None, None, None, :, None]
        b = np.arange(n)[None, None, None, None, :]
        shape = (N, m, n, m + 1, n)
        self._rows_blk = np.broadcast_to((j * m + k) * n + a, shape).ravel()
        self._cols_blk = np.broadcast_to((j * m + i) * n + b, shape).ravel()
        nc = N * m * n
        self.n_coll = nc
        rows_per = np.concatenate([nc + np.arange(n)] * 2)
        cols_per = np.concatenate([np.arange(n), N * m * n + np.arange(n)])
        self._rows_per, self._cols_per = rows_per, cols_per
        self._rows = np.concatenate([self._rows_blk] + [np.arange(nc)] * (1 + nf)
                                    + [rows_per, np.full(self.nX, nc + n)])
        self._cols = np.concatenate([self._cols_blk]
                                    + [np.full(nc, self.nX + c) for c in range(1 + nf)]
                                    + [cols_per, np.arange(self.nX)])
        self._per_vals = np.concatenate([np.ones(n), -np.ones(n)])
        self._eye = np.eye(n)
        self._cache = (None, None)
        self._bcache = (None, None)
        self._pattern = None

    # --- packing ---------------------------------------------------------
    def unpack(self, u: np.ndarray):
        """``(X, T, p_value)`` from the unknown vector (``p_value``: the first free parameter)."""
        return u[: self.nX].reshape(-1, self.n), u[self.nX], u[self.nX + 1]

    def pack(self, X: np.ndarray, T: float, pv) -> np.ndarray:
        """Unknown vector from profile, period and the free parameter value(s)."""
        return np.concatenate([np.ravel(X), [T], np.atleast_1d(np.asarray(pv, dtype=float))])

    def parameters(self, pv) -> np.ndarray:
        """Full parameter vector with the free parameter(s) set to ``pv``."""
        p = self.p.copy()
        p[self.free[:np.size(pv)]] = pv
        return p

    def parameters_of(self, u: np.ndarray) -> np.ndarray:
        """Full parameter vector at the unknown vector ``u``."""
        p = self.p.copy()
        p[self.free] = u[self.nX + 1: self.nX + 1 + len(self.free)]
        return p

    def node_times(self) -> np.ndarray:
        """Scaled times of the profile nodes."""
        return node_times(self.mesh, self.m)

    # --- evaluation --------------------------------------------------------
    def _states(self, u):
        """Collocation-point states (N, m, n), derivatives, f values (cached by identity)."""
        if self._cache[0] is u:
            return self._cache[1]
        X, T = self.unpack(u)[:2]
        Xb = X[self.node_idx]
        xc = np.einsum("ki,jin->jkn", self.scheme.L, Xb)
        dxc = np.einsum("ki,jin->jkn", self.scheme.D, Xb) / self.h[:, None, None]
        P = self.parameters_of(u)
        xk = xc.reshape(-1, self.n).T
        fc = rhs(self.system, xk, P).T.reshape(self.N, self.m, self.n)
        out = (X, T, P, xk, dxc, fc)
        self._cache = (u, out)
        return out

    def residual(self, u: np.ndarray, ref) -> np.ndarray:
        """Collocation, periodicity and phase residuals (length size-1)."""
        X, T, P, xk, dxc, fc = self._states(u)
        R = (dxc - T * fc).ravel()
        return np.concatenate([R, X[0] - X[-1], [ref @ u[: self.nX]]])

    def blocks(self, u: np.ndarray) -> np.ndarray:
        """Dense collocation blocks dR/dX per interval, shape (N, m, n, m+1, n)."""
        if self._bcache[0] is u:
            return self._bcache[1]
        X, T, P, xk, dxc, fc = self._states(u)
        A = jac_x(self.system, xk, P).reshape(self.N, self.m, self.n, self.n)
        blk = _assemble_blocks(A, self.scheme.L, self.scheme.D, self.h, float(T))
        self._bcache = (u, blk, A)
        return blk

    def point_jacobians(self, u: np.ndarray) -> np.ndarray:
        """``fx`` at the collocation points, shape (N, m, n, n) (cached with the blocks)."""
        self.blocks(u)
        return self._bcache[2]

    def at_points(self, V: np.ndarray) -> np.ndarray:
        """Values (N, m, n) at the collocation points of a nodal profile ``V`` (nodes, n)."""
        return np.einsum("ki,jin->jkn", self.scheme.L, V[self.node_idx])

    def to_nodes(self, G: np.ndarray) -> np.ndarray:
        """Transpose of :meth:`at_points`: point values (N, m, n) gathered on the nodes."""
        out = np.zeros((self.N * self.m + 1, self.n), dtype=G.dtype)
        np.add.at(out, self.node_idx, np.einsum("ki,jkn->jin", self.scheme.L, G))
        return out

    def _jac_data(self, u: np.ndarray, ref) -> np.ndarray:
        """Nonzero values of the Jacobian in the order of ``_rows``/``_cols``."""
        X, T, P, xk, dxc, fc = self._states(u)
        blk = self.blocks(u)
        dp = [-T * dfdp(self.system, xk, P, i).T.ravel() for i in self.free]
        return np.concatenate([blk.ravel(), -fc.ravel()] + dp + [self._per_vals, ref])

    def jacobian(self, u: np.ndarray, ref):
        """Sparse Jacobian ``(size-1, size)`` of :meth:`residual`."""
        return sp.csr_matrix((self._jac_data(u, ref), (self._rows, self._cols)),
                             shape=(self.nX + 1, self.size))

    def augmented(self, u: np.ndarray, ref, row: np.ndarray):
        """Square CSC matrix ``[jacobian; row]`` assembled on a cached pattern.

        The COO -> CSC permutation is computed once per mesh, so each Newton
        step only gathers the new values (no sparse-format conversions).
        One free parameter only (the matrix is square then).
        """
        if len(self.free) != 1:
            raise ValueError("augmented() needs exactly one free parameter")
        if self._pattern is None:
            M = self.size
            rows = np.concatenate([self._rows, np.full(M, M - 1)])
            cols = np.concatenate([self._cols, np.arange(M)])
            tag = sp.csc_matrix((np.arange(1, len(rows) + 1, dtype=float), (rows, cols)),
                                shape=(M, M))
            self._pattern = (tag.data.astype(np.int64) - 1, tag.indices.copy(),
                             tag.indptr.copy())
        perm, indices, indptr = self._pattern
        data = np.concatenate([self._jac_data(u, ref), row])[perm]
        return sp.csc_matrix((data, indices, indptr), shape=(self.size, self.size))

    def phase_row(self, X: np.ndarray) -> np.ndarray:
        """Row c with ``c . X.ravel() = int_0^1 x . x_ref' dt`` for reference profile ``X``."""
        sch = self.scheme
        Xb = X[self.node_idx]
        dref = np.einsum("ki,jin->jkn", sch.D, Xb)       # h_j cancels with the quadrature
        contrib = np.einsum("k,ki,jkn->jin", sch.gauss_weights, sch.L, dref)
        c = np.zeros((self.N * self.m + 1, self.n))
        np.add.at(c, self.node_idx, contrib)
        return c.ravel()

    def make_reference(self, u: np.ndarray) -> np.ndarray:
        """Phase reference frozen at an accepted orbit ``u``."""
        return self.phase_row(self.unpack(u)[0])

    def factors(self, u: np.ndarray) -> IntervalFactors:
        """Inverted interval blocks at ``u`` (cached with the blocks), shared by every operator."""
        self.blocks(u)
        if len(self._bcache) < 4:
            self._bcache = self._bcache + (IntervalFactors(self._bcache[1]),)
        return self._bcache[3]

    def monodromy(self, u: np.ndarray) -> np.ndarray:
        """Monodromy matrix: the product of the interval transfer matrices
        ``x_end = -(S_j^-1 E_j)_end x_0`` (:class:`.condensed.IntervalFactors`)."""
        return self.factors(u).monodromy()

    def z_columns(self, u: np.ndarray) -> np.ndarray:
        """Collocation-row entries (N, m*n, 1 + free) of the period and parameter columns."""
        X, T, P, xk, dxc, fc = self._states(u)
        cols = [-fc.reshape(self.N, -1)]
        cols += [-T * dfdp(self.system, xk, P, i).T.reshape(self.N, -1) for i in self.free]
        return np.stack(cols, axis=2)

    def factorize(self, u: np.ndarray, ref, row: np.ndarray, extra_rows=None, lin=None) -> CondensedMatrix:
        """Condensed LU of ``[jacobian(u, ref); extra_rows; row]`` (one free parameter: square);
        ``lin = (factors, z columns)`` of another point replaces the Jacobian's own (chord)."""
        k = 1 + len(self.free)
        rows = [row] if extra_rows is None else list(extra_rows) + [row]
        dX = np.stack([ref] + [r[:self.nX] for r in rows])
        dz = np.stack([np.zeros(k)] + [r[self.nX:] for r in rows])
        fac, zc = lin if lin is not None else (self.factors(u), self.z_columns(u))
        M = CondensedMatrix(fac, 1.0, -1.0, zc, np.zeros((self.n, k)), dX, dz)
        M.linearization = (fac, zc)
        return M

    def rhs_at_start(self, u: np.ndarray) -> np.ndarray:
        """``f(x(0), p)``: the eigenvector of the trivial multiplier."""
        return rhs(self.system, self.unpack(u)[0][0], self.parameters_of(u))
