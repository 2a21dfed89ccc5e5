"""Hopf curves in two parameters: closed-form locus, double-Hopf and Bautin points."""
import numpy as np
import pytest

from analysis.continuation import continue_hopf_curve, locate_hopf
from continuation_systems import (bautin, bogdanov_takens, double_hopf, double_hopf_coupled,
                                  hopf_curve_system)


def test_hopf_locus_parabola():
    s = hopf_curve_system()
    h = locate_hopf(s, np.zeros(3), [0.0, 0.5, 2.0], 0, (-1.0, 0.5))
    assert abs(h.parameter + 0.25) < 1e-10
    c = continue_hopf_curve(s, h, None, None, (0, 1), bounds1=(-2, 1), bounds2=(-1, 1),
                            h_max=0.1)
    assert len(c) > 20
    assert np.max(np.abs(c.p1 + c.p2**2)) < 1e-10       # mu = p1 + p2^2 = 0
    assert np.max(np.abs(c.omega - 2.0)) < 1e-10
    assert c.p2.min() < -0.9 and c.p2.max() > 0.9         # traced both ways to the bounds
    assert np.all(np.diff(c.p2) > 0)                      # ordered along the curve
    assert c.special_points == []
    assert np.all(c.lyapunov < 0)


@pytest.mark.parametrize("which", ["first", "second"])
def test_double_hopf_point(which):
    s = double_hopf()
    w1, w2 = 1.0, np.sqrt(2.0)
    if which == "first":       # mu1 = p1 = 0, the other pair crosses at p2 = 0
        h = locate_hopf(s, np.zeros(4), [0.0, 0.5, w1, w2], 0, (-0.3, 0.2), omega_guess=w1)
    else:                      # mu2 = p2 - p1 = 0
        h = locate_hopf(s, np.zeros(4), [0.3, 0.0, w1, w2], 1, (0.1, 0.6), omega_guess=w2)
    c = continue_hopf_curve(s, h, None, None, (0, 1), bounds1=(-1, 1), bounds2=(-1, 1),
                            h_max=0.1)
    hh = [sp for sp in c.special_points if sp.type == "HH"]
    assert len(hh) == 1 and hh[0].located
    assert abs(hh[0].parameters[0]) < 1e-8 and abs(hh[0].parameters[1]) < 1e-8
    assert {round(hh[0].info["omega"], 8), round(hh[0].info["omega2"], 8)} == \
        {round(w1, 8), round(w2, 8)}
    assert len(c.special_points) == 1


def test_generalised_hopf_on_bautin():
    # l1 changes sign with c: GH at (mu, c) = (0, 0)
    s = bautin()
    h = locate_hopf(s, np.zeros(2), [0.0, -0.5, 2.0], 0, (-0.3, 0.2))
    assert h.criticality == "supercritical"
    c = continue_hopf_curve(s, h, None, None, (0, 1), bounds1=(-1, 1), bounds2=(-1, 1),
                            h_max=0.2)
    gh = [sp for sp in c.special_points if sp.type == "GH"]
    assert len(gh) == 1
    assert abs(gh[0].parameters[1]) < 1e-6 and abs(gh[0].parameters[0]) < 1e-10


def test_double_hopf_normal_form():
    s = double_hopf_coupled()
    c12, c21 = 0.7, -1.3
    h = locate_hopf(s, np.zeros(4), [0.0, 0.5, 1.0, np.sqrt(2.0), c12, c21], 0, (-0.3, 0.2),
                    omega_guess=1.0)
    c = continue_hopf_curve(s, h, None, None, (0, 1), bounds1=(-1, 1), bounds2=(-1, 1), h_max=0.1)
    hh = [sp for sp in c.special_points if sp.type == "HH"]
    assert len(hh) == 1
    nf = hh[0].info["normal_form"]
    # the first pair is the one the curve was started on (w1 = 1)
    assert nf["p11"] == pytest.approx(-2.0, abs=1e-6) and nf["p22"] == pytest.approx(-2.0, abs=1e-6)
    assert nf["p12"] == pytest.approx(2 * c12, abs=1e-6) and nf["p21"] == pytest.approx(2 * c21, abs=1e-6)
    assert nf["theta"] == pytest.approx(-c12, abs=1e-6) and nf["delta"] == pytest.approx(-c21, abs=1e-6)


def test_hopf_curve_ends_at_bogdanov_takens():
    s = bogdanov_takens()
    a, b = 1.0, 2.0
    from analysis.continuation.hopf import hopf_point_at
    h = hopf_point_at(s, np.zeros(2), [0.0, -0.5, a, b], 0, np.sqrt(0.5))
    c = continue_hopf_curve(s, h, None, None, (0, 1), bounds1=(-1, 1), bounds2=(-1, 1), h_max=0.05)
    ends = {e.type: e for e in c.ends if e is not None}
    assert set(ends) == {"BT", "EP"}
    bt = ends["BT"]
    assert abs(bt.parameters[0]) < 1e-9 and abs(bt.parameters[1]) < 1e-8
    assert bt.info["normal_form"]["a"] == pytest.approx(a, abs=1e-6)
    assert bt.info["normal_form"]["b"] == pytest.approx(b, abs=1e-6)
    assert ends["EP"].parameters[1] == pytest.approx(-1.0, abs=1e-9)
    assert np.max(np.abs(c.p1)) < 1e-10 and np.max(np.abs(c.omega ** 2 + c.p2)) < 1e-9
