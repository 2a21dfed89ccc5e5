"""Independent checks of the bicycle diagrams: time simulation of a stable cycle, Hopf curve
through the one-parameter Hopf speed, NS curve through the one-parameter NS speed."""
import numpy as np
import pytest

from analysis.continuation import continue_hopf_curve


def _period_and_amplitude(t, x, n_last=20):
    """Mean period between the last upward zero crossings of x (linear interpolation) and max |x|
    over those periods."""
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    tc = tc[-(n_last + 1):]
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    sel = t >= tc[0]
    # sampled extremum: with >= 400 samples a period its relative error is below 3e-5
    return period, float(np.max(np.abs(x[sel])))


@pytest.mark.parametrize("label, v_target, duration", [("wobble", 15.5, 12.0)])
def test_stable_cycle_matches_long_simulation(dev_model, dev_diagram, label, v_target, duration):
    b = dev_diagram.branch(label).branch
    ok = np.nonzero(b.stable)[0]
    k = int(ok[np.argmin(np.abs(b.parameter[ok] - v_target))])
    cyc = b.cycle(k)
    v = cyc.parameter
    x0 = cyc.initial_state
    res = dev_model.simulate(v, duration, initial=dict(zip(dev_model.state_names, x0)),
                             output_step_s=2e-4, rtol=1e-11, atol=1e-13)
    assert res.success, res.message
    steer = res.states[6]
    T_sim, a_sim = _period_and_amplitude(res.t_s, steer)
    assert abs(T_sim - cyc.period) / cyc.period < 1e-4
    assert abs(a_sim - b.amplitude[k, 6]) / b.amplitude[k, 6] < 1e-3
    # and the orbit stays on the cycle: amplitude of the last periods equals that of the first
    n = int(round(cyc.period / 2e-4))
    assert abs(np.max(np.abs(steer[-3 * n:])) - np.max(np.abs(steer[:3 * n]))) < 1e-3 * b.amplitude[k, 6]


def test_hopf_curve_passes_through_the_hopf_speed(dev_model, dev_diagram):
    for h in dev_diagram.hopf:
        hc = continue_hopf_curve(dev_model, h.point, None, None, (0, 1), bounds1=(5, 25),
                                 bounds2=(h.point.parameters[1] - 300, h.point.parameters[1] + 300),
                                 scales=(1.0, 1000.0), max_steps=60, h_max=0.05)
        k0 = h.point.parameters[1]
        assert hc.p2.min() < k0 < hc.p2.max()          # the curve crosses the slice k_beta = k0
        d = np.hypot(hc.p1 - h.speed_m_s, (hc.p2 - k0) / 1000.0)
        assert d.min() < 1e-8                           # ... at the one-parameter Hopf speed
        # at k0 the curve's speed (interpolated along the crossing segment) matches too
        i = int(np.nonzero(np.diff(np.sign(hc.p2 - k0 + 1e-9)))[0][0])
        w = (k0 - hc.p2[i]) / (hc.p2[i + 1] - hc.p2[i])
        assert abs(hc.p1[i] + w * (hc.p1[i + 1] - hc.p1[i]) - h.speed_m_s) < 1e-3
        # frequencies along the curve are those of the same mode
        assert np.allclose(hc.omega[np.argmin(d)], h.point.omega, rtol=1e-8)


def test_ns_curve_passes_through_the_ns_speed(dev_model, dev_diagram):
    from analysis.continuation import continue_cycle_bifurcation_curve

    ns = dev_diagram.point("NS_wo")
    k0 = ns.special.parameters[1]
    bc = continue_cycle_bifurcation_curve(dev_model, ns.special, 1, bounds1=(5.0, 25.0),
                                          bounds2=(k0 - 100.0, k0 + 1e3), parameter_scales=(1.0, 1000.0),
                                          direction=-1, h_max=0.2)
    assert bc.ends[-1].type == "EP" and bc.second[-1] == pytest.approx(k0 - 100.0, abs=1e-6)
    assert abs(bc.parameter[0] - ns.speed_m_s) < 1e-9
    # each point is a genuine NS: a complex multiplier pair on the unit circle
    assert np.max(bc.unit_circle_error) < 1e-6
    for mu in bc.multipliers[1:]:
        c = mu[1:][np.abs(mu[1:].imag) > 1e-6]
        assert np.min(np.abs(np.abs(c) - 1.0)) < 1e-6
    # independent: a fresh one-parameter diagram at k0 - 100 finds the NS where the curve ends
    from analysis.bifurcation import one_parameter_diagram

    d = one_parameter_diagram(dev_model, (5.0, 25.0), k_beta=k0 - 100.0, ntst=40, progress=False)
    assert abs(d.point("NS_wo").speed_m_s - bc.parameter[-1]) < 1e-6
