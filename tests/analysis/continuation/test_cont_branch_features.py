"""Branch points of cycles, restarts from special points, mesh adaptation, scaling."""
import numpy as np

from analysis.continuation import continue_cycles, locate_hopf, monodromy_by_shooting
from continuation_systems import bautin, pitchfork_of_cycles, van_der_pol


def test_branch_point_of_cycles():
    s = pitchfork_of_cycles()
    h = locate_hopf(s, np.zeros(3), [0.1, 0.3, 2.0], 0, (-0.2, 0.2))
    b = continue_cycles(s, h, bounds=(-1, 0.8), h_max=0.1)
    assert [sp.type for sp in b.special_points] == ["BPC"]
    bpc = b.special_points[0]
    assert bpc.located and abs(bpc.parameter - 0.3) < 1e-6
    assert np.sort(np.abs(bpc.multipliers[1:] - 1))[0] < 1e-7


def test_restart_from_fold_both_ways():
    s = bautin()
    h = locate_hopf(s, np.zeros(2), [0.2, 1.0, 2.0], 0, (-0.3, 0.4))
    b = continue_cycles(s, h, bounds=(-1.0, 0.5), h_max=0.1)
    lpc = b.special("LPC")[0]
    up = continue_cycles(s, lpc, direction=1, bounds=(-1.0, 0.5), h_max=0.1, max_steps=15)
    down = continue_cycles(s, lpc, direction=-1, bounds=(-1.0, 0.5), h_max=0.1, max_steps=30)
    r2_up, r2_down = up.amplitude[1:, 0] ** 2, down.amplitude[1:, 0] ** 2
    assert np.all(r2_up > 0.5) and np.all(r2_down < 0.5)
    assert up.stable[1:].all() and not down.stable[1:].any()
    assert up.special_points == []
    # the inner branch runs back into the Hopf point at mu = 0 and stops there
    assert [sp.type for sp in down.special_points] == ["H"]
    assert abs(down.special_points[0].parameter) < 1e-6
    assert "Hopf" in down.stop_reason
    # the outer branch obeys mu = r^4 - c r^2
    assert np.max(np.abs(up.parameter - (up.amplitude[:, 0] ** 4 - up.amplitude[:, 0] ** 2))) < 1e-9


def test_mesh_adaptation_improves_relaxation_cycle():
    s = van_der_pol()
    h = locate_hopf(s, np.zeros(2), [0.5], 0, (-0.2, 0.3))
    err = {}
    for ad in (0, 5):
        b = continue_cycles(s, h, ntst=30, bounds=(-1, 4.0), h_max=0.3, adapt_mesh=ad)
        cyc = b.cycle(len(b) - 1)
        assert cyc.parameter > 3.5
        sh = monodromy_by_shooting(s, cyc.initial_state, cyc.period, cyc.parameters)
        err[ad] = np.max(np.abs(sh.x_end - cyc.initial_state))
        if ad:
            h_j = np.diff(cyc.mesh)
            assert h_j.max() / h_j.min() > 3
    assert err[5] < 0.1 * err[0]


def test_state_and_parameter_scaling_keep_results():
    s = bautin()
    h = locate_hopf(s, np.zeros(2), [0.2, 1.0, 2.0], 0, (-0.3, 0.4))
    b = continue_cycles(s, h, bounds=(-1.0, 0.5), h_max=0.1, parameter_scale=0.5,
                        state_scale=[2.0, 2.0], period_scale=10.0)
    lpc = b.special("LPC")
    assert len(lpc) == 1 and abs(lpc[0].parameter + 0.25) < 1e-6
    assert lpc[0].info["scales"]["parameter"] == 0.5


def test_branch_switching_at_a_branch_point_of_cycles():
    """z' = (mu - m0) z - z^3 on the Hopf cycle: the branches through the BPC at mu = m0 carry
    z = +-sqrt(mu - m0)."""
    from analysis.continuation.branch_switching import branch_switch_starts

    s = pitchfork_of_cycles()
    h = locate_hopf(s, np.zeros(3), [0.1, 0.3, 2.0], 0, (-0.2, 0.2))
    bpc = continue_cycles(s, h, bounds=(-1, 0.8), h_max=0.1).special("BPC")[0]
    starts = branch_switch_starts(s, bpc)
    assert len(starts) == 2
    signs = []
    for st in starts:
        b = continue_cycles(s, st, bounds=(-1, 0.8), h_max=0.1)
        z = np.where(np.abs(b.x_max[:, 2]) > np.abs(b.x_min[:, 2]), b.x_max[:, 2], b.x_min[:, 2])
        assert b.parameter.min() > 0.3 and b.parameter.max() > 0.75
        assert np.max(np.abs(z ** 2 - (b.parameter - 0.3))) < 1e-8
        signs.append(np.sign(z[-1]))
    assert sorted(signs) == [-1.0, 1.0]


def test_branch_switching_at_period_doubling():
    """mobius_pd: the doubled orbit (period 2T) has rho^2 + z^2 = mu / k for mu > 0."""
    from analysis.continuation import cycle_from_samples
    from analysis.continuation.branch_switching import branch_switch_starts
    from continuation_systems import mobius_pd

    s = mobius_pd()
    k = 0.5
    t = np.linspace(0, np.pi, 201)
    guess = cycle_from_samples(t, np.array([np.cos(2 * t), np.sin(2 * t), 0 * t]), [-0.3, 1.0, 2.0, k], 0)
    pd = continue_cycles(s, guess, bounds=(-1.0, 0.4), h_max=0.1).special("PD")[0]
    (start,) = branch_switch_starts(s, pd)
    b = continue_cycles(s, start, bounds=(-1.0, 0.4), h_max=0.1)
    assert np.max(np.abs(b.period - 2 * np.pi)) < 1e-8              # twice T = pi
    assert b.parameter.min() < 1e-3 and b.parameter.max() > 0.35
    assert np.max(np.abs(b.amplitude[:, 2] ** 2 - b.parameter / k)) < 1e-8
