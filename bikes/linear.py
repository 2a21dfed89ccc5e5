"""Numeric linear mechanics of a `Bike` (from the cached sympy derivation) and its Whipple reduction."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikes.derivation import COORDINATES, linear_terms
from bikes.parameters import Bike

# Index of each generalised coordinate in q = (y, psi, phi, delta, beta).
Y, PSI, PHI, DELTA, BETA = range(5)


SENSOR_BODIES = ("rear frame", "twist body")
# Output of each sensor channel (`bikes.result.OUTPUT_DOC`) and its name in JSON and legends.
CHANNELS = {"imu": ("lateral_acceleration_g", "rear-frame IMU"),
            "head_tube": ("head_tube_lateral_acceleration_g", "head tube")}


def steer_axis_x_m(bike: Bike, height_m: float) -> float:
    """Forward position (m, from the rear contact) of the steer axis at `height_m` above the road."""
    g = bike.geometry
    return g.wheelbase_m + g.trail_m - height_m * math.tan(g.steer_axis_tilt_rad)


@dataclass(frozen=True)
class Sensor:
    """An accelerometer fixed to the rear frame (the IMU) or to the twist body (the head tube, which
    moves with beta but not with the steer), in the symmetry plane (benchmark axes at q = 0, origin at
    the rear contact, z down: z_m < 0 above the road).

    The default IMU sits on the top tube 5 cm behind the steer axis, 0.10 m above the beta axis
    (Tomiati 2018, Figure 9: "on the horizontal tube of the rear frame near the steering axis"); the
    default head-tube sensor is the same point on the twist body (docs/calibration.md, "The head-tube
    channel")."""

    x_m: float
    z_m: float
    body: str = "rear frame"

    def __post_init__(self):
        if self.body not in SENSOR_BODIES:
            raise ValueError(f"sensor body must be one of {SENSOR_BODIES}, got {self.body!r}")
        for name in ("x_m", "z_m"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"sensor {name} must be a finite position in m, got {getattr(self, name)!r}")

    @classmethod
    def default_for(cls, bike: Bike) -> "Sensor":
        height = bike.frame_twist.axis_height_m + 0.10
        return cls(x_m=steer_axis_x_m(bike, height) - 0.05, z_m=-height)

    @classmethod
    def head_tube_default_for(cls, bike: Bike) -> "Sensor":
        """The IMU's point, carried by the twist body: the two channels differ only in the body."""
        imu = cls.default_for(bike)
        return cls(x_m=imu.x_m, z_m=imu.z_m, body="twist body")

    def to_dict(self) -> dict:
        return {"body": self.body, "x_m": self.x_m, "z_m": self.z_m, "height_m": -self.z_m}


def imu_sensor(bike: Bike, sensor: Sensor | None) -> Sensor:
    """The IMU: `sensor` (on the rear frame), or the default point."""
    if sensor is None:
        return Sensor.default_for(bike)
    if sensor.body != "rear frame":
        raise ValueError(f"the IMU sensor must be on the rear frame, got {sensor.body!r} (a twist-body "
                         "point is the head-tube channel: head_tube=)")
    return sensor


def head_tube_sensor(bike: Bike, head_tube: Sensor | None) -> Sensor:
    """The head-tube sensor: `head_tube` (on the twist body), or the default point."""
    if head_tube is None:
        return Sensor.head_tube_default_for(bike)
    if head_tube.body != "twist body":
        raise ValueError(f"head_tube sensor must be on the twist body, got {head_tube.body!r}")
    return head_tube


def beta_arm_m(bike: Bike, sensor: Sensor) -> float:
    """Lateral velocity of a twist-body point per unit beta' (m/rad), linearised about q = 0: the beta
    axis (direction (cos lam, 0, -sin lam), through the steer-axis point `frame_twist.axis_height_m`
    above the road) crossed with the point's offset from it. 0 on the rear frame."""
    if sensor.body == "rear frame":
        return 0.0
    lam, h = bike.geometry.steer_axis_tilt_rad, bike.frame_twist.axis_height_m
    return -math.sin(lam) * (sensor.x_m - steer_axis_x_m(bike, h)) - math.cos(lam) * (sensor.z_m + h)


def lateral_velocity_row(bike: Bike, sensor: Sensor) -> np.ndarray:
    """Lateral velocity of the sensor point per q' = (y', psi', phi', delta', beta'), linearised."""
    return np.array([1.0, sensor.x_m, -sensor.z_m, 0.0, beta_arm_m(bike, sensor)])


def tilt_per_beta(bike: Bike, sensor: Sensor) -> float:
    """Tilt of the sensor body's y axis towards the road per unit beta (its gravity term is -g tilt):
    cos(lam) on the twist body, 0 on the rear frame."""
    return math.cos(bike.geometry.steer_axis_tilt_rad) if sensor.body == "twist body" else 0.0


def channel_descriptions(imu: Sensor, head_tube: Sensor) -> dict:
    """{channel: {name, output, body, x_m, z_m, height_m}} of the two accelerometers of a model."""
    return {key: {"name": name, "output": output, **sn.to_dict()}
            for (key, (output, name)), sn in zip(CHANNELS.items(), (imu, head_tube))}


def parameter_vector(bike: Bike, sensor: Sensor | None = None) -> np.ndarray:
    """The numbers the derivation takes, in `derivation.PARAMETER_NAMES` order."""
    sensor = sensor or Sensor.default_for(bike)
    rf, ff = bike.effective_bodies()  # arm mass carried by the handlebar moves to the front frame
    g, rw, fw = bike.geometry, bike.rear_wheel, bike.front_wheel
    return np.array([
        g.wheelbase_m, g.trail_m, g.steer_axis_tilt_rad, rw.radius_m, fw.radius_m,
        rw.mass_kg, rw.inertia_xx_kg_m2, rw.inertia_yy_kg_m2,
        rf.mass_kg, rf.com_x_m, rf.com_z_m, rf.inertia_xx_kg_m2, rf.inertia_yy_kg_m2, rf.inertia_zz_kg_m2,
        rf.inertia_xz_kg_m2,
        ff.mass_kg, ff.com_x_m, ff.com_z_m, ff.inertia_xx_kg_m2, ff.inertia_yy_kg_m2, ff.inertia_zz_kg_m2,
        ff.inertia_xz_kg_m2,
        fw.mass_kg, fw.inertia_xx_kg_m2, fw.inertia_yy_kg_m2,
        bike.frame_twist.axis_height_m, sensor.x_m, sensor.z_m,
    ], dtype=float)


@dataclass(frozen=True)
class LinearMechanics:
    """Linearised mechanics about straight running, q = (y, psi, phi, delta, beta):

        M q'' + v G q' + g Kg q = Bt [Fy_r, Mz_r, Fy_f, Mz_f]  (+ springs and dampers)
        alpha_hat = H q - J q'/v,   gamma_hat = Gam q     (rows: rear, front)
        lateral velocity of the sensor = JS q'

    M in kg, kg m, kg m^2; G in kg m (times v in m/s); Kg in kg m (times g in m/s^2)."""

    M: np.ndarray
    G: np.ndarray
    Kg: np.ndarray
    Bt: np.ndarray
    H: np.ndarray
    J: np.ndarray
    Gam: np.ndarray
    JS: np.ndarray
    gravity_m_s2: float
    normal_loads_N: tuple[float, float]
    sensor: Sensor

    @classmethod
    def of(cls, bike: Bike, sensor: Sensor | None = None) -> "LinearMechanics":
        sensor = imu_sensor(bike, sensor)  # the derivation's sensor point is on the rear frame
        terms = linear_terms(parameter_vector(bike, sensor))
        return cls(**terms, gravity_m_s2=bike.geometry.gravity_m_s2,
                   normal_loads_N=bike.static_normal_loads_N(), sensor=sensor)


@dataclass(frozen=True)
class WhippleMatrices:
    """Meijaard's form  M q'' + v C1 q' + (g K0 + v^2 K2) q = f  for q = (phi, delta) (rigid frame)."""

    M: np.ndarray
    C1: np.ndarray
    K0: np.ndarray
    K2: np.ndarray
    gravity_m_s2: float

    def state_matrix(self, speed_m_s: float) -> np.ndarray:
        """A of x' = A x for x = (phi, delta, phi', delta')."""
        v, g = speed_m_s, self.gravity_m_s2
        Minv = np.linalg.inv(self.M)
        K = g * self.K0 + v * v * self.K2
        return np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ (v * self.C1)]])

    def eigenvalues(self, speed_m_s: float) -> np.ndarray:
        return np.linalg.eigvals(self.state_matrix(speed_m_s))


