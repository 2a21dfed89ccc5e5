"""Stable cycles from continuation against long time simulations (solve_ivp)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from analysis.continuation import continue_cycles, locate_hopf
from continuation_systems import bautin, stiff_oscillator, van_der_pol


def simulate(system, p, x0, t_end, method, n_last=3):
    """Period (upward zero crossings of x0) and max |x_i| over the last periods."""
    def f(t, x):
        return system.f(x, p)

    def jac(t, x):
        return system.fx(x, p)

    def ev(t, x):
        return x[0]

    ev.direction = 1
    kw = {"jac": jac} if method in ("Radau", "LSODA") else {}
    sol = solve_ivp(f, (0, t_end), x0, method=method, rtol=1e-11, atol=1e-12,
                    events=ev, dense_output=True, **kw)
    te = sol.t_events[0]
    T = np.mean(np.diff(te[-n_last - 1:]))
    tt = np.linspace(te[-n_last - 1], te[-1], 20001)
    xx = sol.sol(tt)
    # refine the maxima with the extremum condition f_i(x) = 0 (dense output)
    amp = []
    for i in range(system.n):
        k = np.argmax(np.abs(xx[i]))
        lo, hi = tt[max(k - 2, 0)], tt[min(k + 2, len(tt) - 1)]
        def g(t, i=i):
            return system.f(sol.sol(t), p)[i]

        try:
            tm = brentq(g, lo, hi, xtol=1e-14)
            amp.append(abs(sol.sol(tm)[i]))
        except ValueError:
            amp.append(abs(xx[i, k]))
    return T, np.array(amp)


@pytest.mark.parametrize("case", ["vdp", "bautin", "stiff"])
def test_cycle_matches_simulation(case):
    if case == "vdp":
        s, p, br = van_der_pol(), [0.5], (-0.2, 0.3)
        target, method = 1.0, "DOP853"
    elif case == "bautin":
        s, p, br = bautin(), [0.2, 1.0, 2.0], (-0.3, 0.4)
        target, method = -0.1, "DOP853"   # stable outer cycle, coexisting with the equilibrium
    else:
        s, p, br = stiff_oscillator(), [1.0, 0.01], (0.5, 1.2)
        target, method = 1.5, "LSODA"     # stiff: relaxation time 0.01
    h = locate_hopf(s, np.zeros(s.n), p, 0, br)
    b = continue_cycles(s, h, bounds=(-1.0, 2.0), h_max=0.1)
    ok = np.nonzero(b.stable)[0]
    k = ok[np.argmin(np.abs(b.parameter[ok] - target))]
    cyc = b.cycle(k)
    # start 5% off the orbit: the transient decays like the leading multiplier
    T_sim, amp_sim = simulate(s, cyc.parameters, cyc.initial_state * 1.05, 15 * cyc.period,
                              method)
    assert abs(T_sim - cyc.period) < 1e-4 * cyc.period
    assert np.max(np.abs(amp_sim / cyc.amplitude - 1)) < 1e-3
