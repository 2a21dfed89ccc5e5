"""Issue 15's done-when on the shipped racing-hands-on (c_delta = 0) over the box k_beta 3500-6000
N m/rad, v 5-25 m/s, against AUTO-07p 0.9.2's run of the exported model (the numbers quoted in the
issue, computed independently of this code): H_wo 13.233165, H_we 14.208356, NS_wo 14.240797, NS_we
14.122108, LPC_we 13.156753 m/s at k_beta 4784.2; HH (14.206337, 4864.54); the NS_we curve turns at
k_beta 3560.8 and ends at a 1:1 resonance at (13.9554 m/s, 3575.8 N m/rad); NS_wo reaches HH.

One full `two_parameter_diagram` (what `shimmy bifurcation2 --k-beta 3500:6000` computes), so slow.
"""
import numpy as np
import pytest

from analysis.bifurcation.curves2d import on_polyline
from analysis.continuation import monodromy_by_shooting

pytestmark = pytest.mark.slow

BOX_K = (3500.0, 6000.0)
SPEEDS = (5.0, 25.0)
HH_AUTO = (14.206337, 4864.54)                      # (v m/s, k_beta N m/rad)


@pytest.fixture(scope="module")
def shipped_model():
    from bikes import load_bike
    from bikes.reduced import ReducedBicycle

    return ReducedBicycle(load_bike("racing-hands-on"))


@pytest.fixture(scope="module")
def diagram(shipped_model):
    from analysis.bifurcation import two_parameter_diagram

    return two_parameter_diagram(shipped_model, SPEEDS, BOX_K, progress_bar=False)


def _ends(c):
    return [e for e in c["curve"].ends if e is not None]


def test_every_curve_spans_the_box_or_ends_at_a_labelled_codim2_point(diagram):
    for c in diagram.hopf_curves + diagram.cycle_curves:
        ends = c["curve"].ends
        assert len(ends) == 2 and all(e is not None for e in ends), (c["name"], c["stop_reason"])
        for e in ends:
            v, k = e.parameters[0], e.parameters[1]
            on_edge = min(abs(v - SPEEDS[0]), abs(v - SPEEDS[1])) < 1e-6 or \
                min(abs(k - BOX_K[0]), abs(k - BOX_K[1])) < 1e-3
            assert (e.type == "EP" and on_edge) or e.type in ("HH", "GH", "BT", "ZH", "R1", "R2", "CPC"), \
                (c["name"], e.type, v, k)


def test_no_curve_retraces_itself(diagram):
    """A curve whose two ends are one point went there and back (before the cut at the cusp, the
    fold of the mirror-image cycles LPC_webp ended twice at (13.7905, 3500))."""
    for c in diagram.hopf_curves + diagram.cycle_curves:
        a, b = (np.asarray(e.parameters[:2], float) for e in c["curve"].ends)
        assert not (abs(a[0] - b[0]) < 1e-4 and abs(a[1] - b[1]) < 1e-2), (c["name"], a, b)


def test_hopf_curves_cross_the_box_and_meet_at_hh(diagram):
    h_we, h_wo = diagram.curve("H_we"), diagram.curve("H_wo")
    assert np.min(h_we["k_beta"]) == pytest.approx(BOX_K[0], abs=1e-3)
    assert np.max(h_we["k_beta"]) == pytest.approx(BOX_K[1], abs=1e-3)
    assert np.min(h_wo["k_beta"]) == pytest.approx(BOX_K[0], abs=1e-3)
    hh = diagram.hh_points
    assert len(hh) == 1
    assert hh[0]["speed_m_s"] == pytest.approx(HH_AUTO[0], abs=2e-6)
    assert hh[0]["k_beta"] == pytest.approx(HH_AUTO[1], abs=0.01)


def test_ns_we_turns_at_3560_8_and_ends_at_its_r1(diagram):
    c = diagram.curve("NS_we")
    k = np.asarray(c["k_beta"])
    i = int(np.argmin(k))
    assert 0 < i < len(k) - 1                                   # a turn, not an end
    assert k[i] == pytest.approx(3560.8, abs=0.5)
    types = sorted(e.type for e in _ends(c))
    assert types == ["HH", "R1"], c["stop_reason"]
    r1 = [e for e in _ends(c) if e.type == "R1"][0]
    assert r1.parameters[0] == pytest.approx(13.9554, abs=2e-4)
    assert r1.parameters[1] == pytest.approx(3575.8, abs=0.2)
    hh = [e for e in _ends(c) if e.type == "HH"][0]
    assert hh.parameters[0] == pytest.approx(HH_AUTO[0], abs=1e-4)


