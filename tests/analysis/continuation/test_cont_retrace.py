"""An LPC curve that turns at a cusp (CPC) into its own mirror image ends there; a generic cusp,
whose two branches part, goes on (analysis.continuation.two_parameter.retrace_cut)."""
from types import SimpleNamespace

import numpy as np

from analysis.continuation.two_parameter import retrace_cut


def _states(points):
    return [SimpleNamespace(p2d=np.array(p, float)) for p in points]


def _cusp_track(sign_after: float, n: int = 12):
    """(v, k_beta) along the branch k = 3600 + 40 * x^1.5, v = 14 - 0.2 x, x from 1 down to 0 (the
    cusp), then back out along k = 3600 + sign_after * 40 * x^1.5."""
    x_in = np.linspace(1.0, 0.0, n)
    x_out = np.linspace(0.0, 1.0, n)[1:]
    pre = [(14 - 0.2 * x, 3600 + 40 * x ** 1.5) for x in x_in]
    post = [(14 - 0.2 * x, 3600 + sign_after * 40 * x ** 1.5) for x in x_out]
    return pre, post


def test_a_curve_that_retraces_its_track_past_a_cusp_ends_at_the_cusp():
    pre, post = _cusp_track(+1.0)
    cpc = SimpleNamespace(type="CPC", branch_index=len(pre) - 2)  # between the last two points before the cusp
    later = SimpleNamespace(type="LPNS", branch_index=len(pre) + 2)
    states = _states(pre + post[:4])
    cut = retrace_cut(states, [cpc, later])
    assert cut is not None
    kept, specials, end = cut
    assert len(kept) == len(pre) - 1 and end is cpc and specials == [cpc]


def test_a_generic_cusp_whose_branches_part_goes_on():
    pre, post = _cusp_track(-1.0)
    cpc = SimpleNamespace(type="CPC", branch_index=len(pre) - 2)
    assert retrace_cut(_states(pre + post[:4]), [cpc]) is None


def test_no_cut_without_a_cusp_or_right_after_it():
    pre, post = _cusp_track(+1.0)
    assert retrace_cut(_states(pre + post[:4]), []) is None
    cpc = SimpleNamespace(type="CPC", branch_index=len(pre) - 2)
    assert retrace_cut(_states(pre + post[:1]), [cpc]) is None  # fewer than 3 steps past the cusp
