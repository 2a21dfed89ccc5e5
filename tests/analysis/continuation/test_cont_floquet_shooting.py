"""Collocation (condensed) Floquet multipliers against shooting with variational equations."""
import numpy as np
import pytest

from analysis.continuation import continue_cycles, locate_hopf, monodromy_by_shooting
from continuation_systems import stiff_oscillator, two_oscillators, van_der_pol


@pytest.mark.parametrize("case", ["vdp", "two_oscillators", "stiff"])
def test_multipliers_match_shooting(case):
    ntst = 40
    if case == "vdp":
        s, p, br, og = van_der_pol(), [0.5], (-0.2, 0.3), None
    elif case == "two_oscillators":
        s, p, br, og = two_oscillators(), [0.3, -0.2, 1.0, 1.0, np.sqrt(2)], (-0.4, 0.5), 1.0
    else:
        s, p, br, og = stiff_oscillator(), [1.0, 0.01], (0.5, 1.2), None
        ntst = 80   # h/tau ~ 10 with 40 intervals: Gauss collocation loses its superconvergence
    h = locate_hopf(s, np.zeros(s.n), p, 0, br, omega_guess=og)
    b = continue_cycles(s, h, ntst=ntst, bounds=(-1.0, 1.6), h_max=0.1, max_steps=40)
    for k in (len(b) // 2, len(b) - 1):
        cyc = b.cycle(k)
        sh = monodromy_by_shooting(s, cyc.initial_state, cyc.period, cyc.parameters)
        # orbit closes under independent integration
        assert np.max(np.abs(sh.x_end - cyc.initial_state)) < 1e-7
        mu_c = b.multipliers[k]
        # match each shooting multiplier with the nearest collocation one (relative to its size:
        # the two-oscillator orbits reach |mu| ~ 5e3)
        d = [np.min(np.abs(mu_c - m)) / max(1.0, abs(m)) for m in sh.multipliers]
        assert max(d) < 1e-6, (case, k, mu_c, sh.multipliers)
        assert abs(mu_c[0] - 1) < 1e-6
