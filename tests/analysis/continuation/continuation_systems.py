"""Test systems with closed-form bifurcation answers, written to the generic
model interface (vectorised f / fx).  Most are generated with sympy."""
from __future__ import annotations

import numpy as np
import sympy as sym

from analysis.continuation import System


def sympy_system(exprs, states, params, name=""):
    """System from sympy expressions, vectorised over columns of x."""
    n, P = len(states), len(params)
    Fm = sym.Matrix(exprs)
    Jm = Fm.jacobian(states)
    Pm = Fm.jacobian(params)
    args = (list(states), list(params))
    f_l = sym.lambdify(args, list(Fm), "numpy")
    J_l = sym.lambdify(args, [list(Jm.row(i)) for i in range(n)], "numpy")
    P_l = sym.lambdify(args, [list(Pm.row(i)) for i in range(n)], "numpy")

    def bcast(vals, shape):
        return np.array([np.broadcast_to(np.asarray(v, float), shape) for v in vals])

    def f(x, p):
        x = np.asarray(x, float)
        shape = x.shape[1:]
        return bcast(f_l(list(x), list(p)), shape)

    def mat(fun, x, p, cols):
        x = np.asarray(x, float)
        shape = x.shape[1:]
        rows = fun(list(x), list(p))
        M = np.array([[np.broadcast_to(np.asarray(v, float), shape) for v in r] for r in rows])
        return M if M.ndim == 2 else np.moveaxis(M, -1, 0)

    return System.from_functions(f, lambda x, p: mat(J_l, x, p, n), n,
                                 lambda x, p: mat(P_l, x, p, P), name=name)


X, Y, Z, U, V = sym.symbols("x y z u v")


def hopf_normal_form(sign=-1.0):
    """x' = mu x - w y + s x r^2, y' = w x + mu y + s y r^2; p = [mu, w]."""
    mu, w = sym.symbols("mu w")
    r2 = X**2 + Y**2
    return sympy_system([mu * X - w * Y + sign * X * r2, w * X + mu * Y + sign * Y * r2],
                        [X, Y], [mu, w], "hopf")


def hopf_normal_form_plain(sign=-1.0):
    """Same as hopf_normal_form, hand-written, without fp (finite differences in p)."""
    def f(x, p):
        mu, w = p
        r2 = x[0]**2 + x[1]**2
        return np.array([mu * x[0] - w * x[1] + sign * x[0] * r2,
                         w * x[0] + mu * x[1] + sign * x[1] * r2])

    def fx(x, p):
        mu, w = p
        a, b = x[0], x[1]
        r2 = a**2 + b**2
        J = np.array([[mu + sign * (r2 + 2 * a * a), -w + sign * 2 * a * b],
                      [w + sign * 2 * a * b, mu + sign * (r2 + 2 * b * b)]])
        return J if J.ndim == 2 else np.moveaxis(J, -1, 0)
    return System.from_functions(f, fx, 2)


def bautin():
    """r' = r(mu + c r^2 - r^4), theta' = w in Cartesian form; p = [mu, c, w]."""
    mu, c, w = sym.symbols("mu c w")
    r2 = X**2 + Y**2
    g = mu + c * r2 - r2**2
    return sympy_system([g * X - w * Y, w * X + g * Y], [X, Y], [mu, c, w], "bautin")


def two_oscillators():
    """r1' = r1(mu1 - r1^2), r2' = r2(mu2 + a r1^2 - r2^2), th1' = w1, th2' = w2;
    p = [mu1, mu2, a, w1, w2].  The r2 = 0 cycle has NS at mu2 + a mu1 = 0."""
    mu1, mu2, a, w1, w2 = sym.symbols("mu1 mu2 a w1 w2")
    r1 = X**2 + Y**2
    r2 = U**2 + V**2
    g1 = mu1 - r1
    g2 = mu2 + a * r1 - r2
    return sympy_system([g1 * X - w1 * Y, w1 * X + g1 * Y, g2 * U - w2 * V, w2 * U + g2 * V],
                        [X, Y, U, V], [mu1, mu2, a, w1, w2], "two_oscillators")


