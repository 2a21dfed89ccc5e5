"""Exact (nonlinear) kinematics of the bicycle chain in Meijaard 2007 axes (x forward, y right, z down).

The chain is the one of `bikes.derivation` (so that the multibody and the reduced model can be
cross-checked): yaw psi about z, roll phi about the rotated x (lean frame L), rear-frame pitch theta
about L.y (rear frame B); the beta axis is fixed in B (direction cos(lam) x - sin(lam) z, through the
steer-axis point at height `frame_twist.axis_height_m`); the twisted frame T carries the steer axis
(sin(lam) x + cos(lam) z, pointing down), about which the front frame H turns by delta; the wheels
spin about the axles B.y and H.y.

Generalised coordinates  q = (x, y, psi, phi, theta, delta, beta, spin_R, spin_F);  (x, y) is the rear
contact point on the road z = 0. The rear wheel touches the road for every q; the front contact
(a holonomic constraint) fixes theta, see `solve_pitch`. Everything here is plain numpy and is used
to build consistent initial positions and velocities for the Exudyn model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikes.parameters import Bike

X, Y, PSI, PHI, THETA, DELTA, BETA, SPIN_R, SPIN_F = range(9)
N_Q = 9

# Exudyn global axes: x forward, y LEFT, z UP (the benchmark axes turned by pi about x). The same
# matrix converts vectors both ways and body rotation matrices as  R_exu = C R_bench C.
C = np.diag([1.0, -1.0, -1.0])


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], float)


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], float)


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], float)


def rot_axis(axis: np.ndarray, a: float) -> np.ndarray:
    """Rotation by angle a about the unit vector axis (Rodrigues)."""
    k = np.asarray(axis, float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * (K @ K)


@dataclass(frozen=True)
class Geometry:
    """The numbers of the chain (benchmark axes), taken from a `Bike`."""

    w: float
    c: float
    lam: float
    rR: float
    rF: float
    xB: float
    zB: float
    xH: float
    zH: float
    hbeta: float

    @classmethod
    def of(cls, bike: Bike) -> "Geometry":
        g = bike.geometry
        effective = getattr(bike, "effective_bodies", None)  # hands-on rider: arm mass on the handlebar
        rear, front = effective() if effective is not None else (bike.rear_frame, bike.front_frame)
        return cls(w=g.wheelbase_m, c=g.trail_m, lam=g.steer_axis_tilt_rad, rR=bike.rear_wheel.radius_m,
                   rF=bike.front_wheel.radius_m, xB=rear.com_x_m, zB=rear.com_z_m,
                   xH=front.com_x_m, zH=front.com_z_m, hbeta=bike.frame_twist.axis_height_m)

    @property
    def xb(self) -> float:
        """x of the beta-axis point on the steer axis (reference configuration)."""
        return self.w + self.c - self.hbeta * math.tan(self.lam)

    @property
    def beta_axis(self) -> np.ndarray:
        """Beta axis in B (benchmark axes): in the symmetry plane, normal to the steer axis, forward-up."""
        return np.array([math.cos(self.lam), 0.0, -math.sin(self.lam)])

    @property
    def steer_axis(self) -> np.ndarray:
        """Steer axis in T (benchmark axes), pointing down."""
        return np.array([math.sin(self.lam), 0.0, math.cos(self.lam)])


BODIES = ("rear_wheel", "rear_frame", "twist", "front_frame", "front_wheel")


def poses(geo: Geometry, q) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{body: (reference point, rotation matrix)} in benchmark axes for coordinates q.

    Reference points: wheel centres, the mass centres of rear and front frame, and for the light
    twist body T the beta-axis point."""
    x, y, psi, phi, theta, delta, beta, spin_r, spin_f = (float(v) for v in q)
    R_L = rot_z(psi) @ rot_x(phi)
    R_B = R_L @ rot_y(theta)
    R_T = R_B @ rot_axis(geo.beta_axis, beta)
    R_H = R_T @ rot_axis(geo.steer_axis, delta)
    P = np.array([x, y, 0.0])
    Rc = P - geo.rR * R_L[:, 2]
    xb = geo.xb
    Bc = Rc + R_B @ np.array([geo.xB, 0.0, geo.zB + geo.rR])
    Pb = Rc + R_B @ np.array([xb, 0.0, geo.rR - geo.hbeta])
    Hc = Pb + R_H @ np.array([geo.xH - xb, 0.0, geo.zH + geo.hbeta])
    Fc = Pb + R_H @ np.array([geo.w - xb, 0.0, geo.hbeta - geo.rF])
    return {
        "rear_wheel": (Rc, R_B @ rot_y(spin_r)),
        "rear_frame": (Bc, R_B),
        "twist": (Pb, R_T),
        "front_frame": (Hc, R_H),
        "front_wheel": (Fc, R_H @ rot_y(spin_f)),
    }


def contact_offset(axle: np.ndarray, radius: float) -> np.ndarray:
    """Vector from a disc centre to its lowest point (benchmark axes, z down) for a unit axle."""
    down = np.array([0.0, 0.0, 1.0])
    v = down - axle * float(axle @ down)
    return radius * v / np.linalg.norm(v)


def front_gap(geo: Geometry, q) -> float:
    """Height of the front wheel's lowest point above the road (z down: negative = above)."""
    centre, R = poses(geo, q)["front_wheel"]
    axle = R[:, 1]
    return float(centre[2] + geo.rF * math.sqrt(max(0.0, 1.0 - axle[2] ** 2)))


