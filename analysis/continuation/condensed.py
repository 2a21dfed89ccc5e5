"""Condensed LU of collocation-structured linear systems (interval-local elimination).

Every matrix the engine factorises on a collocation mesh has the same shape: unknowns are the
profile nodes ``X`` (``N*m + 1`` nodes of ``n`` components) and ``k`` extra unknowns ``z``
(period, parameters, bordering scalars); rows are the collocation rows of each interval (which
touch that interval's ``m + 1`` nodes and ``z``), ``n`` boundary rows
``alpha X_0 + beta X_end + C z`` and ``k`` dense rows.  On interval ``j`` the block of its
interior and right nodes, ``S_j`` (``mn x mn``, a local initial-value problem), is inverted
once per orbit (:class:`IntervalFactors`) and shared by every operator built on that orbit;
eliminating the interior nodes leaves the block-bidiagonal recursion of the mesh nodes, which is
propagated from the first node (forward) or the last (transposed), so only a dense system of
size ``n + k`` is factorised.  Solves with the matrix and its transpose
(left null vectors of bordered operators) cost two small sparse solves and a few batched
products.  The product of the interval transfer matrices is the monodromy matrix.
"""
from __future__ import annotations

import numba
import numpy as np
import scipy.linalg as sla

__all__ = ["IntervalFactors", "CondensedMatrix"]


class IntervalFactors:
    """Inverted local blocks ``S_j`` of the collocation blocks ``blk`` (N, m, n, m+1, n)."""

    def __init__(self, blk: np.ndarray):
        """Invert every interval's interior-and-right-node block."""
        N, m, n = blk.shape[0], blk.shape[1], blk.shape[2]
        self.N, self.m, self.n = N, m, n
        B = blk.reshape(N, m * n, (m + 1) * n)
        self.Sinv = np.linalg.inv(B[:, :, n:])
        self.P = self.Sinv @ B[:, :, :n]            # (N, mn, n): node values per unit left node
        self.ni = (m - 1) * n                        # interior unknowns per interval

    def monodromy(self) -> np.ndarray:
        """Product of the interval transfer matrices ``-P_j`` (right node from left node)."""
        M = np.eye(self.n)
        for Pj in self.P[:, self.ni:, :]:
            M = -Pj @ M
        return M


class _Pattern:
    """Node index arrays for one (N, m) (cached)."""

    cache: dict = {}

    @classmethod
    def get(cls, N, m):
        """The pattern for this mesh shape."""
        if (N, m) not in cls.cache:
            cls.cache[(N, m)] = cls(N, m)
        return cls.cache[(N, m)]

    def __init__(self, N, m):
        """Mesh nodes and interior nodes of every interval."""
        self.mesh_nodes = np.arange(N * m + 1)[::m]
        self.interior = np.arange(N)[:, None] * m + np.arange(1, m)[None, :]     # (N, m-1)


@numba.njit(cache=True)
def _forward(PR, QR, A, B):
    """``A_{j+1} = -PR_j A_j``, ``B_{j+1} = -PR_j B_j - QR_j`` (homogeneous forward recursion)."""
    for j in range(PR.shape[0]):
        A[j + 1] = -(PR[j] @ A[j])
        B[j + 1] = -(PR[j] @ B[j]) - QR[j]


@numba.njit(cache=True)
def _backward(PR, H, tail):
    """``H_{j-1} = tail_j - PR_j^T H_j`` (homogeneous adjoint recursion), ``H_{N-1}`` given."""
    for j in range(PR.shape[0] - 1, 0, -1):
        H[j - 1] = tail[j] - PR[j].T @ H[j]


@numba.njit(cache=True)
def _forward_rhs(PR, r, c):
    """``c_{j+1} = r_j - PR_j c_j``, ``c_0 = 0``."""
    c[0] = 0.0
    for j in range(PR.shape[0]):
        c[j + 1] = r[j] - PR[j] @ c[j]


@numba.njit(cache=True)
def _backward_rhs(PR, cY, h):
    """``h_{j-1} = cY_j - PR_j^T h_j``, ``h_{N-1} = cY_N``."""
    N = PR.shape[0]
    h[N - 1] = cY[N]
    for j in range(N - 1, 0, -1):
        h[j - 1] = cY[j] - PR[j].T @ h[j]


