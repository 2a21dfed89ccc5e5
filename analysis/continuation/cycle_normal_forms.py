"""Periodic normal-form coefficients of LPC and NS cycles on the collocation mesh.

Periodic normalisation (Kuznetsov, Govaerts, Doedel & Dhooge, SIAM J. Numer.
Anal. 43, 2005), in physical time tau in [0, T] with ``A(tau) = fx(x0(tau))``,
``B``, ``C`` the second and third derivatives of ``f``:

* LPC, ``dtau/dt = 1 - xi + ...``, ``dxi/dt = b xi^2 + ...``:
  ``v' - A v = f(x0)`` periodic (``v`` is the generalised eigenfunction of the
  multiplier 1), ``phi*' = -A^T phi*`` periodic, and
  ``b = int <phi*, B(v, v)/2 + A v> / int <phi*, v>``.  ``int <phi*, v>``
  vanishes at R1 (the Jordan chain grows), ``b`` at a cusp of cycles (CPC).
* NS, ``dtau/dt = 1 + alpha1 |xi|^2``, ``dxi/dt = i omega xi + d xi |xi|^2``
  with ``omega = theta / T``: ``v' - A v + i omega v = 0`` periodic,
  ``int <v, v> = 1``; ``v*' + A^T v* + i omega v* = 0``, ``int <v*, v> = 1``;
  ``h20' - A h20 + 2 i omega h20 = B(v, v)``;
  ``h11' - A h11 = B(v, vb) - alpha1 f(x0)``, ``int <phi*, h11> = 0``;
  ``d = int <v*, C(v,v,vb) + 2 B(h11, v) + B(h20, vb)>/2 - alpha1 int <v*, A v>
  + i omega alpha1``.  ``Re d < 0``: the bifurcating torus is stable on the
  side where the orbit is unstable (supercritical); it changes sign at a
  Chenciner point (CH).

The adjoint functions come from the left null vectors of the bordered
operators (:mod:`.bordered`), whose collocation components are the adjoint
times the Gauss quadrature weights, so ``sum_c psi_c . g(t_c)`` is
``int <phi*, g>`` up to a constant factor that cancels in every ratio above.
"""
from __future__ import annotations

import numpy as np

from .bordered import directional_jacobian, solve_bordered_pair, torus_operator

__all__ = ["fold_coefficient", "torus_coefficient", "trilinear_at_points"]


def _bilinear(coll, xk, P, U, V):
    """``B(U_c, V_c)`` at every collocation point (arrays (K, n))."""
    H = directional_jacobian(coll.system, xk, P, U.T)
    return np.einsum("kab,kb->ka", H, V)


def trilinear_at_points(system, xk, P, U, V, W, rel: float = 1e-4) -> np.ndarray:
    """``C(U_c, V_c, W_c)`` at every point (complex arguments allowed), from mixed
    second differences of ``fx``; arrays (K, n)."""
    out = 0.0
    for cu, Ur in ((1.0, U.real), (1j, np.imag(U))):
        for cv, Vr in ((1.0, V.real), (1j, np.imag(V))):
            if not (np.any(Ur) and np.any(Vr)):
                continue
            out = out + cu * cv * _third_real(system, xk, P, Ur, Vr, W, rel)
    return out if np.ndim(out) else np.zeros_like(W)


def _third_real(system, xk, P, a, b, W, rel):
    """Mixed second difference of fx along real directions ``a``, ``b`` applied to ``W``."""
    from .system import jac_x

    scale = rel * (1.0 + np.linalg.norm(xk, axis=0))
    ea = scale / np.maximum(np.linalg.norm(a, axis=1), 1e-300)
    eb = scale / np.maximum(np.linalg.norm(b, axis=1), 1e-300)
    A, B = (a.T * ea), (b.T * eb)
    K = xk.shape[1]
    J = jac_x(system, np.concatenate([xk + A + B, xk + A - B, xk - A + B, xk - A - B], axis=1), P)
    D = (J[:K] - J[K:2 * K] - J[2 * K:3 * K] + J[3 * K:]) / (4.0 * ea * eb)[:, None, None]
    return np.einsum("kab,kb->ka", D, W)