def whipple_reduction(mech: LinearMechanics) -> WhippleMatrices:
    """Impose no lateral slip at both contacts (alpha_hat = 0) on the linear mechanics, lock beta,
    and project onto the independent coordinates (phi, delta) as Kane's method does.

    Constraint: J q' = v H q. With q = (qd, qi), qd = (y, psi): q' = N qi' + v E q, q'' = N qi'' + v E q'."""
    keep = [Y, PSI, PHI, DELTA]  # beta locked (rigid frame)
    M = mech.M[np.ix_(keep, keep)]
    G = mech.G[np.ix_(keep, keep)]
    K = mech.gravity_m_s2 * mech.Kg[np.ix_(keep, keep)]
    A, Hc = mech.J[:, keep], mech.H[:, keep]
    Ad_inv = np.linalg.inv(A[:, :2])
    N = np.vstack([-Ad_inv @ A[:, 2:], np.eye(2)])  # 4x2
    E = np.vstack([Ad_inv @ Hc, np.zeros((2, 4))])  # 4x4
    # reduced: N^T M N qi'' + v (N^T M E N + N^T G N) qi' + (v^2 N^T M E E + v^2 N^T G E + N^T K) q = 0
    M_r = N.T @ M @ N
    C1 = N.T @ M @ E @ N + N.T @ G @ N
    K2_full = N.T @ M @ E @ E + N.T @ G @ E
    K0_full = N.T @ K / mech.gravity_m_s2
    for name, mat in (("K2", K2_full), ("K0", K0_full)):
        if np.abs(mat[:, :2]).max() > 1e-9 * max(1.0, np.abs(mat).max()):
            raise ArithmeticError(f"Whipple reduction: {name} depends on y or psi (cyclic coordinates)")
    return WhippleMatrices(M=M_r, C1=C1, K0=K0_full[:, 2:], K2=K2_full[:, 2:], gravity_m_s2=mech.gravity_m_s2)


__all__ = ["CHANNELS", "COORDINATES", "LinearMechanics", "SENSOR_BODIES", "Sensor", "WhippleMatrices", "beta_arm_m",
           "channel_descriptions", "head_tube_sensor", "imu_sensor", "lateral_velocity_row", "parameter_vector",
           "steer_axis_x_m", "tilt_per_beta", "whipple_reduction"]
