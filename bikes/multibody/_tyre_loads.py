"""Compiled (numba) tyre loads of the multibody bicycle: wheel kinematics, slip and camber, relaxation,
normal load, lateral force and aligning torque of both wheels as the generalised forces of ONE Exudyn
object, and that object's Jacobian.

The tyres are an `ObjectGenericODE2` on three nodes: the rear wheel (7 coordinates: position
displacement, Euler-parameter displacement from (1, 0, 0, 0)), the front wheel (7) and a 4-coordinate
relaxation node whose VELOCITIES are the tyre states (alpha_r, gamma_r, alpha_f, gamma_f), with unit
mass:  s'' = alpha' = (V/sigma)(alpha_hat - alpha).  The trapezoidal rule's velocity update of that
node is the trapezoidal rule of the first-order relaxation law, so the states are integrated as an
ODE1 node would be; but every load, and its exact Jacobian (`jacobian`, by central differences of
`forces` in compiled code), is now one Python call per residual (one per Jacobian), and the Newton
matrix holds the coupling of the tyre forces to slip, camber and the tyre springs.

Per wheel w (0 rear, 1 front), Exudyn axes (x forward, y left, z up): axle a = 2nd column of the
rotation matrix, heading h = a x Z normalised (horizontal), contact offset r w3 (w3 = a x h, pointing
down in the wheel plane), contact point material velocity c = v + omega x r w3.
    alpha_hat = -atan(c . left / v_long),  gamma_hat = asin(a_z),  v_long = v . h
    relaxation:  alpha' = v_long / sigma_alpha (alpha_hat - alpha),  gamma' = v_long / sigma_gamma (gamma_hat - gamma)
    normal load (compliant): Fz = preload + k_z pen + c_z pen',  pen = r |a_xy| - z_centre  (clipped at 0)
    lateral force Fz fy(alpha, gamma) at the contact point along -left; aligning torque Fz mz about -Z
The wrench (force F at the centre, torque tau about it, global axes) enters the Euler-parameter
coordinates as G^T tau, omega = G(e) e' (virtual power).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from bikes._tyre_kernel import tyre_eval

# object coordinates: rear wheel node, front wheel node, relaxation node
I_WHEEL = (0, 6)
I_RELAX = 12
N_COORDINATES = 16
# parameter vector layout (float64)
P_R = 0            # 2: wheel radii, m
P_ZREF = 2         # 2: reference height of the wheel centres, m
P_PRELOAD = 4      # 2: static normal loads, N
P_KZ, P_CZ = 6, 7  # radial tyre stiffness N/m and damping N s/m
P_COMPLIANT = 8    # 1.0: normal load from the tyre springs; 0.0: from P_FZ
P_FZ = 9           # 2: normal loads to use when not compliant (static, or the lagged constraint forces), N
P_INV_SIGMA = 11   # 2: 1 / relaxation length of side slip and of camber, 1/m
P_ANGLE0 = 13      # 2: reference Tait-Bryan angles a, b of the wheel nodes, rad
N_PARAMETERS = 15
# auxiliary output layout
A_FZ_SPRING = 0    # 2: unclipped radial tyre forces (compliant), N
A_FZ = 2           # 2: normal loads used, N
N_AUX = 4


def parameters(radii_m, reference_heights_m, static_loads_N, k_z_N_m, c_z_Ns_m, compliant,
               sigma_alpha_m, sigma_gamma_m, reference_angles_rad) -> np.ndarray:
    p = np.zeros(N_PARAMETERS)
    p[P_ANGLE0:P_ANGLE0 + 2] = reference_angles_rad
    p[P_R:P_R + 2] = radii_m
    p[P_ZREF:P_ZREF + 2] = reference_heights_m
    p[P_PRELOAD:P_PRELOAD + 2] = static_loads_N
    p[P_KZ], p[P_CZ] = k_z_N_m, c_z_Ns_m
    p[P_COMPLIANT] = 1.0 if compliant else 0.0
    p[P_FZ:P_FZ + 2] = static_loads_N
    p[P_INV_SIGMA], p[P_INV_SIGMA + 1] = 1.0 / sigma_alpha_m, 1.0 / sigma_gamma_m
    return p


# workspace layout (one float64 array, so that a user function passes three arrays to compiled code)
W_P = 0                                # N_PARAMETERS: the parameters
W_TABLE = W_P + N_PARAMETERS           # 20: the tyre characteristic (`bikes._tyre_kernel.component_table`)
W_LTG = W_TABLE + 20                   # N_COORDINATES: the object's indices in the system vectors
W_F = W_LTG + N_COORDINATES            # N_COORDINATES: generalised forces
W_AUX = W_F + N_COORDINATES            # N_AUX: normal loads
N_WORKSPACE = W_AUX + N_AUX


def workspace(params: np.ndarray, table: np.ndarray, static_loads_N) -> np.ndarray:
    w = np.zeros(N_WORKSPACE)
    w[W_P:W_P + N_PARAMETERS] = params
    w[W_TABLE:W_TABLE + 20] = np.asarray(table, float).ravel()
    w[W_AUX + A_FZ_SPRING:W_AUX + A_FZ_SPRING + 2] = static_loads_N
    w[W_AUX + A_FZ:W_AUX + A_FZ + 2] = static_loads_N
    return w


@numba.njit(cache=True)
def _gather(q_system, qt_system, w):
    q = np.empty(N_COORDINATES)
    qt = np.empty(N_COORDINATES)
    for k in range(N_COORDINATES):
        i = int(w[W_LTG + k])
        q[k] = q_system[i]
        qt[k] = qt_system[i]
    return q, qt


@numba.njit(cache=True)
def system_forces(q_system, qt_system, w):
    """`forces` at the system's state, into the workspace (Exudyn hands the user function lists:
    reading its own vectors without a copy is faster)."""
    q, qt = _gather(q_system, qt_system, w)
    forces(q, qt, w[W_P:W_P + N_PARAMETERS], w[W_TABLE:W_TABLE + 20].reshape((4, 5)), w[W_F:W_F + N_COORDINATES],
           w[W_AUX:W_AUX + N_AUX])


@numba.njit(cache=True)
def system_jacobian(q_system, qt_system, w, f_q, f_qt, J):
    q, qt = _gather(q_system, qt_system, w)
    jacobian(q, qt, w[W_P:W_P + N_PARAMETERS], w[W_TABLE:W_TABLE + 20].reshape((4, 5)), f_q, f_qt, J)


@numba.njit(cache=True)
def forces(q, qt, p, table, f, aux):
    """Generalised forces f (N_COORDINATES) at the object state (q, qt); normal loads into aux."""
    for w in range(2):
        i = 6 * w
        r = p[P_R + w]
        # Tait-Bryan angles (reference + displacement): A = Rx(a) Ry(b) Rz(spin), axle = A e_z
        a = q[i + 3] + p[P_ANGLE0]
        b = q[i + 4] + p[P_ANGLE0 + 1]
        vx, vy, vz = qt[i], qt[i + 1], qt[i + 2]
        da, db, dc = qt[i + 3], qt[i + 4], qt[i + 5]
        sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
        ax, ay, az = sb, -sa * cb, ca * cb
        # omega = G rates, G = [e_x, Rx e_y, Rx Ry e_z]
        g1y, g1z = ca, sa
        wx = da + ax * dc
        wy = g1y * db + ay * dc
        wz = g1z * db + az * dc
        n = math.sqrt(ay * ay + ax * ax)
        hx, hy = ay / n, -ax / n
        rx, ry, rz = -r * az * hy, r * az * hx, r * (ax * hy - ay * hx)
        cx = vx + wy * rz - wz * ry
        cy = vy + wz * rx - wx * rz
        v_long = vx * hx + vy * hy
        alpha_hat = math.atan((cy * hx - cx * hy) / (v_long if v_long > 1e-3 else 1e-3))
        gamma_hat = math.asin(min(1.0, max(-1.0, az)))
        alpha, gamma = qt[I_RELAX + 2 * w], qt[I_RELAX + 2 * w + 1]
        f[I_RELAX + 2 * w] = v_long * p[P_INV_SIGMA] * (alpha_hat - alpha)
        f[I_RELAX + 2 * w + 1] = v_long * p[P_INV_SIGMA + 1] * (gamma_hat - gamma)
        if p[P_COMPLIANT] > 0.0:
            pen = r * n - (q[i + 2] + p[P_ZREF + w])
            pen_rate = -r * az * (wx * ay - wy * ax) / n - vz
            fz = p[P_PRELOAD + w] + p[P_KZ] * pen + p[P_CZ] * pen_rate
            aux[A_FZ_SPRING + w] = fz
            if fz < 0.0:
                fz = 0.0
            fzv = fz
        else:
            fz = p[P_FZ + w]
            fzv = 0.0  # the normal constraint carries the load
        aux[A_FZ + w] = fz
        fy, mz, _, _, _, _ = tyre_eval(alpha, gamma, table)
        f_right = fz * fy
        Fx, Fy = f_right * hy, -f_right * hx
        tx = ry * fzv - rz * Fy
        ty = rz * Fx - rx * fzv
        tz = rx * Fy - ry * Fx - fz * mz
        f[i], f[i + 1], f[i + 2] = Fx, Fy, fzv
        f[i + 3] = tx
        f[i + 4] = g1y * ty + g1z * tz
        f[i + 5] = ax * tx + ay * ty + az * tz


@numba.njit(cache=True)
def jacobian(q, qt, p, table, f_q, f_qt, J):
    """J = -(f_q df/dq + f_qt df/dqt): the Jacobian of the object's left-hand side as Exudyn's
    `jacobianUserFunction` wants it; central differences (step 1e-7 (1 + |x|))."""
    J[:, :] = 0.0
    x, xt = q.copy(), qt.copy()
    _add_difference_columns(x, x, xt, f_q, p, table, J)
    _add_difference_columns(xt, x, xt, f_qt, p, table, J)


@numba.njit(cache=True)
def _add_difference_columns(v, x, xt, factor, p, table, J):
    """J[:, j] -= factor * d forces / d v[j] for each j; `v` is `x` or `xt`, perturbed in place."""
    if factor == 0.0:
        return
    n = v.size
    fp, fm, aux = np.empty(n), np.empty(n), np.empty(N_AUX)
    for j in range(n):
        v0 = v[j]
        h = 1e-7 * (1.0 + abs(v0))
        v[j] = v0 + h
        forces(x, xt, p, table, fp, aux)
        v[j] = v0 - h
        forces(x, xt, p, table, fm, aux)
        v[j] = v0
        for k in range(n):
            J[k, j] -= factor * (fp[k] - fm[k]) / (2.0 * h)
