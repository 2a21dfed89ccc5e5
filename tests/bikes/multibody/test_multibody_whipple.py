"""The Exudyn multibody bicycle: Whipple benchmark (ideal contact), falls, failures, tyre mode."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import exudyn  # noqa: E402,F401  (a core dependency: missing, it fails the run instead of skipping)

from bikes import load_bike  # noqa: E402
from bikes.multibody import MultibodyBicycle  # noqa: E402
from bikes.multibody import identify  # noqa: E402
from bikes.multibody.kinematics import Geometry, solve_pitch  # noqa: E402
from bikes.result import COMPLETED, FAILED, FELL, OUTPUT_DOC  # noqa: E402
from bikes.speed import LinearRamp  # noqa: E402

REFERENCE = Path(__file__).resolve().parents[2] / "data" / "meijaard2007_benchmark.json"
K_BETA = 4784.2  # N m/rad, a compliant frame for the tyre runs


@pytest.fixture(scope="module")
def reference():
    return json.loads(REFERENCE.read_text())


@pytest.fixture(scope="module")
def whipple():
    return MultibodyBicycle(load_bike("benchmark"), contact="ideal")


@pytest.fixture(scope="module")
def tyre_bike():
    return load_bike("benchmark").with_overrides(k_beta_Nm_rad=K_BETA)


def benchmark_state_matrix(v, ref):
    m = ref["matrices"]
    M, C1, K0, K2 = (np.array(m[k]) for k in ("M", "C1", "K0", "K2"))
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ (9.81 * K0 + v * v * K2), -Minv @ (v * C1)]])


# ---- ideal contact = the Whipple benchmark -------------------------------------------------------
def test_small_perturbation_follows_linear_benchmark(whipple, reference):
    from scipy.linalg import expm

    res = whipple.simulate(5.0, 2.0, initial={"roll_rate_rad_s": 1e-3, "steer_rad": 5e-4}, output_step_s=0.01)
    assert res.status == COMPLETED, res.summary()
    x = np.array([res.roll_rad, res.steer_rad, res.roll_rate_rad_s, res.steer_rate_rad_s])
    A = benchmark_state_matrix(5.0, reference)
    lin = np.array([expm(A * t) @ x[:, 0] for t in res.t_s]).T
    assert np.abs(x - lin).max(axis=1) == pytest.approx(0, abs=1e-4 * np.abs(lin).max())


def test_eigenvalues_at_5_m_s(whipple, reference):
    modes = identify.whipple_modes(whipple, 5.0)
    ref = reference["eigenvalues"]["5"]
    (re_w, im_w), = ref["pairs"]
    capsize, castering = max(ref["real"]), min(ref["real"])
    assert modes.weave.real == pytest.approx(re_w, rel=1e-2)
    assert modes.weave.imag == pytest.approx(im_w, rel=1e-2)
    assert modes.capsize == pytest.approx(capsize, rel=1e-2)
    assert modes.castering == pytest.approx(castering, rel=1e-2)


def test_weave_and_capsize_speeds(whipple, reference):
    speeds = identify.critical_speeds(whipple, weave_bracket=(4.0, 4.6), capsize_bracket=(5.7, 6.4))
    assert speeds["weave_m_s"] == pytest.approx(reference["critical_speeds"]["weave"], rel=5e-3)
    assert speeds["capsize_m_s"] == pytest.approx(reference["critical_speeds"]["capsize"], rel=5e-3)


def test_initial_configuration_is_on_the_road_and_signs_follow_the_benchmark(whipple):
    res = whipple.simulate(3.0, 0.01, initial={"roll_rad": 0.02, "steer_rad": 0.05, "roll_rate_rad_s": 0.1})
    assert res.roll_rad[0] == pytest.approx(0.02, abs=1e-12)
    assert res.steer_rad[0] == pytest.approx(0.05, abs=1e-12)
    assert res.roll_rate_rad_s[0] == pytest.approx(0.1, abs=1e-9)
    theta = solve_pitch(Geometry.of(whipple.bike), 0.02, 0.05, 0.0)
    assert res.outputs["pitch_rad"][0] == pytest.approx(theta, abs=1e-9)
    zr, zf = whipple.bike.static_normal_loads_N()
    assert res.Fz_rear_N[-1] + res.Fz_front_N[-1] == pytest.approx(zr + zf, rel=2e-2)
    assert res.speed_m_s == pytest.approx(np.full(res.t_s.size, 3.0), abs=1e-6)
    assert np.abs(res.lateral_velocity_m_s).max() < 1e-8  # no lateral slip with ideal contact
    assert set(OUTPUT_DOC) <= set(res.outputs)


def test_fall_at_1_m_s(whipple):
    res = whipple.simulate(1.0, 10.0)
    assert res.status == FELL, res.summary()
    assert 0.2 < res.fall_time_s < 10.0
    assert res.t_s[-1] <= res.fall_time_s + 1e-9
    assert res.message
    assert np.all(np.isfinite(res.roll_rad))


def test_start_beyond_the_roll_limit_is_a_fall_at_t0(whipple):
    res = whipple.simulate(5.0, 1.0, initial={"roll_rad": 1.2})
    assert res.status == FELL and res.fall_time_s == 0.0


# ---- robustness -----------------------------------------------------------------------------------
class _BrokenProfile:
    def speed_m_s(self, t):
        if t > 0.02:
            raise RuntimeError("broken speed profile")
        return 5.0

    def acceleration_m_s2(self, t):
        return 0.0


def test_solver_failure_is_a_status_with_exudyns_message(whipple):
    res = whipple.simulate(_BrokenProfile(), 1.0)
    assert res.status == FAILED
    assert "broken speed profile" in res.message
    assert res.t_s.size >= 1


def test_wall_clock_limit_stops_the_run(tyre_bike):
    res = MultibodyBicycle(tyre_bike, contact="tyre").simulate(10.0, 20.0, max_wall_time_s=0.1)
    assert res.status == FAILED and "wall-clock" in res.message


def test_bad_arguments_raise():
    bike = load_bike("benchmark")
    with pytest.raises(ValueError, match="contact"):
        MultibodyBicycle(bike, contact="magic")
    model = MultibodyBicycle(bike)
    with pytest.raises(ValueError, match="not known"):
        model.simulate(5.0, 1.0, initial={"rol_rad": 0.1})
    with pytest.raises(ValueError, match="rigid"):
        model.simulate(5.0, 1.0, initial={"beta_rad": 0.01})
    with pytest.raises(ValueError, match="duration"):
        model.simulate(5.0, -1.0)


# ---- tyre contact ---------------------------------------------------------------------------------
def test_tyre_mode_smoke_1s(tyre_bike):
    model = MultibodyBicycle(tyre_bike, contact="tyre")
    res = model.simulate(5.0, 1.0, initial={"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2, "beta_rad": 1e-3})
    assert res.status == COMPLETED, res.summary()
    assert res.t_s[-1] == pytest.approx(1.0)
    assert res.beta_rad[0] == pytest.approx(1e-3, abs=1e-12)
    for name in OUTPUT_DOC:
        assert np.all(np.isfinite(res.outputs[name])), name
    assert res.speed_m_s == pytest.approx(np.full(res.t_s.size, 5.0), abs=1e-6)
    zr, zf = tyre_bike.static_normal_loads_N()
    assert np.median(res.Fz_rear_N) == pytest.approx(zr, rel=0.02)
    assert np.median(res.Fz_front_N) == pytest.approx(zf, rel=0.02)
    assert np.abs(res.Fy_front_N).max() > 0.1  # the tyres work
    assert np.abs(res.slip_front_rad).max() > 0


def test_tyre_mode_follows_a_speed_ramp(tyre_bike):
    res = MultibodyBicycle(tyre_bike, contact="tyre", normal_load="static").simulate(
        LinearRamp(4.0, 6.0, 2.0, t_start_s=0.1), 1.5, initial={"roll_rate_rad_s": 0.01})
    assert res.status == COMPLETED, res.summary()
    assert res.speed_m_s[-1] == pytest.approx(6.0, abs=1e-6)
    i = np.searchsorted(res.t_s, 0.6)
    assert res.speed_m_s[i] == pytest.approx(5.0, abs=1e-3)
    assert res.Fz_front_N[i] < tyre_bike.static_normal_loads_N()[1] - 50  # load transfer when accelerating


@pytest.mark.slow
@pytest.mark.parametrize("name", ["benchmark", "racing-hands-on"])
def test_tyre_mode_close_to_reduced_model_at_small_amplitude(name):
    """Sign conventions against the reduced model (same initial state, static loads): the linear
    mechanics and the full multibody mechanics agree at small amplitude (measured: within 2 %)."""
    from bikes.reduced import ReducedBicycle

    bike = load_bike(name)  # both parameter sets are in the repository: a missing one fails
    if bike.rigid:
        bike = bike.with_overrides(k_beta_Nm_rad=K_BETA)
    ini = {"roll_rate_rad_s": 0.005, "steer_rate_rad_s": 0.02}
    red = ReducedBicycle(bike).simulate(15.0, 2.0, initial=ini, output_step_s=0.01)
    mb = MultibodyBicycle(bike, contact="tyre", normal_load="static").simulate(
        15.0, 2.0, output_step_s=0.01,
        initial=dict(ini, yaw_rate_rad_s=0.0, lateral_velocity_m_s=0.0, slip_rear_rad=0.0, slip_front_rad=0.0,
                     camber_rear_rad=0.0, camber_front_rad=0.0))
    for name in ("roll_rad", "steer_rad", "beta_rad", "slip_front_rad", "Fy_front_N"):
        a, b = mb.outputs[name], red.outputs[name]
        assert np.abs(a - b).max() < 0.05 * np.abs(b).max(), name


# ---- the identification itself --------------------------------------------------------------------
def test_one_step_map_recovers_a_known_system():
    from scipy.linalg import expm

    A = np.array([[0, 1, 0], [-25.0, -0.4, 3.0], [0, 0, -7.0]])
    dt = 0.01
    Phi = expm(A * dt)
    runs = []
    for x0 in np.eye(3):
        x = [x0]
        for _ in range(150):
            x.append(Phi @ x[-1])
        runs.append(np.array(x).T)
    lam = identify.eigenvalues_from_runs(runs, dt)
    assert np.sort_complex(lam) == pytest.approx(np.sort_complex(np.linalg.eigvals(A)), abs=1e-9)
    with pytest.raises(ValueError):
        identify.fit_one_step_map([np.ones((3, 1))], dt)
    assert identify.find_crossing(lambda v: v * v - 2.0, 0.0, 3.0, tol=1e-10) == pytest.approx(math.sqrt(2))


def test_tyre_mode_with_rigid_frame_and_dampers():
    bike = load_bike("benchmark").with_overrides(c_delta_Nms_rad=5.0)
    res = MultibodyBicycle(bike, contact="tyre").simulate(8.0, 0.5)
    assert res.status == COMPLETED, res.summary()
    assert np.all(res.beta_rad == 0)
    bike = load_bike("benchmark").with_overrides(k_beta_Nm_rad=K_BETA, c_beta_Nms_rad=2.0, c_delta_Nms_rad=5.0)
    res = MultibodyBicycle(bike, contact="ideal").simulate(8.0, 0.5, initial={"beta_rate_rad_s": 0.1})
    assert res.status == COMPLETED, res.summary()
    assert res.beta_rate_rad_s[0] == pytest.approx(0.1, abs=1e-9)


def test_a_run_restarts_from_its_end_state(tyre_bike):
    """A run can start from another run's end state `states[:, -1]` (e.g. the hysteresis study's
    quasi-static check starts constant-speed rides from states taken during a ramp)."""
    model = MultibodyBicycle(tyre_bike, contact="tyre")
    ini = {"roll_rate_rad_s": 0.02, "steer_rate_rad_s": 0.05}
    full = model.simulate(8.0, 1.0, initial=ini, output_step_s=0.01)
    first = model.simulate(8.0, 0.5, initial=ini, output_step_s=0.01)
    state = {name: float(x) for name, x in zip(first.state_names, first.states[:, -1])}
    second = model.simulate(8.0, 0.5, initial=state, output_step_s=0.01)
    assert second.status == COMPLETED, second.summary()
    for name in ("roll_rad", "steer_rad", "yaw_rate_rad_s", "lateral_velocity_m_s", "slip_front_rad"):
        ref = full.outputs[name][50:]
        assert np.abs(second.outputs[name] - ref).max() < 0.02 * np.abs(ref).max() + 1e-9, name
    with pytest.raises(ValueError, match="pitch"):
        model.simulate(8.0, 0.5, initial=dict(state, pitch_rad=0.1))
    with pytest.raises(ValueError, match="rolling"):
        MultibodyBicycle(load_bike("benchmark")).simulate(5.0, 0.5, initial={"yaw_rate_rad_s": 0.3})