class _Chain:
    """The condensed system of the mesh nodes ``Y_0..Y_N`` and ``z``, solved by propagating
    the recursion ``Y_{j+1} = r_j - PR_j Y_j - QR_j z`` from ``Y_0`` (forward) or the adjoint
    recursion (transposed) and a dense system of size ``n + k`` for ``(Y_0, z)`` (forward) or
    the boundary and dense multipliers (transposed)."""

    def __init__(self, PR, QR, alpha, beta, C, DY, Dz, dtype):
        """Propagate the homogeneous recursions and factorise both small systems."""
        N, n, k = PR.shape[0], PR.shape[1], QR.shape[2]
        self.DY, self.beta = DY, beta
        PR = self.PR = np.ascontiguousarray(PR, dtype)
        QR = self.QR = np.ascontiguousarray(QR, dtype)
        A = np.empty((N + 1, n, n), dtype)
        B = np.empty((N + 1, n, k), dtype)
        A[0], B[0] = np.eye(n), 0.0
        _forward(PR, QR, A, B)
        self.A, self.B = A, B
        K = np.empty((n + k, n + k), dtype)
        K[:n, :n] = alpha * np.eye(n) + beta * A[N]
        K[:n, n:] = beta * B[N] + C
        K[n:, :n] = np.einsum("rjb,jbc->rc", DY, A)
        K[n:, n:] = np.einsum("rjb,jbc->rc", DY, B) + Dz
        self.K = sla.lu_factor(K, check_finite=False)
        H = np.empty((N, n, n + k), dtype)          # y_rec_j = h_j - H_j w, w = (y_bc, y_dense)
        H[N - 1] = np.concatenate([beta * np.eye(n), DY[:, N, :].T], axis=1)
        tail = np.zeros((N + 1, n, n + k), dtype)
        tail[:, :, n:] = DY.transpose(1, 2, 0)
        _backward(PR, H, tail)
        self.H = H
        KT = np.empty((n + k, n + k), dtype)
        KT[:n] = np.concatenate([alpha * np.eye(n), DY[:, 0, :].T], axis=1) - PR[0].T @ H[0]
        KT[n:] = np.concatenate([C.T, Dz.T], axis=1) - np.einsum("jbc,jbw->cw", QR, H)
        self.KT = sla.lu_factor(KT, check_finite=False)

    def solve(self, r, rbc, rd):
        """``(Y (N+1, n), z)`` for recursion right-hand sides ``r`` (N, n), ``rbc``, ``rd``."""
        PR, N, n = self.PR, self.PR.shape[0], self.PR.shape[1]
        c = np.empty((N + 1, n), PR.dtype)
        _forward_rhs(PR, np.ascontiguousarray(r, PR.dtype), c)
        rhs = np.concatenate([rbc - self.beta * c[N], rd - np.einsum("rjb,jb->r", self.DY, c)])
        w = sla.lu_solve(self.K, rhs, check_finite=False)
        Y = np.einsum("jab,b->ja", self.A, w[:n]) + np.einsum("jac,c->ja", self.B, w[n:]) + c
        return Y, w[n:]

    def solve_T(self, cY, cz):
        """``(y_rec (N, n), y_bc, y_dense)`` with the transposed condensed matrix."""
        PR, N, n = self.PR, self.PR.shape[0], self.PR.shape[1]
        h = np.empty((N, n), PR.dtype)
        _backward_rhs(PR, np.ascontiguousarray(cY, PR.dtype), h)
        rhs = np.concatenate([cY[0] - PR[0].T @ h[0], cz - np.einsum("jbc,jb->c", self.QR, h)])
        w = sla.lu_solve(self.KT, rhs, check_finite=False)
        return h - np.einsum("jaw,w->ja", self.H, w), w[:n], w[n:]


