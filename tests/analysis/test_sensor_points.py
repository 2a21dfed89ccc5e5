"""Lateral acceleration at points of the rear frame, twist body and front frame (`analysis.sensor_points`):
the rear-frame point is the model's own IMU, the beta and steer arms are the multibody kinematics'."""
import math

import numpy as np
import pytest

from analysis.sensor_points import Point, beta_arm_m, candidate_points, lateral_acceleration_g
from bikes import load_bike
from bikes.multibody import kinematics as kin


@pytest.fixture(scope="module")
def bike():
    return load_bike("racing-hands-on")


def test_rear_frame_point_is_the_models_imu(bike):
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(bike)
    res = model.simulate(15.0, 20.0)
    sn = model.mech.sensor
    got = lateral_acceleration_g(res, bike, Point("imu", "rear frame", sn.x_m, sn.z_m))
    k = res.t_s > 1.0
    ref = res.outputs["lateral_acceleration_g"]
    assert np.abs(got - ref)[k].max() <= 1e-3 * np.abs(ref[k]).max()


@pytest.mark.parametrize("body, kin_body", [("twist body", "twist"), ("front frame", "front_frame")])
def test_beta_and_steer_arms_are_the_multibody_kinematics(bike, body, kin_body):
    """Lateral velocity per unit beta' and delta' of a point fixed to the body, from the exact kinematics."""
    geo = kin.Geometry.of(bike)
    centre = kin.poses(geo, np.zeros(kin.N_Q))[kin_body][0]
    for p in candidate_points(bike):
        point = Point(p.name, body, p.x_m, p.z_m)
        arms = []
        for i in (kin.BETA, kin.DELTA):
            u = np.zeros(kin.N_Q)
            u[i] = 1.0
            v, w = kin.body_velocities(geo, np.zeros(kin.N_Q), u)[kin_body]
            arms.append((v + np.cross(w, np.array([p.x_m, 0.0, p.z_m]) - centre))[1])
        assert beta_arm_m(bike, point) == pytest.approx(tuple(arms), abs=1e-8), p.name


def test_the_upper_bearing_on_the_steer_axis_has_no_steer_arm(bike):
    upper = next(p for p in candidate_points(bike) if p.name == "upper head-tube bearing")
    j_beta, j_delta = beta_arm_m(bike, Point("on axis", "front frame", upper.x_m, upper.z_m))
    lam = bike.geometry.steer_axis_tilt_rad
    # on the steer axis: no steer arm; the beta arm is minus the distance along the axis from the beta point
    assert j_delta == pytest.approx(0.0, abs=1e-12)
    assert j_beta == pytest.approx(-(upper.z_m + bike.frame_twist.axis_height_m) / math.cos(lam), rel=1e-12)


@pytest.mark.xfail(strict=True, reason=(
    "measured at most 1.18 g (upper head-tube bearing on the twist body; rear-frame IMU 0.80 g) on the 15 m/s "
    "wobble cycle of the reduced model against the paper's 5-10 g: the cycle (steer 1.82, beta 0.67 deg, yaw "
    "0.44 deg) would have to be 4.2-8.5x larger; see docs/calibration.md 'Where the 5-10 g come from'"))
def test_some_head_tube_point_reads_5_to_10_g_during_wobble(bike):
    from analysis.sensor_points import read_points, run_model

    reading = read_points(run_model(bike, "reduced", 15.0, 200.0), bike, candidate_points(bike), "reduced", 15.0)
    assert reading.regime == "wobble"
    assert 5.0 <= max(reading.points_g.values()) <= 10.0, reading.points_g
