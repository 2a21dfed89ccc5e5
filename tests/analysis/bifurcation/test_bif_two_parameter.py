"""Two-parameter diagram: curves, HH, regions (a small window by default, the full one is slow)."""
import json

import numpy as np
import pytest

from analysis.bifurcation import two_parameter_diagram
from analysis.bifurcation.curves2d import on_polyline


@pytest.fixture(scope="module")
def small(dev_model):
    return two_parameter_diagram(dev_model, (8.0, 22.0), (4400.0, 5200.0), n_slices=3, n_speeds=141,
                                 slice_options={"ntst": 30}, reference_options={"ntst": 40},
                                 progress_bar=False)


def test_curves_and_hh(small):
    names = {c["name"] for c in small.hopf_curves}
    assert {"H_we", "H_wo"} <= names
    assert len(small.hh_points) == 1
    hh = small.hh_points[0]
    # the HH lies on both Hopf curves, and its two frequencies are weave's and wobble's
    for name in ("H_we", "H_wo"):
        c = small.curve(name)
        assert on_polyline(hh["speed_m_s"], hh["k_beta"], c["speed_m_s"], c["k_beta"], tol=2e-3)
    f = hh["frequencies_hz"]
    assert f[0] < 3.0 < f[1]
    types = {(c["type"], c["branch"]) for c in small.cycle_curves}
    assert ("NS", "wobble") in types and ("LPC", "weave") in types
    # NS curves end near the HH (they emanate from it) and below it
    for c in small.cycle_curves:
        if c["type"] == "NS":
            assert np.max(c["k_beta"]) <= hh["k_beta"] + 1.0


def test_regions_classified_from_slices(small):
    r = small.regions
    assert r["codes"].shape == (len(r["k"]), len(r["v"]))
    present = set(int(c) for c in np.unique(r["codes"]))
    assert present <= {0, 1, 2, 3, 4, 5, 6} | set(range(7, 20))
    # the classification at the slices is what the slices say
    for i, s in enumerate(small.slices):
        for j in range(0, len(r["v"]), 20):
            code = s.region_at(float(r["v"][j]))[0]
            assert r["slice_codes"][i, j] == code or code == 0
    # straight running is stable above the wobble Hopf curve at high speed (region 1 there)
    assert small.region_at(17.9, 5150.0) == 1
    assert small.region_at(15.5, 4450.0) == 2


def test_files(tmp_path, small):
    paths = small.save(tmp_path / "fig10.png")
    data = json.loads(paths["json"].read_text())
    assert data["hh_points"] and data["hopf_curves"] and data["cycle_curves"]
    assert paths["figure"].stat().st_size > 10000
    np.load(paths["npz"])


@pytest.mark.slow
def test_full_window(dev_model, tmp_path):
    d = two_parameter_diagram(dev_model, (5.0, 25.0), (3500.0, 6000.0), progress_bar=False)
    assert d.seconds < 300
    present = set(int(c) for c in np.unique(d.regions["codes"]))
    # no region 5 on this bike: wherever there is no attractor an oscillating pair of straight running is
    # unstable (region 4, issue 15.4), checked on the eigenvalues of the Jacobian at the cells coded 4
    assert present == {1, 2, 3, 4, 6}
    r = d.regions
    ii, jj = np.nonzero(r["codes"] == 4)
    for n in np.linspace(0, len(ii) - 1, 7).round().astype(int):
        p = np.array([r["v"][jj[n]], r["k"][ii[n]], 2.0])
        w = np.linalg.eigvals(dev_model.fx(np.zeros(dev_model.n), p))
        assert np.any((w.real > 0) & (np.abs(w.imag) > 1e-6)), (p, w)
    # every slice NS point lies on a traced NS curve
    for s in d.slices:
        for p in s.points_of("NS"):
            c = [c for c in d.cycle_curves if c["type"] == "NS" and c["branch"] == p.branch][0]
            if c["k_beta"][0] <= s.k_beta <= c["k_beta"][-1]:
                assert abs(np.interp(s.k_beta, c["k_beta"], c["speed_m_s"]) - p.speed_m_s) < 2e-3
    d.save(tmp_path / "fig10.png")