def solve_pitch(geo: Geometry, phi: float, delta: float, beta: float, theta0: float = 0.0) -> float:
    """Rear-frame pitch that puts the front wheel on the road (Newton, ~1e-14 m)."""
    q = np.zeros(N_Q)
    q[PHI], q[DELTA], q[BETA] = phi, delta, beta
    theta = theta0
    for _ in range(50):
        q[THETA] = theta
        g0 = front_gap(geo, q)
        if abs(g0) < 1e-14:
            return theta
        h = 1e-7
        q[THETA] = theta + h
        g1 = front_gap(geo, q)
        q[THETA] = theta - h
        gm = front_gap(geo, q)
        dg = (g1 - gm) / (2 * h)
        if dg == 0 or not math.isfinite(dg):
            break
        theta -= g0 / dg
    q[THETA] = theta
    if abs(front_gap(geo, q)) > 1e-10:
        raise ValueError(f"no pitch puts the front wheel on the road for phi={phi}, delta={delta}, beta={beta}")
    return theta


def velocity_jacobians(geo: Geometry, q) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{body: (Jv, Jw)}, (3, N_Q) each: velocity of the reference point = Jv q', angular velocity =
    Jw q' (benchmark axes); central differences of `poses`."""
    q = np.asarray(q, float)
    h = 1e-6
    out = {name: (np.zeros((3, N_Q)), np.zeros((3, N_Q))) for name in BODIES}
    base = poses(geo, q)
    for i in range(N_Q):
        dq = np.zeros(N_Q)
        dq[i] = h
        plus, minus = poses(geo, q + dq), poses(geo, q - dq)
        for name in BODIES:
            W = (plus[name][1] - minus[name][1]) / (2 * h) @ base[name][1].T  # skew matrix of omega per unit q_i'
            out[name][0][:, i] = (plus[name][0] - minus[name][0]) / (2 * h)
            out[name][1][:, i] = 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    return out


def body_velocities(geo: Geometry, q, u, jac=None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{body: (velocity of the reference point, angular velocity)} in benchmark axes for q' = u
    (`jac`: `velocity_jacobians(geo, q)` if already at hand)."""
    u = np.asarray(u, float)
    jac = velocity_jacobians(geo, q) if jac is None else jac
    return {name: (Jv @ u, Jw @ u) for name, (Jv, Jw) in jac.items()}


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def contact_map(geo: Geometry, q, wheel: str, jac=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Vc (3, N_Q): material velocity of the wheel's contact point = Vc q', heading unit vector w2,
    lateral unit vector (right)) in benchmark axes."""
    R = poses(geo, q)[wheel][1]
    Jv, Jw = (velocity_jacobians(geo, q) if jac is None else jac)[wheel]
    axle = R[:, 1]
    r = contact_offset(axle, geo.rR if wheel == "rear_wheel" else geo.rF)
    heading = np.array([-axle[1], axle[0], 0.0])  # axle (right) x down = forward
    heading /= np.linalg.norm(heading)
    lateral = np.array([-heading[1], heading[0], 0.0])  # down x forward = right
    return Jv - _skew(r) @ Jw, heading, lateral  # v + omega x r


def contact_velocity(geo: Geometry, q, u, wheel: str, jac=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(material velocity of the wheel's contact point, heading unit vector w2, lateral unit vector
    (right)) in benchmark axes."""
    Vc, heading, lateral = contact_map(geo, q, wheel, jac)
    return Vc @ np.asarray(u, float), heading, lateral


def consistent_speeds(geo: Geometry, q, speed: float, phi_d: float, delta_d: float, beta_d: float,
                      lateral_rear: float | None = 0.0, lateral_front: float | None = 0.0,
                      yaw_rate: float | None = None, lateral_velocity: float | None = None,
                      jac=None) -> np.ndarray:
    """Generalised speeds q' consistent with rolling for given roll, steer, twist rates.

    The rear wheel spins at -speed/rR relative to the rear frame (the speed definition the Exudyn
    model enforces). Unknowns x', y', psi', theta', spin_F' follow from: no longitudinal slip at
    both contacts, the front contact staying on the road, and two lateral conditions: by default
    zero lateral slip at both contacts (`lateral_rear`, `lateral_front` = lateral material velocity
    of the contact point); a tyre model may instead prescribe `yaw_rate` and/or the rear contact's
    `lateral_velocity` in the heading frame (then pass None for the lateral slip it replaces).
    The conditions are linear in q': rows c . q' = target. `jac`: `velocity_jacobians(geo, q)`."""
    q = np.asarray(q, float)
    jac = velocity_jacobians(geo, q) if jac is None else jac
    Vr, hr, lr = contact_map(geo, q, "rear_wheel", jac)
    Vf, hf, lf = contact_map(geo, q, "front_wheel", jac)
    rows, targets = [hr @ Vr, hf @ Vf, Vf[2]], [0.0, 0.0, 0.0]
    for c, target in ((lr @ Vr, lateral_rear), (lf @ Vf, lateral_front)):
        if target is not None:
            rows.append(c)
            targets.append(target)
    if yaw_rate is not None:
        rows.append(np.eye(N_Q)[PSI])
        targets.append(yaw_rate)
    if lateral_velocity is not None:  # rear contact point (x, y) in the yaw frame
        c = np.zeros(N_Q)
        c[X], c[Y] = -math.sin(q[PSI]), math.cos(q[PSI])
        rows.append(c)
        targets.append(lateral_velocity)
    unknown = [X, Y, PSI, THETA, SPIN_F]
    if len(rows) != len(unknown):
        raise ValueError(f"consistent_speeds: {len(rows)} conditions for {len(unknown)} unknown speeds")
    u = np.zeros(N_Q)
    u[PHI], u[DELTA], u[BETA] = phi_d, delta_d, beta_d
    u[SPIN_R] = -speed / geo.rR
    C = np.array(rows)
    u[unknown] = np.linalg.solve(C[:, unknown], np.array(targets) - C @ u)
    return u