def saddle_oscillator():
    """Hopf normal form cycle times a linear saddle u' = (1 + mu) u, v' = -(2 - mu) v:
    real multipliers exp((1+mu)T), exp(-(2-mu)T) with product 1 (neutral saddle)
    at mu = 1/2 and no crossing of the unit circle; p = [mu, w]."""
    mu, w = sym.symbols("mu w")
    r2 = X**2 + Y**2
    return sympy_system([mu * X - w * Y - X * r2, w * X + mu * Y - Y * r2,
                         (1 + mu) * U, -(2 - mu) * V],
                        [X, Y, U, V], [mu, w], "saddle")


def mobius_pd():
    """Unit-radius cycle whose normal plane (rho = r - 1, z) turns by half a
    turn per revolution: multipliers -exp(mu T), -exp(-b T), T = 2 pi / w;
    period doubling at mu = 0.  p = [mu, b, w, k] (k: cubic saturation)."""
    mu, b, w, k = sym.symbols("mu b w k")
    r = sym.sqrt(X**2 + Y**2)
    rho = r - 1
    c2 = (1 + X / r) / 2          # cos^2(theta/2)
    s2 = (1 - X / r) / 2          # sin^2(theta/2)
    cs = Y / r / 2                # sin(theta/2) cos(theta/2)
    a = mu - k * (rho**2 + Z**2)
    m11 = a * c2 - b * s2
    m12 = (a + b) * cs - w / 2
    m21 = (a + b) * cs + w / 2
    m22 = a * s2 - b * c2
    drho = m11 * rho + m12 * Z
    dz = m21 * rho + m22 * Z
    return sympy_system([-w * Y + drho * X / r, w * X + drho * Y / r, dz],
                        [X, Y, Z], [mu, b, w, k], "mobius")


def hopf_curve_system():
    """Hopf normal form with mu = p1 + p2^2 plus a stable decoupled direction; p = [p1, p2, w]."""
    p1, p2, w = sym.symbols("p1 p2 w")
    mu = p1 + p2**2
    r2 = X**2 + Y**2
    return sympy_system([mu * X - w * Y - X * r2, w * X + mu * Y - Y * r2, -Z + X * Y],
                        [X, Y, Z], [p1, p2, w], "hopf_curve")


def double_hopf():
    """Two decoupled Hopf normal forms, mu1 = p1, mu2 = p2 - p1: HH at p1 = p2 = 0.
    p = [p1, p2, w1, w2]."""
    p1, p2, w1, w2 = sym.symbols("p1 p2 w1 w2")
    m1, m2 = p1, p2 - p1
    r1 = X**2 + Y**2
    r2 = U**2 + V**2
    return sympy_system([m1 * X - w1 * Y - X * r1, w1 * X + m1 * Y - Y * r1,
                         m2 * U - w2 * V - U * r2, w2 * U + m2 * V - V * r2],
                        [X, Y, U, V], [p1, p2, w1, w2], "double_hopf")


def van_der_pol():
    """Van der Pol type x' = y, y' = (mu - x^2) y - x: nondegenerate
    supercritical Hopf at mu = 0 (p = [mu])."""
    mu = sym.symbols("mu")
    return sympy_system([Y, (mu - X**2) * Y - X], [X, Y], [mu], "vdp")


def stiff_oscillator():
    """Van der Pol-like oscillator driven through two fast relaxation states
    (time constant tau = p[1] ~ 0.01), like tyre lag; Hopf near mu = 0.8;
    p = [mu, tau]."""
    mu, tau = sym.symbols("mu tau")
    return sympy_system([Y - 0.25 * Z, (mu - X**2) * Y - X - 0.3 * U,
                         (-Z + sym.tanh(2 * X)) / tau, (-U + sym.sin(Y)) / tau],
                        [X, Y, Z, U], [mu, tau], "stiff")


