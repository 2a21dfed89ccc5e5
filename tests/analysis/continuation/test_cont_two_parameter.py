"""LPC and NS curves by minimally augmented defining systems, against closed forms."""
import numpy as np
import pytest

from analysis.continuation import continue_cycle_bifurcation_curve, continue_cycles, locate_hopf
from continuation_systems import bautin, bautin_twisted, torus_test, two_oscillators


def _lpc(system, p):
    h = locate_hopf(system, np.zeros(2), p, 0, (-0.3, 0.4))
    return continue_cycles(system, h, bounds=(-1.0, 0.5), h_max=0.1).special("LPC")[0]


def test_lpc_curve_spans_the_box():
    s = bautin()
    c = continue_cycle_bifurcation_curve(s, _lpc(s, [0.2, 1.0, 2.0]), 1, bounds1=(-1.0, 0.5),
                                         bounds2=(0.4, 2.0), h_max=0.1)
    assert np.max(np.abs(c.parameter + c.second ** 2 / 4)) < 1e-9        # mu = -c^2/4
    assert np.max(np.abs(c.amplitude[:, 0] ** 2 - c.second / 2)) < 1e-9  # r^2 = c/2
    # both ends are located on the edge c = 0.4 and c = 2 of the box
    assert [e.type for e in c.ends] == ["EP", "EP"]
    assert sorted(e.info["second_parameter"] for e in c.ends) == pytest.approx([0.4, 2.0], abs=1e-9)
    assert c.second[0] == pytest.approx(0.4, abs=1e-9) and c.second[-1] == pytest.approx(2.0, abs=1e-9)


@pytest.mark.parametrize("c0, w, e", [(1.0, 2.0, 0.5), (1.0, 2.0, -0.7), (1.5, 1.0, 0.3)])
def test_fold_normal_form_coefficient(c0, w, e):
    """r' = r(mu + c r^2 - r^4), theta' = w + e r^2: at the fold r0^2 = c/2 the radial
    dynamics rho' = g''(r0) rho^2 / 2 along v (v_r = -theta'_0 / (2 e r0)) give
    b = c (w + e c/2) / e in the normalisation dtau/dt = 1 - xi."""
    s = bautin_twisted()
    c = continue_cycle_bifurcation_curve(s, _lpc(s, [0.2, c0, w, e]), 1, bounds1=(-1.0, 0.5),
                                         bounds2=(0.4, 2.0), h_max=0.1)
    b = np.array([z["b"] for z in c.coefficients])
    exact = c.second * (w + e * c.second / 2) / e
    assert np.max(np.abs(b - exact) / np.abs(exact)) < 1e-7
    assert not c.special_points                      # no CPC, no R1: b and int <phi*, w> keep their signs


def test_ns_curve_ends_at_the_double_hopf_point():
    s = two_oscillators()
    a = 1.5
    h = locate_hopf(s, np.zeros(4), [0.3, -0.2, a, 1.0, np.sqrt(2)], 0, (-0.4, 0.5), omega_guess=1.0)
    ns = continue_cycles(s, h, bounds=(-1.0, 0.5), h_max=0.1).special("NS")[0]
    c = continue_cycle_bifurcation_curve(s, ns, 1, bounds1=(-1.0, 0.5), bounds2=(-0.6, 0.2), h_max=0.1)
    assert np.max(np.abs(c.parameter + c.second / a)) < 1e-9             # mu2 + a mu1 = 0
    assert np.max(c.unit_circle_error) < 1e-9
    ends = {e.type: e for e in c.ends}
    assert set(ends) == {"EP", "HH"}
    # the orbit shrinks to the equilibrium at mu1 = mu2 = 0 (where both Hopf curves cross)
    assert abs(ends["HH"].parameter) < 1e-8 and abs(ends["HH"].info["second_parameter"]) < 1e-8
    # the NS angle is 2 pi w2 / w1 (mod 2 pi) all along; Re d = -2/T for r2' = r2(... - r2^2)
    assert np.max(np.abs(c.angle - (2 * np.pi * (np.sqrt(2) - 1)))) < 1e-9
    assert np.max(np.abs(c.normal_form + 2 / (2 * np.pi))) < 1e-7


def test_ns_curve_resonances_and_chenciner_point():
    """theta = 2 pi (w2 + s mu1)/w1 along mu2 = -a mu1 and Re d = 2 (mu1 - c0)/T: R4, R3, R2,
    R1 and CH at known mu1; the uncoupled pair passes through -1 and +1 (semisimple), so the
    curve does not end there."""
    s = torus_test()
    a, c0 = 1.5, 0.6
    h = locate_hopf(s, np.zeros(4), [0.3, -0.2, a, 1.0, 0.2, 1.0, c0], 0, (-0.4, 0.5), omega_guess=1.0)
    ns = continue_cycles(s, h, bounds=(-1.0, 1.2), h_max=0.1).special("NS")[0]
    c = continue_cycle_bifurcation_curve(s, ns, 1, bounds1=(0.02, 1.0), bounds2=(-2.0, 0.2), h_max=0.05,
                                         max_steps=400)
    found = sorted((z.type, round(z.parameter, 6)) for z in c.special_points)
    assert found == [("CH", 0.6), ("R1", 0.8), ("R2", 0.3), ("R3", 0.133333), ("R3", 0.466667),
                     ("R4", 0.05), ("R4", 0.55)]
    for z in c.special_points:
        assert z.located
        if z.type in ("R1", "R2"):
            assert z.info["defective"] is False
    ch = [z for z in c.special_points if z.type == "CH"][0]
    assert abs(ch.parameter - c0) < 1e-6
    assert np.max(np.abs(c.normal_form - 2 * (c.parameter - c0) / (2 * np.pi))) < 1e-6
    assert [e.type for e in c.ends] == ["EP", "EP"]
