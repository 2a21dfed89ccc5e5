"""Normal-form coefficients of codim-2 points on Hopf curves (double Hopf, Bogdanov-Takens).

Formulas of Kuznetsov, *Elements of Applied Bifurcation Theory* (3rd ed., 2004,
sections 8.4, 8.6 and 10.2), with ``<p, q> = conj(p) . q`` and multilinear forms
``B``, ``C`` from differences of ``fx`` (:mod:`.multilinear`):

* HH (eigenvalues ``+-i w1``, ``+-i w2``; ``q_k`` with ``<q_k, q_k> = 1``,
  ``<p_k, q_k> = 1``): the complex normal form
  ``z1' = i w1 z1 + g2100 z1|z1|^2 + g1011 z1|z2|^2``,
  ``z2' = i w2 z2 + g1110 z2|z1|^2 + g0021 z2|z2|^2`` and its amplitude form
  ``r1' = r1 (mu1 + p11 r1^2 + p12 r2^2)``, ``r2' = r2 (mu2 + p21 r1^2 + p22 r2^2)``
  with ``p11 = Re g2100`` ... and ``theta = p12 / p22``, ``delta = p21 / p11``.
* BT (double zero eigenvalue with a Jordan block; ``A q0 = 0``, ``A q1 = q0``,
  ``A^T p1 = 0``, ``A^T p0 = p1``, ``p0.q0 = p1.q1 = 1``, ``p0.q1 = p1.q0 = 0``):
  ``w0' = w1``, ``w1' = a w0^2 + b w0 w1 + ...`` with ``a = p1.B(q0, q0)/2``,
  ``b = p0.B(q0, q0) + p1.B(q0, q1)`` with ``|q0| = 1``; ``q0 -> -q0`` flips both
  signs, so they are reported with ``a >= 0`` (``sign(a b)`` is the invariant).
"""
from __future__ import annotations

import numpy as np

from .hopf import critical_eigenvector
from .multilinear import bilinear, trilinear
from .system import jac_x

__all__ = ["double_hopf_coefficients", "bogdanov_takens_coefficients"]


def double_hopf_coefficients(system, x, parameters, omega1: float, omega2: float) -> dict:
    """Cubic normal-form coefficients at a double-Hopf point (see module docstring)."""
    x = np.asarray(x, float)
    p = np.asarray(parameters, float)
    A = jac_x(system, x, p)
    n = len(x)
    I = np.eye(n)
    w1, w2 = abs(float(omega1)), abs(float(omega2))
    q1, p1, _ = critical_eigenvector(A, w1)
    q2, p2, _ = critical_eigenvector(A, w2)

    def B(u, v):
        return bilinear(system, x, p, u, v)

    def C(u, v, w):
        return trilinear(system, x, p, u, v, w)

    c1, c2 = np.conj(q1), np.conj(q2)
    h2000 = np.linalg.solve(2j * w1 * I - A, B(q1, q1))
    h1100 = -np.linalg.solve(A, B(q1, c1))
    h1010 = np.linalg.solve(1j * (w1 + w2) * I - A, B(q1, q2))
    h1001 = np.linalg.solve(1j * (w1 - w2) * I - A, B(q1, c2))
    h0020 = np.linalg.solve(2j * w2 * I - A, B(q2, q2))
    h0011 = -np.linalg.solve(A, B(q2, c2))
    g2100 = 0.5 * np.vdot(p1, C(q1, q1, c1) + B(h2000, c1) + 2.0 * B(h1100, q1))
    g1011 = np.vdot(p1, C(q1, q2, c2) + B(h1010, c2) + B(h1001, q2) + B(h0011, q1))
    g1110 = np.vdot(p2, C(q1, c1, q2) + B(h1100, q2) + B(h1010, c1) + B(np.conj(h1001), q1))
    g0021 = 0.5 * np.vdot(p2, C(q2, q2, c2) + B(h0020, c2) + 2.0 * B(h0011, q2))
    p11, p12, p21, p22 = g2100.real, g1011.real, g1110.real, g0021.real
    return {"g2100": complex(g2100), "g1011": complex(g1011), "g1110": complex(g1110),
            "g0021": complex(g0021), "p11": float(p11), "p12": float(p12), "p21": float(p21),
            "p22": float(p22), "theta": float(p12 / p22) if p22 != 0 else np.nan,
            "delta": float(p21 / p11) if p11 != 0 else np.nan}


def bogdanov_takens_coefficients(system, x, parameters) -> dict:
    """Quadratic normal-form coefficients ``a``, ``b`` at a Bogdanov-Takens point."""
    x = np.asarray(x, float)
    p = np.asarray(parameters, float)
    A = jac_x(system, x, p)
    n = len(x)
    U, _, Vt = np.linalg.svd(A)
    q0, p1 = Vt[-1], U[:, -1]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n], M[n, :n] = A, p1, q0
    q1 = np.linalg.solve(M, np.append(q0, 0.0))[:n]
    M[:n, :n], M[:n, n], M[n, :n] = A.T, q0, p1
    p0 = np.linalg.solve(M, np.append(p1, 0.0))[:n]
    s = float(p0 @ q0)
    p0, p1 = p0 / s, p1 / s
    q1 = q1 - (p0 @ q1) * q0
    B00 = bilinear(system, x, p, q0, q0)
    a = 0.5 * float(p1 @ B00)
    b = float(p0 @ B00 + p1 @ bilinear(system, x, p, q0, q1))
    sign = -1.0 if a < 0 else 1.0          # q0 -> -q0 flips both: report a >= 0
    return {"a": sign * a, "b": sign * b}