class CondensedMatrix:
    """LU of one collocation-structured square matrix (see module docstring).

    ``zc``: (N, m*n, k) extra-column entries in the collocation rows; ``alpha``, ``beta``:
    coefficients of ``X_0`` and ``X_end`` in the boundary rows, ``zbc`` (n, k) their extra
    columns; ``dX`` (k, nX) and ``dz`` (k, k): the dense rows.  Complex entries allowed.
    """

    def __init__(self, fac: IntervalFactors, alpha, beta, zc=None, zbc=None, dX=None, dz=None):
        """Condense and factorise."""
        N, m, n, ni = fac.N, fac.m, fac.n, fac.ni
        k = 0 if zc is None else zc.shape[2]
        self.fac, self.k = fac, k
        pat = self.pat = _Pattern.get(N, m)
        P = fac.P
        self.Q = fac.Sinv @ zc if k else np.zeros((N, m * n, 0))
        dtype = np.result_type(P, self.Q, alpha, beta, *(a for a in (zbc, dX, dz) if a is not None))
        self.dtype, self.size = dtype, (N * m + 1) * n + k
        if k:
            dXn = dX.reshape(k, N * m + 1, n)
            self.WI = dXn[:, pat.interior, :].reshape(k, N, ni)              # interior weights
            DY = dXn[:, pat.mesh_nodes, :].astype(dtype)
            DY[:, :N, :] -= np.einsum("rjp,jpb->rjb", self.WI, P[:, :ni, :])
            Dz = dz - np.einsum("rjp,jpc->rc", self.WI, self.Q[:, :ni, :])
        else:
            DY, Dz, zbc = np.zeros((0, N + 1, n)), np.zeros((0, 0)), np.zeros((n, 0))
        self.chain = _Chain(P[:, ni:, :], self.Q[:, ni:, :], alpha, beta, zbc, DY, Dz, dtype)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``z`` with ``M z = b``; ``b`` = [collocation rows, boundary rows, dense rows]."""
        fac, pat, k = self.fac, self.pat, self.k
        N, m, n, ni = fac.N, fac.m, fac.n, fac.ni
        nc = N * m * n
        t = np.einsum("jpq,jq->jp", fac.Sinv, b[:nc].reshape(N, m * n))
        rd = b[nc + n:] - np.einsum("rjp,jp->r", self.WI, t[:, :ni]) if k else b[nc + n:]
        Y, z = self.chain.solve(t[:, ni:], b[nc:nc + n], rd)
        interior = t[:, :ni] - np.einsum("jpb,jb->jp", fac.P[:, :ni, :], Y[:-1])
        if k:
            interior = interior - self.Q[:, :ni, :] @ z
        X = np.empty((N * m + 1, n), dtype=Y.dtype)
        X[pat.mesh_nodes] = Y
        X[pat.interior] = interior.reshape(N, m - 1, n)
        return self._checked(np.concatenate([X.ravel(), z]))

    def solve_T(self, c: np.ndarray) -> np.ndarray:
        """``y`` with ``M^T y = c``; ``c`` = [nodes, extra unknowns], ``y`` = [collocation rows,
        boundary rows, dense rows]."""
        fac, pat, k = self.fac, self.pat, self.k
        N, m, n, ni = fac.N, fac.m, fac.n, fac.ni
        nX = (N * m + 1) * n
        cX = c[:nX].reshape(N * m + 1, n)
        cI = cX[pat.interior].reshape(N, ni)
        cY = cX[pat.mesh_nodes].astype(np.result_type(self.chain.PR, c))
        cY[:N] -= np.einsum("jpb,jp->jb", fac.P[:, :ni, :], cI)
        cz = c[nX:] - np.einsum("jpc,jp->c", self.Q[:, :ni, :], cI) if k else c[nX:]
        yrec, ybc, yd = self.chain.solve_T(cY, cz)
        yci = cI - np.einsum("r,rjp->jp", yd, self.WI) if k else cI
        local = np.concatenate([yci, yrec], axis=1)                                # (N, mn)
        ycoll = np.einsum("jqp,jq->jp", fac.Sinv, local)
        return self._checked(np.concatenate([ycoll.ravel(), ybc, yd]))

    @staticmethod
    def _checked(z):
        if not np.all(np.isfinite(z)):
            raise np.linalg.LinAlgError("non-finite solution")
        return z