def pitchfork_of_cycles():
    """Hopf normal form cycle r = sqrt(mu) times z' = (mu - m0) z - z^3: the z = 0
    cycle has multiplier exp((mu - m0) T), a branch point of cycles at mu = m0.
    p = [mu, m0, w]."""
    mu, m0, w = sym.symbols("mu m0 w")
    r2 = X**2 + Y**2
    return sympy_system([mu * X - w * Y - X * r2, w * X + mu * Y - Y * r2,
                         (mu - m0) * Z - Z**3], [X, Y, Z], [mu, m0, w], "pitchfork")


def bautin_twisted():
    """r' = r(mu + c r^2 - r^4), theta' = w + e r^2 (period depends on the amplitude, so the
    fold of cycles at mu = -c^2/4, r^2 = c/2 is a generic LPC); p = [mu, c, w, e]."""
    mu, c, w, e = sym.symbols("mu c w e")
    r2 = X**2 + Y**2
    g = mu + c * r2 - r2**2
    om = w + e * r2
    return sympy_system([g * X - om * Y, om * X + g * Y], [X, Y], [mu, c, w, e], "bautin_twisted")


def torus_test():
    """two_oscillators with a second frequency w2 + s mu1 and a cubic r2 coefficient mu1 - c0:
    r1' = r1(mu1 - r1^2), r2' = r2(mu2 + a r1^2 + (mu1 - c0) r2^2 - r2^4), th1' = w1,
    th2' = w2 + s mu1.  The r2 = 0 cycle (period 2 pi/w1) has NS at mu2 + a mu1 = 0 with
    angle theta = 2 pi (w2 + s mu1)/w1 and Re d = 2 (mu1 - c0)/T; p = [mu1, mu2, a, w1, w2, s, c0]."""
    mu1, mu2, a, w1, w2, s, c0 = sym.symbols("mu1 mu2 a w1 w2 s c0")
    r1 = X**2 + Y**2
    r2 = U**2 + V**2
    g1 = mu1 - r1
    g2 = mu2 + a * r1 + (mu1 - c0) * r2 - r2**2
    om2 = w2 + s * mu1
    return sympy_system([g1 * X - w1 * Y, w1 * X + g1 * Y, g2 * U - om2 * V, om2 * U + g2 * V],
                        [X, Y, U, V], [mu1, mu2, a, w1, w2, s, c0], "torus_test")


def double_hopf_coupled():
    """Two Hopf normal forms with amplitude coupling: r1' = r1(p1 - r1^2 + c12 r2^2),
    r2' = r2(p2 - p1 + c21 r1^2 - r2^2); HH at p1 = p2 = 0.  With unit eigenvectors
    (r_k = sqrt(2)|z_k|): p11 = p22 = -2, p12 = 2 c12, p21 = 2 c21.  p = [p1, p2, w1, w2, c12, c21]."""
    p1, p2, w1, w2, c12, c21 = sym.symbols("p1 p2 w1 w2 c12 c21")
    r1 = X**2 + Y**2
    r2 = U**2 + V**2
    g1 = p1 - r1 + c12 * r2
    g2 = p2 - p1 + c21 * r1 - r2
    return sympy_system([g1 * X - w1 * Y, w1 * X + g1 * Y, g2 * U - w2 * V, w2 * U + g2 * V],
                        [X, Y, U, V], [p1, p2, w1, w2, c12, c21], "double_hopf_coupled")


def bogdanov_takens():
    """x' = y, y' = b1 + b2 x + a x^2 + b x y (the normal form itself): Hopf curve b1 = 0,
    b2 < 0 (omega = sqrt(-b2)) ending at BT (0, 0) with coefficients a, b.  p = [b1, b2, a, b]."""
    b1, b2, a, b = sym.symbols("b1 b2 a b")
    return sympy_system([Y, b1 + b2 * X + a * X**2 + b * X * Y], [X, Y], [b1, b2, a, b], "bt")
