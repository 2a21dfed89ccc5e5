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

The head-tube channel (a point P of the twist body, which turns by beta about the beta axis) adds

    + j_beta beta''  to a_y,   - g t_beta beta  to the gravity term

with j_beta (lateral velocity of P per unit beta') and t_beta (tilt of the twist body's y axis towards the
road per unit beta) taken from the exact kinematics of the multibody chain (`bikes.multibody.kinematics`),
not from the formula the models use (`bikes.linear.beta_arm_m`, `tilt_per_beta`).
"""
import numpy as np
import pytest

from bikes import load_bike
from bikes.multibody import kinematics as kin
from bikes.reduced import ReducedBicycle
from scenarios.sensors import derivative, imu_signals

SPEED_M_S = 10.0
DURATION_S = 3.0
KICK = {"roll_rate_rad_s": 0.02, "steer_rate_rad_s": 0.02}
WOBBLE_SPEED_M_S = 15.0
SETTLED_S = 0.5  # skip the first samples (one-sided difference stencils, the kick's first instant)


@pytest.fixture(scope="module")
def bike():
    return load_bike("racing-hands-on")


@pytest.fixture(scope="module")
def reduced(bike):
    model = ReducedBicycle(bike)
    return model, model.simulate(SPEED_M_S, DURATION_S, initial=KICK)


def _multibody_run(bike, speed_m_s, head_tube=None):
    from bikes.multibody.model import MultibodyBicycle  # exudyn is a requirement: no skip

    model = MultibodyBicycle(bike, contact="tyre", normal_load="static", head_tube=head_tube)
    start = dict(KICK, yaw_rate_rad_s=0.0, lateral_velocity_m_s=0.0, slip_rear_rad=0.0, slip_front_rad=0.0,
                 camber_rear_rad=0.0, camber_front_rad=0.0)  # as the reduced model starts
    res = model.simulate(speed_m_s, DURATION_S, initial=start)
    assert res.status == "completed", res.message
    return model, res


@pytest.fixture(scope="module")
def multibody(bike):
    return _multibody_run(bike, SPEED_M_S)


# 15 m/s: the wobble grows from the kick; the beta part is 30 % of the head-tube reading (5 % at 10 m/s)
@pytest.fixture(scope="module")
def reduced_15(bike):
    model = ReducedBicycle(bike)
    return model, model.simulate(WOBBLE_SPEED_M_S, DURATION_S, initial=KICK)


@pytest.fixture(scope="module")
def multibody_15(bike):
    return _multibody_run(bike, WOBBLE_SPEED_M_S)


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


# ---- the head-tube channel (twist body) ---------------------------------------------------------------
def _twist_kinematics(bike, sensor):
    """(j_beta m/rad, t_beta 1/rad) of a twist-body point from the multibody chain: the lateral velocity of
    the point for a unit beta' and the down component of the twist body's y axis for a small beta."""
    geo = kin.Geometry.of(bike)
    q0 = np.zeros(kin.N_Q)
    centre = kin.poses(geo, q0)["twist"][0]
    u = np.zeros(kin.N_Q)
    u[kin.BETA] = 1.0
    v, w = kin.body_velocities(geo, q0, u)["twist"]
    arm = (v + np.cross(w, np.array([sensor.x_m, 0.0, sensor.z_m]) - centre))[1]
    q = q0.copy()
    q[kin.BETA] = 1e-6
    tilt = kin.poses(geo, q)["twist"][1][2, 1] / 1e-6
    return float(arm), float(tilt)


def _head_tube_reference_g(res, sensor, bike, speed_m_s):
    """(the head-tube reading, its beta part: arm and gravity terms) from the motion (module doc)."""
    arm, tilt = _twist_kinematics(bike, sensor)
    t, o, g = res.t_s, res.outputs, bike.geometry.gravity_m_s2
    a_y = (derivative(t, o["lateral_velocity_m_s"]) + speed_m_s * o["yaw_rate_rad_s"]
           + sensor.x_m * derivative(t, o["yaw_rate_rad_s"]) - sensor.z_m * derivative(t, o["roll_rate_rad_s"]))
    beta_part = (arm * derivative(t, o["beta_rate_rad_s"]) - g * tilt * o["beta_rad"]) / g
    return (a_y - g * np.sin(o["roll_rad"])) / g + beta_part, beta_part, -tilt * o["beta_rad"]


@pytest.mark.parametrize("which, rel", [("reduced", 1e-3), ("multibody", 1e-2)])
def test_head_tube_against_the_motion(which, rel, request, bike):
    """The whole head-tube reading at 10 m/s. Measured: 2.4e-4 (reduced), 1.5e-3 (multibody) of the largest
    reading. (The beta gravity term is 1.1 % of it here: the next test checks the beta terms closely.)"""
    model, res = request.getfixturevalue(which)
    k = _window(res)
    head = res.outputs["head_tube_lateral_acceleration_g"][k]
    ref = _head_tube_reference_g(res, model.head_tube, bike, SPEED_M_S)[0][k]
    assert model.head_tube.body == "twist body"
    assert np.abs(head - ref).max() <= rel * np.abs(head).max(), np.abs(head - ref).max() / np.abs(head).max()


@pytest.mark.parametrize("which", ["reduced_15", "multibody_15"])
def test_head_tube_beta_terms_against_the_motion(which, request, bike):
    """At its default point (the IMU's point, on the twist body) the head tube minus the IMU is the beta part
    alone: j_beta beta'' - g t_beta beta. 15 m/s, 3 s: measured 1.9e-5 (reduced) and 4.8e-4 (multibody) of the
    largest beta part; the gravity term is 3.3 % of it (dropping it fails), the arm term ~100 %."""
    model, res = request.getfixturevalue(which)
    imu = model.mech.sensor if which.startswith("reduced") else model.sensor
    assert (model.head_tube.x_m, model.head_tube.z_m) == (imu.x_m, imu.z_m)
    k = _window(res)
    o = res.outputs
    got = (o["head_tube_lateral_acceleration_g"] - o["lateral_acceleration_g"])[k]
    _, ref, gravity = (x[k] for x in _head_tube_reference_g(res, model.head_tube, bike, WOBBLE_SPEED_M_S))
    assert np.abs(gravity).max() > 0.02 * np.abs(got).max()  # the run tests the gravity term
    assert np.abs(got - ref).max() <= 1e-2 * np.abs(got).max(), np.abs(got - ref).max() / np.abs(got).max()


def test_the_two_models_read_the_same_head_tube(reduced, multibody, reduced_15, multibody_15):
    """Same start, static loads, small amplitude. 10 m/s: the head-tube reading within 2 % of the largest
    (measured 0.61 %); 15 m/s: its beta part (head tube minus IMU) within 5 % (measured 3.1 %: the wobble
    grows from the kick at slightly different rates in the two models)."""
    for (red_model, red), (mb_model, mb), tol, beta_part in ((reduced, multibody, 0.02, False),
                                                           (reduced_15, multibody_15, 0.05, True)):
        assert red_model.head_tube == mb_model.head_tube
        n = min(red.t_s.size, mb.t_s.size)
        k = _window(red)[:n]

        def channel(res):
            o = res.outputs
            x = o["head_tube_lateral_acceleration_g"] - (o["lateral_acceleration_g"] if beta_part else 0.0)
            return x[:n][k]

        a, b = channel(red), channel(mb)
        assert np.abs(a - b).max() <= tol * np.abs(a).max(), (beta_part, np.abs(a - b).max() / np.abs(a).max())


@pytest.mark.parametrize("which, rel", [("reduced", 1e-3), ("multibody", 1e-2)])
def test_a_moved_head_tube_point_is_read_there(bike, which, rel):
    """A head-tube sensor elsewhere on the twist body (the fork crown, 0.678 m high, on the steer axis, below
    the beta axis): each model's reading follows the exact kinematics' arm there, 15 m/s, 3 s (measured 1.7e-5
    reduced, 2.4e-4 multibody of the largest reading)."""
    from bikes.linear import Sensor

    lam, g = bike.geometry.steer_axis_tilt_rad, bike.geometry
    height = 0.678
    crown = Sensor(x_m=g.wheelbase_m + g.trail_m - height * np.tan(lam), z_m=-height, body="twist body")
    if which == "reduced":
        res = ReducedBicycle(bike, head_tube=crown).simulate(WOBBLE_SPEED_M_S, DURATION_S, initial=KICK)
    else:
        res = _multibody_run(bike, WOBBLE_SPEED_M_S, head_tube=crown)[1]
    assert res.sensors["head_tube"]["height_m"] == pytest.approx(height)
    k = _window(res)
    head = res.outputs["head_tube_lateral_acceleration_g"][k]
    ref = _head_tube_reference_g(res, crown, bike, WOBBLE_SPEED_M_S)[0][k]
    assert np.abs(head - ref).max() <= rel * np.abs(head).max(), np.abs(head - ref).max() / np.abs(head).max()


def test_the_head_tube_sensor_must_be_on_the_twist_body(bike):
    from bikes.linear import Sensor
    from bikes.multibody.model import MultibodyBicycle

    on_rear_frame = Sensor.default_for(bike)
    for make in (ReducedBicycle, MultibodyBicycle):
        with pytest.raises(ValueError, match="twist body"):
            make(bike, head_tube=on_rear_frame)
        with pytest.raises(ValueError, match="rear frame"):
            make(bike, sensor=Sensor.head_tube_default_for(bike))


def test_head_tube_noise_is_its_own_and_leaves_the_imu_as_it_was(reduced, bike):
    """The synthetic IMU's noise and roughness reach the head tube from their own random streams: the IMU
    channel is what it was without a head-tube output, and the two noises are uncorrelated."""
    import dataclasses

    from scenarios.sensors import SensorOptions

    _, res = reduced
    opts = SensorOptions(noise_lateral_g=0.05, roughness_rms_g=0.3, seed=3)
    both = imu_signals(res, opts, bike=bike)
    outputs = {k: v for k, v in res.outputs.items() if k != "head_tube_lateral_acceleration_g"}
    alone = imu_signals(dataclasses.replace(res, outputs=outputs), opts, bike=bike)
    assert alone.head_tube_lateral_acceleration_g is None
    assert np.array_equal(both.lateral_acceleration_g, alone.lateral_acceleration_g)
    n_imu = both.lateral_acceleration_g - res.outputs["lateral_acceleration_g"]
    n_head = both.head_tube_lateral_acceleration_g - res.outputs["head_tube_lateral_acceleration_g"]
    assert np.std(n_head) == pytest.approx(np.sqrt(0.05 ** 2 + 0.3 ** 2), rel=0.05)
    # measured 0.032; the estimate's own spread over 3 s of 3-40 Hz noise is ~0.07 (~220 independent samples)
    assert abs(np.corrcoef(n_imu, n_head)[0, 1]) < 0.25
