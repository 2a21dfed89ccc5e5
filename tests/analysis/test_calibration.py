"""The calibrated racing bicycle against the paper's linear numbers, and the calibration tool itself."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.calibration import PLAUSIBLE_BOUNDS, achieved_values, calibrate
from analysis.paper import paper_targets
from bikes import load_bike

TARGETS = paper_targets()
ONE = TARGETS["one_parameter_k_beta_4784_2"]


@pytest.fixture(scope="module")
def achieved():
    bike = load_bike("racing-hands-on")
    assert bike.frame_twist.stiffness_Nm_rad == TARGETS["k_beta_Nm_per_rad"]
    return achieved_values(bike)


def test_wobble_hopf_speed_and_frequency(achieved):
    assert achieved["H_wobble_m_s"] == pytest.approx(ONE["H_wobble_m_s"], abs=0.01)
    assert achieved["wobble_frequency_hz"] == pytest.approx(7.75, abs=0.05)


def test_weave_hopf_speed_and_frequency(achieved):
    assert achieved["H_weave_m_s"] == pytest.approx(ONE["H_weave_m_s"], abs=0.01)
    weave_13_5 = TARGETS["time_simulations_k_beta_4784_2"]["v13.5"]["frequency_hz"]
    assert achieved["weave_frequency_13_5_hz"] == pytest.approx(weave_13_5, abs=0.02)


def test_straight_running_unstable_over_the_paper_range(achieved):
    """The paper: the trivial equilibrium is unstable over the whole range 5-25 m/s."""
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(load_bike("racing-hands-on"))
    for v in np.arange(5.0, 25.01, 0.5):
        assert model.eigenvalues(v).real.max() > 0, v


def test_calibrated_values_inside_their_bounds_and_recorded():
    bike = load_bike("racing-hands-on")
    record = json.loads((Path(bike.origin).with_suffix(".calibration.json")).read_text())
    for path, entry in record["free_parameters"].items():
        lo, hi, _ = PLAUSIBLE_BOUNDS[path]
        assert lo <= bike.get(path) <= hi and entry["value"] == pytest.approx(bike.get(path))
        section, attr = path.split(".", 1)
        assert any(k.startswith(section) and "calibrated" in v for k, v in bike.sources.items())


def test_calibration_tool_recovers_a_known_parameter(tmp_path):
    """Perturb the steer damping of the calibrated bike; refitting it alone recovers the original."""
    truth = load_bike("racing-hands-on")
    moved = truth.with_overrides({"rider_arms.steer_damping_Nms_rad": 2.0})
    res = calibrate(moved, free=("rider_arms.steer_damping_Nms_rad",), starts=1, progress=False, prior_weight=0.0,
                    record_nonlinear=False,
                    targets={"H_wobble_m_s": 13.23, "H_weave_m_s": 14.21, "wobble_frequency_hz": 7.75,
                             "weave_frequency_13_5_hz": 0.91})
    damping = truth.rider_arms.steer_damping_Nms_rad
    assert res.values["rider_arms.steer_damping_Nms_rad"] == pytest.approx(damping, rel=0.02)


def test_calibrate_cli_writes_bike_and_record(tmp_path):
    out = tmp_path / "cal.toml"
    r = subprocess.run([sys.executable, "-m", "analysis.cli", "calibrate", "--bike", "racing-hands-on",
                        "--free", "rider_arms.steer_damping_Nms_rad", "--starts", "1", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert load_bike(out).name == "cal"
    record = json.loads(out.with_suffix(".calibration.json").read_text())
    assert {"targets", "achieved", "differences", "on_bound", "run_time_s", "free_parameters"} <= set(record)
    bad = subprocess.run([sys.executable, "-m", "analysis.cli", "calibrate", "--free", "nope.x", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "no plausible bound" in bad.stderr


@pytest.fixture(scope="module")
def nonlinear():
    from analysis.calibration import nonlinear_points

    return nonlinear_points(load_bike("racing-hands-on"))


def test_neimark_sacker_of_the_wobble_cycle(nonlinear):
    assert nonlinear["NS_wobble_m_s"] == pytest.approx(ONE["NS_wobble_m_s"], abs=0.05)


def test_neimark_sacker_of_the_weave_cycle(nonlinear):
    assert nonlinear["NS_weave_m_s"] == pytest.approx(ONE["NS_weave_m_s"], abs=0.05)


def test_fold_of_the_weave_cycle(nonlinear):
    assert nonlinear["LPC_weave_m_s"] == pytest.approx(ONE["LPC_weave_m_s"], abs=0.05)


def test_order_of_special_points_as_in_the_paper(nonlinear, achieved):
    """LPC_we < H_wo < NS_we < H_we and NS_we < NS_wo (section 3.2, Figure 8)."""
    assert nonlinear["LPC_weave_m_s"] < achieved["H_wobble_m_s"] < nonlinear["NS_weave_m_s"] < achieved["H_weave_m_s"]
    assert nonlinear["NS_weave_m_s"] < nonlinear["NS_wobble_m_s"]


SIMS = TARGETS["time_simulations_k_beta_4784_2"]


SETTLE_S = 500.0  # long enough to settle at 14.1 m/s, see below (the reduced model: ~1 s a run)
TORUS_SPEED = 14.18  # inside our (NS_weave, NS_wobble) = (14.122, 14.241) m/s


@pytest.fixture(scope="module")
def regimes():
    """Regime of the default bicycle at the paper's three speeds (Figures 5-7) and inside our torus
    window, from a small and a large kick (the attractor must not depend on it): {speed: [classification,
    ...]}. SETTLE_S: at 14.1 m/s the small kick's wobble-band (4-15 Hz) steer envelope is 0.98 deg at
    100 s, 0.07 at 200 s, 0.004 at 300 s and 1e-4 deg (the weave cycle's own content) from 500 s on; a
    200 s run still shows the decaying wobble over its last 40 %."""
    from analysis.regimes import classify
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(load_bike("racing-hands-on"))
    out = {}
    for v in (13.5, 14.1, TORUS_SPEED, 15.0):
        out[v] = [classify(model.simulate(v, SETTLE_S, initial=kick)) for kick in (
            {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}, {"roll_rate_rad_s": 0.5, "steer_rate_rad_s": 1.0})]
    return out


TORUS_AT_14_1_NOT_REPRODUCED = (
    "settles on the weave cycle alone: 14.1 m/s lies below our NS_weave 14.122 m/s, where the torus is born "
    "(the paper's own NS_weave, 14.11 m/s, is also above 14.1: its 14.1 m/s torus sits at its own boundary). "
    "From the small kick the wobble-band steer envelope decays 0.98 deg (100 s) -> 0.07 (200 s) -> 0.004 "
    "(300 s) -> 1e-4 deg from 500 s on (about -0.028 1/s, the slowly damped wobble close to NS_weave); at "
    "14.13 and 14.15 m/s it settles at 0.37 and 0.69 deg (the torus). Inside (NS_weave, NS_wobble) the "
    "torus is reproduced, see test_torus_inside_the_neimark_sacker_window")


@pytest.mark.parametrize("v, paper", [
    (13.5, "weave"),
    pytest.param(14.1, "weave+wobble", marks=pytest.mark.xfail(strict=True, reason=TORUS_AT_14_1_NOT_REPRODUCED)),
    (15.0, "wobble")])
def test_regimes_at_the_paper_speeds(regimes, v, paper):
    """Section 3.1: stable weave at 13.5 m/s, weave + wobble (torus) at 14.1, wobble at 15 m/s, reached
    from either kick and settled (no band still decaying), with the paper's frequencies within 3 %."""
    for reg in regimes[v]:
        assert reg.regime == paper and reg.decaying == (), (v, reg.regime, reg.frequencies_hz, reg.message)
        if v == 14.1:
            assert reg.weave_frequency_hz == pytest.approx(SIMS["v14.1"]["frequencies_hz"][0], rel=0.03), v
        if "wobble" in paper:
            f = SIMS["v15.0"]["frequency_hz"] if v == 15.0 else SIMS["v14.1"]["frequencies_hz"][1]
            assert reg.wobble_frequency_hz == pytest.approx(f, rel=0.03), v


def test_14_1_settles_on_the_weave_cycle(regimes):
    """What our bicycle does at 14.1 m/s instead of the paper's torus: the weave cycle at the paper's
    14.1 m/s weave frequency, the wobble gone below its floor (not merely dropped as decaying)."""
    for reg in regimes[14.1]:
        assert reg.regime == "weave" and reg.decaying == (), (reg.regime, reg.message)
        assert reg.weave_frequency_hz == pytest.approx(SIMS["v14.1"]["frequencies_hz"][0], rel=0.03)


def test_torus_inside_the_neimark_sacker_window(regimes, nonlinear):
    """The paper's torus (weave + wobble, 0.93 + 7.75 Hz) exists on our bicycle between its own NS_weave
    and NS_wobble, from either kick, settled, with the paper's 14.1 m/s frequencies within 3 %."""
    assert nonlinear["NS_weave_m_s"] < TORUS_SPEED < nonlinear["NS_wobble_m_s"]
    weave_hz, wobble_hz = SIMS["v14.1"]["frequencies_hz"]
    for reg in regimes[TORUS_SPEED]:
        assert reg.regime == "weave+wobble" and reg.decaying == (), (reg.regime, reg.message)
        assert reg.weave_frequency_hz == pytest.approx(weave_hz, rel=0.03)
        assert reg.wobble_frequency_hz == pytest.approx(wobble_hz, rel=0.03)


@pytest.mark.xfail(strict=True, reason=(
    "measured 0.874 Hz against the paper's 0.91 (-4.0 %): the weave cycle at 13.5 m/s is large (roll rate "
    "+-170 deg/s, steer +-6.4 deg) and the tyre saturation lowers its frequency below the linear weave "
    "frequency at 13.5 m/s (0.899 Hz, fitted); meeting it needs the cycle frequency in the calibration loop"))
def test_weave_cycle_frequency_at_13_5(regimes):
    for reg in regimes[13.5]:
        assert reg.weave_frequency_hz == pytest.approx(SIMS["v13.5"]["frequency_hz"], rel=0.03)


def test_weave_at_13_5_has_roll_rate_leading_and_larger(regimes):
    """Figure 5: roll and yaw rates 90 deg apart, roll-rate amplitude larger than yaw-rate."""
    for reg in regimes[13.5]:
        assert abs(abs(reg.phase_roll_vs_yaw_rate_deg) - 90.0) <= 20.0, reg.phase_roll_vs_yaw_rate_deg
        assert reg.amplitudes["roll_rate_deg_s"] > reg.amplitudes["yaw_rate_deg_s"]


def test_wobble_at_15_has_yaw_rate_larger_than_roll_rate(regimes):
    """Figure 7: the yaw-rate amplitude exceeds the roll-rate amplitude during wobble."""
    for reg in regimes[15.0]:
        assert reg.amplitudes["yaw_rate_deg_s"] > reg.amplitudes["roll_rate_deg_s"]


@pytest.mark.slow
def test_calibrate_reproduces_the_shipped_bicycle_from_its_record(tmp_path):
    """The issue's 'done when': `shimmy calibrate --from-record` re-runs the recorded fit (both
    stages, ~15-30 min) and lands on the shipped parameters."""
    shipped = load_bike("racing-hands-on")
    record = Path(shipped.origin).with_suffix(".calibration.json")
    out = tmp_path / "again.toml"
    r = subprocess.run([sys.executable, "-m", "analysis.cli", "calibrate", "--from-record", str(record),
                        "--out", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    again = load_bike(str(out))
    for path, entry in json.loads(record.read_text())["free_parameters"].items():
        width = entry["upper"] - entry["lower"]
        assert again.get(path) == pytest.approx(shipped.get(path), abs=1e-3 * width), path


def _wobble_onset(**overrides):
    from analysis.stability import REDUCED_ANGLES, hopf_points
    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(load_bike("racing-hands-on", overrides or None))
    pts = hopf_points(model.straight_running_jacobian, np.arange(5.0, 30.0, 0.25), REDUCED_ANGLES)
    # no wobble Hopf point at all (the damper removed wobble) counts as an onset at infinite speed
    return min((p.speed_m_s for p in pts if p.mode == "wobble" and not p.stable_above), default=float("inf"))


@pytest.mark.parametrize("overrides", [{"k_beta_Nm_rad": 5100.0}, {"c_delta_Nms_rad": 0.1}, {"tyre_scale": 0.97}],
                         ids=["stiffer frame", "steering damper", "softer tyre"])
def test_sensitivity_directions_as_in_the_paper(overrides):
    """Sections 3.3-4: a stiffer frame, more steering damping or a less structured tyre (scale < 1: the
    curves shift down in (v, k_beta)) all move the wobble onset to a higher speed."""
    assert _wobble_onset(**overrides) > _wobble_onset() + 0.05


@pytest.mark.xfail(strict=True, reason=(
    "measured |phase| 147 deg against the paper's 180 (antiphase) at 15 m/s: the roll-rate component of the "
    "wobble is small (7.5 against 22 deg/s yaw rate) and leads the antiphase by ~33 deg"))
def test_wobble_at_15_roll_and_yaw_rate_in_antiphase(regimes):
    for reg in regimes[15.0]:
        assert abs(abs(reg.phase_roll_vs_yaw_rate_deg) - 180.0) <= 20.0


@pytest.mark.xfail(strict=True, reason=(
    "measured 0.80 g at the rear-frame IMU near the head tube during the 15 m/s wobble against the paper's 5-10 g. "
    "The reduced model's mechanics are linear, so its cycle amplitude is proportional to the tyre saturation "
    "(A1..A4 x2 gives exactly 2x): 5 g would need every saturation x6 (Fy/Fz up to 3.7), not a plausible tyre; "
    "the gap lies in the structure (a wobble cycle 6x larger at the rear frame), see docs/calibration.md"))
def test_lateral_acceleration_during_wobble_5_to_10_g(regimes):
    for reg in regimes[15.0]:
        assert 5.0 <= reg.amplitudes["lateral_acceleration_g"] <= 10.0
