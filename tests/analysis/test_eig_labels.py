"""`shimmy eig` labels each eigenvalue with the mode of its own eigenvector: checked against the
Whipple benchmark's weave pair and capsize root (Meijaard et al. 2007, tests/data) and against the
paper's wobble and weave pairs of the tyre model (Tomiati et al. 2018, analysis/data)."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from scipy.optimize import brentq

from analysis.paper import paper_targets, special_speeds
from analysis.stability import REDUCED_ANGLES, WHIPPLE_ANGLES, modes
from bikes import load_bike
from bikes.linear import LinearMechanics, whipple_reduction
from bikes.reduced import ReducedBicycle

REF = json.loads((Path(__file__).resolve().parents[1] / "data" / "meijaard2007_benchmark.json").read_text())
SPEEDS = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]  # m/s; below 0.684 m/s the weave pair is still two real roots


def _eig_json(*args):
    r = subprocess.run([sys.executable, "-m", "analysis.cli", "eig", *args, "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def _labelled(out, i, label):
    return [complex(z["re"], z["im"]) for z, lab in zip(out["eigenvalues"][i], out["labels"][i]) if lab == label]


def test_eig_json_labels_the_benchmark_weave_pair_and_capsize_root():
    """Labels follow the eigenvalues they belong to: at every speed of Table 2 the two 'weave' entries are
    the benchmark's complex pair and the one 'capsize' entry is one of its real roots, whatever the order."""
    out = _eig_json("--bike", "benchmark", "--rigid", "--speeds", ",".join(map(str, SPEEDS)))
    for i, v in enumerate(SPEEDS):
        ref = REF["eigenvalues"][str(v)]
        (re, im), = ref["pairs"]
        weave = sorted(_labelled(out, i, "weave"), key=lambda z: z.imag)
        assert len(weave) == 2, (v, out["labels"][i])
        assert weave[1] == pytest.approx(complex(re, im), abs=1e-9) and weave[0] == pytest.approx(complex(re, -im))
        capsize = _labelled(out, i, "capsize")
        assert len(capsize) == 1 and capsize[0].imag == 0, (v, out["labels"][i])
        assert min(abs(capsize[0].real - r) for r in ref["real"]) < 1e-9, (v, capsize, ref["real"])
        assert {m["mode"] for m in out["modes"][i]} == set(out["labels"][i])


def _root(matrix_of, angles, label, v):
    return next(m.eigenvalue for m in modes(matrix_of(v), angles) if m.label == label)


def test_labelled_roots_cross_at_the_benchmark_weave_and_capsize_speeds():
    """Following the labels alone, the weave pair turns stable at the benchmark's weave speed with its
    frequency, and the capsize root turns unstable at its capsize speed (eq. 5.4 of Meijaard 2007)."""
    wm = whipple_reduction(LinearMechanics.of(load_bike("benchmark")))
    crit = REF["critical_speeds"]
    v_weave = brentq(lambda v: _root(wm.state_matrix, WHIPPLE_ANGLES, "weave", v).real, 3.0, 5.0, xtol=1e-12)
    v_capsize = brentq(lambda v: _root(wm.state_matrix, WHIPPLE_ANGLES, "capsize", v).real, 5.0, 7.0, xtol=1e-12)
    assert v_weave == pytest.approx(crit["weave"], abs=1e-8)
    assert _root(wm.state_matrix, WHIPPLE_ANGLES, "weave", v_weave).imag == pytest.approx(
        crit["weave_frequency_rad_s"], abs=1e-8)
    assert v_capsize == pytest.approx(crit["capsize"], abs=1e-8)


@pytest.fixture(scope="module")
def racing():
    return ReducedBicycle(load_bike("racing-hands-on"))


def test_tyre_model_has_one_wobble_and_one_weave_pair(racing):
    """The 12-state model has six oscillating pairs at 15 m/s (weave, wobble, a lateral tyre mode, the
    frame twist...): exactly one is 'wobble' and one 'weave', and 'wobble' is not the 10 Hz tyre pair
    or the 35 Hz twist pair."""
    for v in (5.0, 10.0, 13.5, 15.0, 20.0, 25.0, 30.0):  # below ~2.5 m/s the weave is two real roots
        ms = modes(racing.straight_running_jacobian(v), REDUCED_ANGLES)
        labels = [m.label for m in ms]
        assert labels.count("wobble") == 1 and labels.count("weave") == 1, (v, labels)
        wobble = next(m for m in ms if m.label == "wobble")
        assert 5.0 < wobble.frequency_hz < 9.5, (v, wobble)
        assert labels.count("capsize") <= 1


def test_tyre_model_wobble_and_weave_pairs_cross_at_the_papers_hopf_speeds(racing):
    """The pair labelled wobble loses stability at the paper's wobble Hopf speed with the paper's wobble
    frequency, the pair labelled weave turns stable at the paper's weave Hopf speed (both fitted by the
    calibration: this checks that the label picks the pair the paper means, within the paper's 0.05 m/s)."""
    paper = special_speeds()
    f_wobble = paper_targets()["time_simulations_k_beta_4784_2"]["v14.1"]["frequencies_hz"][1]
    jac = racing.straight_running_jacobian
    v_wo = brentq(lambda v: _root(jac, REDUCED_ANGLES, "wobble", v).real, 12.0, 14.0, xtol=1e-9)
    v_we = brentq(lambda v: _root(jac, REDUCED_ANGLES, "weave", v).real, 13.5, 15.0, xtol=1e-9)
    assert v_wo == pytest.approx(paper["H_wobble_m_s"], abs=0.05)
    assert _root(jac, REDUCED_ANGLES, "wobble", v_wo).imag / (2 * math.pi) == pytest.approx(f_wobble, rel=0.03)
    assert v_we == pytest.approx(paper["H_weave_m_s"], abs=0.05)


def test_eig_text_names_the_mode_next_to_each_eigenvalue():
    r = subprocess.run([sys.executable, "-m", "analysis.cli", "eig", "--bike", "benchmark", "--rigid", "--speeds", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if "v =" in x)
    (re, im), = REF["eigenvalues"]["1"]["pairs"]
    capsize = min(REF["eigenvalues"]["1"]["real"], key=abs)  # the slow real root; the fast one is castering
    assert f"weave {re:+.4f}±{im:.4f}j" in line and f"capsize {capsize:+.4f}" in line, line
