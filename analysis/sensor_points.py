"""Lateral acceleration at candidate sensor points of either model: where could the paper's 5-10 g come from?

The paper (Tomiati 2018, abstract and section 3.2): "The lateral acceleration of the upper tube of the frame
near the steering axis reaches 5-10 g, both in the model and in the data"; its IMU sat "on the horizontal tube
of the bicycle rear frame near the steering axis". The models output the specific force at one rear-frame
point. Here the same quantity is computed at any point P of the symmetry plane fixed to the rear frame, to the
twist body (which carries the head tube in the beta rotation: it moves with beta, not with the steer) or to the
front frame (beta and steer), from a run's outputs, by the linearised kinematics of the chain of
`bikes.derivation` (benchmark axes, x forward, z down, P = (x, z) at q = 0):

    a_y(P) = d/dt(v_lat) + v psi' + x psi'' - z phi''           (rear frame about the rear contact)
             + j_beta beta''   (twist body, front frame)   j_beta  = -sin(lam) dx - cos(lam) dz
             + j_delta delta'' (front frame)               j_delta =  cos(lam) dx - sin(lam) dz
    (dx, dz) = P - Pb, Pb the beta-axis point on the steer axis (x_b, -h_beta)
    lateral specific force [g] = (a_y - g (sin(phi) + [T, H] beta cos(lam) + [H] delta sin(lam))) / g

(the sensing axis y of the body tilts by roll, beta and steer). Derivatives by `scenarios.sensors.derivative`.
For the reduced model this is its own (linear) kinematics; for the multibody it is exact to first order in
the angles, checked against its rear-frame IMU (`tests/scenarios/test_sensor_channels.py`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikes.linear import steer_axis_x_m
from bikes.parameters import Bike
from scenarios.sensors import derivative

BODIES = ("rear frame", "twist body", "front frame")

# Heights above the road (m) of the racing frame's head tube (docs/racing-hands-on.md, bicycle fit): the
# fork crown / lower head-tube bearing 0.678 (0.368 m axle-to-crown), the head tube's top 0.827 (stack 0.565
# above the bottom bracket at 0.262); the bar clamp at x = 0.916, 0.879 m high (0.090 behind and 0.025 below
# the hood grip point at x = 1.006, 0.904 m).
LOWER_BEARING_HEIGHT_M = 0.678
UPPER_BEARING_HEIGHT_M = 0.827
BAR_CLAMP_X_M, BAR_CLAMP_HEIGHT_M = 0.916, 0.879


@dataclass(frozen=True)
class Point:
    """A point fixed to `body`, in the symmetry plane (benchmark axes at q = 0: z down, z_m < 0 above the road)."""

    name: str
    body: str
    x_m: float
    z_m: float

    def __post_init__(self):
        if self.body not in BODIES:
            raise ValueError(f"point {self.name!r}: body must be one of {BODIES}, got {self.body!r}")

    def describe(self) -> str:
        return f"{self.name} ({self.body}, x = {self.x_m:.3f} m, height {-self.z_m:.3f} m)"


def candidate_points(bike: Bike) -> list[Point]:
    """The rear-frame IMU of the models, the same place on the twist body, the head-tube bearings (on the
    steer axis, twist body), the bar clamp and the front hub (front frame)."""
    from bikes.linear import Sensor

    imu = Sensor.default_for(bike)
    lower, upper = LOWER_BEARING_HEIGHT_M, UPPER_BEARING_HEIGHT_M
    return [Point("rear-frame IMU (the models' sensor)", "rear frame", imu.x_m, imu.z_m),
            Point("IMU position, moving with beta", "twist body", imu.x_m, imu.z_m),
            Point("upper head-tube bearing", "twist body", steer_axis_x_m(bike, upper), -upper),
            Point("lower head-tube bearing / fork crown", "twist body", steer_axis_x_m(bike, lower), -lower),
            Point("bar clamp", "front frame", BAR_CLAMP_X_M, -BAR_CLAMP_HEIGHT_M),
            Point("front hub", "front frame", bike.geometry.wheelbase_m, -bike.front_wheel.radius_m)]


def beta_arm_m(bike: Bike, point: Point) -> tuple[float, float]:
    """(j_beta, j_delta): lateral velocity of the point per unit beta' and delta' (m/rad; 0 where the
    point's body does not take part in that rotation)."""
    from bikes.linear import Sensor, beta_arm_m as twist_arm_m

    g = bike.geometry
    lam, h = g.steer_axis_tilt_rad, bike.frame_twist.axis_height_m
    dx, dz = point.x_m - steer_axis_x_m(bike, h), point.z_m + h
    # beta turns the twist body and the front frame alike: the models' own arm (bikes.linear)
    j_beta = twist_arm_m(bike, Sensor(point.x_m, point.z_m, body="twist body")) if point.body != "rear frame" else 0.0
    j_delta = math.cos(lam) * dx - math.sin(lam) * dz if point.body == "front frame" else 0.0
    return j_beta, j_delta


def lateral_acceleration_g(result, bike: Bike, point: Point, speed_m_s: float | None = None) -> np.ndarray:
    """Lateral specific force at `point` (g) along a run of either model (see the module doc)."""
    t, o = np.asarray(result.t_s, float), result.outputs
    v = np.asarray(o["speed_m_s"], float) if speed_m_s is None else speed_m_s
    lam, grav = bike.geometry.steer_axis_tilt_rad, bike.geometry.gravity_m_s2
    j_beta, j_delta = beta_arm_m(bike, point)
    a = (derivative(t, o["lateral_velocity_m_s"]) + v * o["yaw_rate_rad_s"]
         + point.x_m * derivative(t, o["yaw_rate_rad_s"]) - point.z_m * derivative(t, o["roll_rate_rad_s"])
         + j_beta * derivative(t, o["beta_rate_rad_s"]) + j_delta * derivative(t, o["steer_rate_rad_s"]))
    tilt = np.sin(o["roll_rad"])
    if point.body != "rear frame":
        tilt = tilt + math.cos(lam) * o["beta_rad"]
    if point.body == "front frame":
        tilt = tilt + math.sin(lam) * o["steer_rad"]
    return (a - grav * tilt) / grav


@dataclass
class PointReading:
    """One run: the cycle (regime, frequencies, amplitudes as `analysis.regimes.classify` gives them) and the
    half peak-to-peak lateral acceleration (g) at every point over the run's steady window."""

    model: str
    speed_m_s: float
    duration_s: float
    regime: str
    frequencies_hz: tuple
    amplitudes: dict
    points_g: dict
    model_imu_g: float  # the model's own IMU output, for the check of the rear-frame IMU row
    model_head_tube_g: float | None = None  # the model's own head-tube output (twist body)

    def to_dict(self) -> dict:
        return {"model": self.model, "speed_m_s": self.speed_m_s, "duration_s": self.duration_s,
                "regime": self.regime, "frequencies_hz": list(self.frequencies_hz), "amplitudes": self.amplitudes,
                "points_g": self.points_g, "model_imu_g": self.model_imu_g, "model_head_tube_g": self.model_head_tube_g}


def read_points(result, bike: Bike, points: list[Point], model_name: str, speed_m_s: float) -> PointReading:
    from analysis.regimes import RegimeThresholds, classify
    from analysis.spectrum import peak_to_peak_amplitude

    reg = classify(result)
    t0 = result.t_s[-1] - RegimeThresholds().steady_fraction * (result.t_s[-1] - result.t_s[0])
    steady = result.t_s >= t0
    edge = np.zeros_like(steady)
    edge[2:-2] = True  # one-sided difference stencils at the ends
    keep = steady & edge
    values = {p.name: peak_to_peak_amplitude(lateral_acceleration_g(result, bike, p, speed_m_s)[keep]) for p in points}
    head = result.outputs.get("head_tube_lateral_acceleration_g")
    return PointReading(model=model_name, speed_m_s=speed_m_s, duration_s=float(result.t_s[-1]), regime=reg.regime,
                        frequencies_hz=tuple(reg.frequencies_hz), amplitudes=dict(reg.amplitudes), points_g=values,
                        model_imu_g=peak_to_peak_amplitude(np.asarray(result.lateral_acceleration_g)[keep]),
                        model_head_tube_g=None if head is None else peak_to_peak_amplitude(np.asarray(head)[keep]))


def run_model(bike: Bike, model: str, speed_m_s: float, duration_s: float):
    """A settled run of the reduced model or the multibody (compliant tyres, its default) after a small kick."""
    kick = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}
    if model == "reduced":
        from bikes.reduced import ReducedBicycle

        return ReducedBicycle(bike).simulate(speed_m_s, duration_s, initial=kick)
    from bikes.multibody.model import MultibodyBicycle

    return MultibodyBicycle(bike, contact="tyre").simulate(speed_m_s, duration_s, initial=kick,
                                                          max_wall_time_s=60.0 + 30.0 * duration_s)
