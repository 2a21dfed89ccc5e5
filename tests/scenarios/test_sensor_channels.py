"""Every IMU channel of both models against finite differences of the model's own motion, and the two
models against each other.

The run: 10 m/s, a small kick, 3 s (the weave grows slowly, the wobble is damped, roll stays below 2 deg),
so that linear kinematics hold to ~1e-3 and the gravity term of the lateral acceleration (-g sin(roll):
up to 0.034 g here, more than the 0.028 g the sensor reads) is as large as the inertial one. Reference for
the lateral specific force along the rear-frame y axis at the sensor point (x_S, z_S), z down:

    a_y = d/dt(v_lat) + v psi' + x_S psi'' - z_S phi''  (rear-contact lateral velocity v_lat in the heading
    frame, the heading turning at psi'; rotation of the rear frame about the contact)
    lateral_acceleration_g = (a_y - g sin(phi)) / g

with the derivatives by 4th-order differences of the model's outputs (`scenarios.sensors.derivative`).
"""
import numpy as np
import pytest

from bikes import load_bike
from bikes.reduced import ReducedBicycle
from scenarios.sensors import derivative, imu_signals

SPEED_M_S = 10.0
DURATION_S = 3.0
KICK = {"roll_rate_rad_s": 0.02, "steer_rate_rad_s": 0.02}
SETTLED_S = 0.5  # skip the first samples (one-sided difference stencils, the kick's first instant)


@pytest.fixture(scope="module")
def bike():
    return load_bike("racing-hands-on")


@pytest.fixture(scope="module")
def reduced(bike):
    model = ReducedBicycle(bike)
    return model, model.simulate(SPEED_M_S, DURATION_S, initial=KICK)


@pytest.fixture(scope="module")
def multibody(bike):
    from bikes.multibody.model import MultibodyBicycle  # exudyn is a requirement: no skip

    model = MultibodyBicycle(bike, contact="tyre", normal_load="static")
    start = dict(KICK, yaw_rate_rad_s=0.0, lateral_velocity_m_s=0.0, slip_rear_rad=0.0, slip_front_rad=0.0,
                 camber_rear_rad=0.0, camber_front_rad=0.0)  # as the reduced model starts
    res = model.simulate(SPEED_M_S, DURATION_S, initial=start)
    assert res.status == "completed", res.message
    return model, res


def _reference_g(res, sensor, gravity_m_s2):
    t, o = res.t_s, res.outputs
    a_y = (derivative(t, o["lateral_velocity_m_s"]) + SPEED_M_S * o["yaw_rate_rad_s"]
           + sensor.x_m * derivative(t, o["yaw_rate_rad_s"]) - sensor.z_m * derivative(t, o["roll_rate_rad_s"]))
    return (a_y - gravity_m_s2 * np.sin(o["roll_rad"])) / gravity_m_s2


def _window(res):
    return res.t_s >= SETTLED_S


@pytest.mark.parametrize("which, rel", [("reduced", 1e-3), ("multibody", 1e-2)])
def test_lateral_acceleration_against_the_motion(which, rel, request, bike):
    """Measured: 2.4e-4 (reduced: exact kinematics, difference error) and 3.1e-3 (multibody: the neglected
    second-order kinematics) of the largest reading; leaving out the gravity term errs by 120 %."""
    model, res = request.getfixturevalue(which)
    k = _window(res)
    lat = res.outputs["lateral_acceleration_g"][k]
    ref = _reference_g(res, model.sensor if which == "multibody" else model.mech.sensor,
                       bike.geometry.gravity_m_s2)[k]
    gravity_g = np.sin(res.outputs["roll_rad"][k])
    assert np.abs(gravity_g).max() > 0.5 * np.abs(lat).max()  # the run tests the gravity term
    assert np.abs(lat - ref).max() <= rel * np.abs(lat).max(), np.abs(lat - ref).max() / np.abs(lat).max()


@pytest.mark.parametrize("which", ["reduced", "multibody"])
def test_rates_are_the_derivatives_of_the_angles(which, request):
    """Roll, steer and beta rates (and the multibody's yaw rate) against differences of the angles
    (measured, of the largest rate: 2e-8 reduced; multibody 2e-6 roll, 4e-6 yaw, 1.7e-4 beta)."""
    _, res = request.getfixturevalue(which)
    k, o = _window(res), res.outputs
    pairs = [("roll_rad", "roll_rate_rad_s"), ("steer_rad", "steer_rate_rad_s"), ("beta_rad", "beta_rate_rad_s")]
    if which == "multibody":
        pairs.append(("yaw_rad", "yaw_rate_rad_s"))
    for angle, rate in pairs:
        err = np.abs(derivative(res.t_s, o[angle]) - o[rate])[k].max() / np.abs(o[rate][k]).max()
        assert err < 1e-3, (angle, err)


def test_imu_channels_are_the_model_outputs_in_their_units(reduced, bike):
    _, res = reduced
    imu = imu_signals(res, bike=bike)
    assert np.array_equal(imu.lateral_acceleration_g, res.outputs["lateral_acceleration_g"])
    assert np.allclose(imu.roll_rate_deg_s, np.degrees(res.outputs["roll_rate_rad_s"]), rtol=1e-12, atol=0)
    assert np.allclose(imu.yaw_rate_deg_s, np.degrees(res.outputs["yaw_rate_rad_s"]), rtol=1e-12, atol=0)


def test_the_two_models_read_the_same(reduced, multibody):
    """Same bicycle, same start, static normal loads, small amplitude: lateral acceleration, roll and yaw
    rate agree within 2 % of the largest reading (measured 0.7 % on the lateral acceleration)."""
    (red_model, red), (mb_model, mb) = reduced, multibody
    assert red_model.mech.sensor == mb_model.sensor
    n = min(red.t_s.size, mb.t_s.size)
    assert np.allclose(red.t_s[:n], mb.t_s[:n])
    k = _window(red)[:n]
    for name in ("lateral_acceleration_g", "roll_rate_rad_s", "yaw_rate_rad_s"):
        a, b = red.outputs[name][:n][k], mb.outputs[name][:n][k]
        assert np.abs(a - b).max() <= 0.02 * np.abs(a).max(), (name, np.abs(a - b).max() / np.abs(a).max())