def test_ns_wo_has_its_segment_up_to_hh(diagram):
    c = diagram.curve("NS_wo")
    k, v = np.asarray(c["k_beta"]), np.asarray(c["speed_m_s"])
    seg = (k > 4784.2) & (k < 4864.5)
    assert np.count_nonzero(seg) >= 3
    # between the reference slice (v = 14.2408) and HH (v = 14.2063) the speed falls monotonically
    order = np.argsort(k[seg])
    assert np.all(np.diff(v[seg][order]) < 0)
    assert v[seg].max() < 14.2408 + 1e-4 and v[seg].min() > HH_AUTO[0] - 1e-4
    assert "HH" in [e.type for e in _ends(c)]
    assert np.min(k) == pytest.approx(BOX_K[0], abs=1e-3)


def test_the_false_ns_point_is_gone(diagram):
    """NS_we1 of the old diagram held (k_beta 3500, v 13.4439, T 1.1574 s), multipliers 0.08 +- 2.02i."""
    for c in diagram.cycle_curves:
        if c["type"] != "NS":
            continue
        near = (np.abs(np.asarray(c["k_beta"]) - 3500.0) < 5.0) & (np.abs(np.asarray(c["speed_m_s"]) - 13.4439) < 0.05)
        assert not near.any(), c["name"]


@pytest.mark.parametrize("name", ["NS_we", "NS_wo"])
def test_ns_points_have_a_pair_on_the_unit_circle_by_shooting(diagram, shipped_model, name):
    """Multipliers from integrating the variational equations (independent of the collocation)."""
    bc = diagram.curve(name)["curve"]
    picks = sorted(set(np.linspace(0, len(bc) - 1, 8).round().astype(int)))
    for i in picks:
        cyc = bc.points[i].cycle
        # DOP853: 0.3-0.6 s a point, the same multipliers as Radau to 1e-11 (LSODA took up to 21 s)
        mu = monodromy_by_shooting(shipped_model, cyc.profile[0], cyc.period, cyc.parameters,
                                   method="DOP853").multipliers
        pair = [m for m in mu if abs(m.imag) > 1e-9]     # at the R1 end theta is ~7e-4 rad
        assert pair, (i, mu)
        err = min(abs(abs(m) - 1.0) for m in pair)
        assert err < 1e-6, (name, i, bc.parameter[i], bc.second[i], mu)


def test_every_ns_curve_point_is_on_the_unit_circle(diagram):
    for c in diagram.cycle_curves:
        if c["type"] == "NS":
            assert np.nanmax(c["curve"].unit_circle_error) < 1e-6, c["name"]


def test_regions_of_the_paper_and_their_names(diagram):
    ref = diagram.reference
    assert ref.k_beta == pytest.approx(4784.2)
    # the sequence of the paper's Figure 8 with AUTO's speeds as the cuts
    expect = [(4, 5.0, 13.156753), (6, 13.156753, 14.122108), (3, 14.122108, 14.240797), (2, 14.240797, 25.0)]
    got = ref.regimes()
    assert [r["region"] for r in got] == [e[0] for e in expect]
    for r, (code, a, b) in zip(got, expect):
        assert r["from_m_s"] == pytest.approx(a, abs=1e-6) and r["to_m_s"] == pytest.approx(b, abs=1e-6)
    # 5-13.16 m/s: no attractor, and the unstable mode is the oscillating weave pair (1.206 +- 2.613i at 5 m/s)
    low = got[0]
    assert "oscillat" in low["description"] and "non-oscillating" not in low["description"]
    assert low["unstable_modes"] == ["weave"]
    # the raster carries the same codes along the reference slice, the torus included
    for code, a, b in expect:
        assert diagram.region_at(0.5 * (a + b), 4784.2) == code
    present = {int(x) for x in np.unique(diagram.regions["codes"])}
    assert {1, 2, 3, 4, 6} <= present


def test_curve_names_are_global(diagram):
    names = [c["name"] for c in diagram.hopf_curves + diagram.cycle_curves]
    assert len(names) == len(set(names))
    for s in diagram.slices:
        for p in s.points:
            if p.type not in ("H", "NS", "LPC"):
                continue
            c = diagram.curve(p.name)
            assert c["type"] == p.type
            assert on_polyline(p.speed_m_s, s.k_beta, c["speed_m_s"], c["k_beta"], tol=2e-3), \
                (s.k_beta, p.name, p.speed_m_s)