def fold_coefficient(prob, u, ref) -> dict:
    """Fold normal form at an LPC point from the null vectors of the fold operator.

    With ``w`` the critical eigenfunction (``w' - A w = -kappa f(x0)``, ``int <w, w> = 1``,
    ``kappa = -phi_T / T``) the normal form ``dtau/dt = 1 + kappa xi``, ``dxi/dt = b_w xi^2``
    has ``b_w = (int <phi*, B(w, w)>/2 - kappa int <phi*, A w>) / int <phi*, w>``, smooth
    along the curve; ``b = -b_w / kappa`` is the coefficient in the usual normalisation
    ``v = -w / kappa`` (module docstring), infinite where the period is stationary along
    the critical direction (``kappa = 0``, not a bifurcation).  Returns ``b``, ``b_w``,
    ``kappa``, the numerator of ``b_w`` (zero at CPC) and ``int <phi*, w>`` (zero at R1).
    """
    coll = prob.coll
    X, T, P, xk, dxc, fc = coll._states(u)
    phi_X, phi_T, psi_c = prob.null_vectors(u, ref)
    quad = (coll.h[:, None] * coll.scheme.gauss_weights[None, :]).ravel() * T
    w = coll.at_points(phi_X).reshape(-1, coll.n)
    scale = 1.0 / np.sqrt(np.sum(quad[:, None] * w ** 2))
    w = w * scale
    kappa = -phi_T * scale / T
    A = coll.point_jacobians(u).reshape(-1, coll.n, coll.n)
    ps = psi_c.reshape(-1, coll.n)
    num = float(np.sum(ps * (0.5 * _bilinear(coll, xk, P, w, w)
                             - kappa * np.einsum("kab,kb->ka", A, w))))
    r1 = float(np.sum(ps * w))
    b_w = num / r1 if r1 != 0.0 else np.nan
    return {"b": -b_w / kappa if kappa != 0.0 else np.inf, "b_w": b_w, "kappa": float(kappa),
            "numerator": num, "r1": r1}


def _periodic_adjoint(coll, u):
    """Quadrature-weighted adjoint of the periodic variational operator (left null vector)."""
    nX = coll.nX
    F = coll._states(u)[5].reshape(-1)
    b = np.zeros(nX, complex)
    b[:coll.n_coll] = F
    c = np.zeros(nX, complex)
    c[:nX] = coll.to_nodes(coll._states(u)[5]).ravel()
    sol = solve_bordered_pair(torus_operator(coll, u, 0.0, b / np.linalg.norm(b), c / np.linalg.norm(c)))
    return sol.psi[:coll.n_coll].real.reshape(-1, coll.n)


def _shifted_solve(coll, u, angle, rhs_c):
    """Periodic-type solve of ``v' - T A v = rhs`` with ``v(1) = e^{i angle} v(0)``."""
    nX, nc, n = coll.nX, coll.n_coll, coll.n
    rhs = np.zeros(nX, complex)
    rhs[:nc] = rhs_c.ravel()
    return torus_operator(coll, u, angle).solve(rhs).reshape(-1, n)


def _h11(coll, u, rhs_c, psi0):
    """``h11' - T A h11 + T alpha1 f = rhs`` periodic with ``int <phi*, h11> = 0``: (h11 nodes, alpha1)."""
    nX, nc, n = coll.nX, coll.n_coll, coll.n
    X, T, P, xk, dxc, fc = coll._states(u)
    bcol = np.zeros(nX, complex)
    bcol[:nc] = T * fc.ravel()
    crow = coll.to_nodes(psi0.reshape(coll.N, coll.m, n)).ravel().astype(complex)
    rhs = np.zeros(nX + 1, complex)
    rhs[:nc] = rhs_c.ravel()
    z = torus_operator(coll, u, 0.0, bcol, crow).solve(rhs)
    return z[:nX].reshape(-1, n), z[nX]


def torus_coefficient(prob, u, ref) -> complex:
    """Normal-form coefficient ``d`` of the Neimark-Sacker point at ``u`` (see module docstring)."""
    coll = prob.coll
    X, T, P, xk, dxc, fc = coll._states(u)
    theta = float(u[-1])
    omega = theta / T
    w_nodes, psi_c = prob.eigenfunction(u, ref)
    tc = (coll.mesh[:-1, None] + coll.h[:, None] * coll.scheme.zeta[None, :]).ravel() * T
    rot = np.exp(-1j * omega * tc)[:, None]
    w = coll.at_points(w_nodes).reshape(-1, coll.n)
    v = rot * w
    quad = (coll.h[:, None] * coll.scheme.gauss_weights[None, :]).ravel() * T
    v = v / np.sqrt(np.sum(quad[:, None] * np.abs(v) ** 2))
    ps = psi_c.reshape(-1, coll.n) / rot           # e^{i omega tau} y(tau), weighted

    def pairing(g):
        """int <v*, g> normalised by int <v*, v> = 1."""
        return np.sum(ps * g)

    norm = pairing(v)
    A = coll.point_jacobians(u).reshape(-1, coll.n, coll.n)
    vb = np.conj(v)
    Bvv = _bilinear(coll, xk, P, v, v)
    Bvvb = _bilinear(coll, xk, P, v, vb)
    rot2 = np.exp(2j * omega * tc)[:, None]
    H = _shifted_solve(coll, u, 2.0 * theta, T * rot2 * Bvv)
    h20 = coll.at_points(H).reshape(-1, coll.n) / rot2
    psi0 = _periodic_adjoint(coll, u)
    h11n, alpha1 = _h11(coll, u, T * Bvvb, psi0)
    h11 = coll.at_points(h11n).reshape(-1, coll.n)
    terms = (trilinear_at_points(coll.system, xk, P, v, v, vb) + 2.0 * _bilinear(coll, xk, P, h11, v)
             + _bilinear(coll, xk, P, h20, vb))
    Av = np.einsum("kab,kb->ka", A, v)
    return complex(0.5 * pairing(terms) / norm - alpha1 * pairing(Av) / norm + 1j * omega * alpha1)
