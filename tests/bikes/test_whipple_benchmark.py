"""Rigid limit of the derived mechanics against Meijaard et al. (2007) (independent reference)."""
import json
from pathlib import Path

import numpy as np
import pytest

from analysis.stability import REDUCED_ANGLES, hopf_points, real_root_crossings
from bikes import load_bike
from bikes.linear import LinearMechanics, whipple_reduction
from bikes.reduced import ReducedBicycle
from tyres import LinearTyre

REF_PATH = Path(__file__).resolve().parents[1] / "data" / "meijaard2007_benchmark.json"
REF = json.loads(REF_PATH.read_text())


@pytest.fixture(scope="module")
def whipple():
    return whipple_reduction(LinearMechanics.of(load_bike("benchmark")))


@pytest.mark.parametrize("name", ["M", "C1", "K0", "K2"])
def test_matrices(whipple, name):
    ours = getattr(whipple, name)
    ref = np.array(REF["matrices"][name])
    scale = np.abs(ref).max()
    assert np.abs(ours - ref).max() <= 1e-9 * scale


@pytest.mark.parametrize("speed", [str(v) for v in range(11)])
def test_eigenvalue_table(whipple, speed):
    entry = REF["eigenvalues"][speed]
    pairs = [complex(re, im) for re, im in entry["pairs"]]
    ref = list(entry["real"]) + pairs + [z.conjugate() for z in pairs]
    ref = np.sort_complex(np.array(ref, complex))
    ours = np.sort_complex(whipple.eigenvalues(float(speed)))
    assert np.abs(ours - ref).max() <= 1e-8 * max(1.0, np.abs(ref).max())


def test_critical_speeds(whipple):
    from analysis.stability import whipple_critical_speeds

    crit = whipple_critical_speeds(whipple)
    assert crit["weave"] == pytest.approx(REF["critical_speeds"]["weave"], abs=1e-8)
    assert crit["capsize"] == pytest.approx(REF["critical_speeds"]["capsize"], abs=1e-8)


def test_stiff_tyre_limit_converges_to_whipple():
    """12-state model: very stiff side-slip, tiny relaxation, stiff frame, no camber twisting torque."""
    bike = load_bike("benchmark").with_overrides({
        "k_beta_Nm_rad": 1e7, "tyres.relaxation_length_alpha_m": 1e-4, "tyres.relaxation_length_gamma_m": 1e-4})
    stiff = LinearTyre(C_falpha_1_rad=13.751e3, C_fgamma_1_rad=0.8594, C_malpha_m_rad=-0.3438,
                       C_mgamma_m_rad=0.0, camber_torque=False)
    model = ReducedBicycle(bike, tyre=stiff)
    speeds = np.linspace(1.0, 10.0, 91)
    weave = [h for h in hopf_points(model.straight_running_jacobian, speeds, REDUCED_ANGLES)
             if h.mode == "weave" and h.stable_above]
    capsize = real_root_crossings(model.straight_running_jacobian, np.linspace(4.5, 10.0, 56))
    assert weave and capsize
    assert weave[0].speed_m_s == pytest.approx(REF["critical_speeds"]["weave"], rel=0.01)
    assert capsize[0] == pytest.approx(REF["critical_speeds"]["capsize"], rel=0.01)
