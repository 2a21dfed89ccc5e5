"""One-parameter diagram of the bicycle: structure, files, independent checks."""
import json
import math

import numpy as np
import pytest

from analysis.bifurcation import one_parameter_diagram
from analysis.stability import REDUCED_ANGLES, hopf_points


def test_hopf_points_equal_eigenvalue_scan(dev_model, dev_diagram):
    scan = hopf_points(dev_model.straight_running_jacobian, np.arange(5.0, 25.01, 0.25), REDUCED_ANGLES)
    assert len(scan) == len(dev_diagram.hopf) >= 2
    for a, b in zip(scan, dev_diagram.hopf):
        assert abs(a.speed_m_s - b.speed_m_s) < 1e-6
        assert a.mode == b.label
        assert abs(a.frequency_hz - b.frequency_hz) < 1e-6
        assert a.stable_above == b.stable_above


def test_diagram_structure(dev_diagram):
    d = dev_diagram
    labels = {b.label for b in d.branches}
    assert labels == {"weave", "wobble"}
    # every Hopf point is the start or the end of exactly one branch
    ends = sorted([b.hopf for b in d.branches] + [b.end_hopf for b in d.branches if b.end_hopf is not None])
    assert ends == list(range(len(d.hopf)))
    for b in d.branches:
        assert b.max_trivial_error < 1e-4
        assert np.all(d.speeds[0] - 1e-9 <= b.speed) and np.all(b.speed <= d.speeds[1] + 1e-9)
    names = [p.name for p in d.points]
    assert len(names) == len(set(names))
    for n in ("H_we", "NS_we", "NS_wo", "LPC_we"):
        assert n in names
    assert all(p.located for p in d.points)
    # the points are ordered by speed and the H points carry l1
    assert [p.speed_m_s for p in d.points] == sorted(p.speed_m_s for p in d.points)
    for p in d.points_of("H"):
        assert math.isfinite(p.info["lyapunov"]) and p.info["criticality"] in ("supercritical", "subcritical")


def test_supercritical_cycles_start_on_the_unstable_side(dev_diagram):
    """l1 < 0: the cycles exist where the critical pair of straight running is unstable."""
    d = dev_diagram
    for b in d.branches:
        h = d.hopf[b.hopf]
        if h.lyapunov >= 0:
            continue
        side = np.sign(b.speed[3] - h.speed_m_s)
        assert side != 0
        assert (side > 0) == (not h.stable_above)


def test_equilibrium_stability_matches_eigenvalues(dev_model, dev_diagram):
    for a, b, stable, n_un, _, _ in dev_diagram.equilibrium.segments:
        for v in np.linspace(a, b, 5)[1:-1]:
            ev = dev_model.eigenvalues(v)
            assert (np.max(ev.real) < 0) == stable
            assert int(np.sum(ev.real > 0)) == n_un


def test_stability_changes_only_at_special_points(dev_diagram):
    for b in dev_diagram.branches:
        br = b.branch
        at = {sp.branch_index for sp in br.special_points}
        cnt = b.unstable_count
        for k in range(len(br) - 1):
            if cnt[k] != cnt[k + 1]:
                assert k in at, f"{b.label}: unstable count {cnt[k]} -> {cnt[k+1]} with no special point"


def test_floquet_multipliers_agree_with_shooting(dev_model, dev_diagram):
    from analysis.continuation import monodromy_by_shooting

    b = dev_diagram.branch("wobble").branch
    k = int(np.argmin(np.abs(b.parameter - 15.0)))
    cyc = b.cycle(k)
    sh = monodromy_by_shooting(dev_model, cyc.initial_state, cyc.period, cyc.parameters, method="DOP853",
                               rtol=1e-12, atol=1e-14)
    mu_c = np.sort(np.abs(b.multipliers[k]))[::-1][:4]
    mu_s = np.sort(np.abs(sh.multipliers))[::-1][:4]
    assert np.max(np.abs(mu_c - mu_s)) < 1e-5


def test_regimes_and_region_codes(dev_diagram):
    reg = dev_diagram.regimes()
    assert reg[0]["from_m_s"] == 5.0 and reg[-1]["to_m_s"] == 25.0
    for r in reg:
        assert r["region"] in (0, 1, 2, 3, 4, 5, 6)
    # where a stable cycle exists the regime says so
    for b in dev_diagram.branches:
        for k in range(len(b.branch)):
            if b.branch.stable[k] and 0 < k < len(b.branch) - 1:
                v = float(b.branch.parameter[k])
                assert b.label in dev_diagram.attractors_at(v)["stable"]


def test_files_json_npz_png(tmp_path, dev_diagram):
    paths = dev_diagram.save(tmp_path / "fig8.png")
    assert paths["figure"].stat().st_size > 10000
    data = json.loads(paths["json"].read_text())
    assert {p["name"] for p in data["points"]} == {p.name for p in dev_diagram.points}
    assert data["branches"][0]["max_amplitude"].keys() == {"steer", "beta", "yaw_rate", "roll_rate"}
    z = np.load(paths["npz"])
    meta = json.loads(str(z["meta_json"]))
    assert len(meta["branches"]) == len(dev_diagram.branches)
    np.testing.assert_array_equal(z["branch0_parameter"], dev_diagram.branches[0].branch.parameter)


def test_special_points_reproducible(dev_model, dev_diagram):
    again = one_parameter_diagram(dev_model, (5.0, 25.0), ntst=40, progress=False)
    assert [p.name for p in again.points] == [p.name for p in dev_diagram.points]
    for a, b in zip(again.points, dev_diagram.points):
        assert abs(a.speed_m_s - b.speed_m_s) < 1e-6


def test_accepts_a_bike_and_rejects_bad_speeds(dev_model):
    with pytest.raises(ValueError, match="speeds"):
        one_parameter_diagram(dev_model, (25.0, 5.0), progress=False)
    with pytest.raises(ValueError, match="speeds"):
        one_parameter_diagram(dev_model, (0.0, 5.0), progress=False)
    d = one_parameter_diagram(dev_model.bike, (5.0, 8.0), ntst=20, progress=False)
    assert d.bike == dev_model.bike.name


def _pitchfork_model():
    """12 states: a Hopf oscillator (mu = v - 0.5) in states 0-1, z' = (mu - m0) z - z^3 in state 2
    (branch point of cycles at v = 0.5 + m0) and nine decoupled decaying states; p = (v, m0, w)."""
    from analysis.continuation import System

    def f(x, p):
        mu, m0, w = p[0] - 0.5, p[1], p[2]
        r2 = x[0] ** 2 + x[1] ** 2
        out = -np.array(x, float)
        out[0] = mu * x[0] - w * x[1] - x[0] * r2
        out[1] = w * x[0] + mu * x[1] - x[1] * r2
        out[2] = (mu - m0) * x[2] - x[2] ** 3
        return out

    def fx(x, p):
        x = np.asarray(x, float)
        X = x.reshape(12, -1)
        mu, m0, w = p[0] - 0.5, p[1], p[2]
        J = np.zeros((X.shape[1], 12, 12))
        J[:, range(3, 12), range(3, 12)] = -1.0
        a, b, z = X[0], X[1], X[2]
        J[:, 0, 0], J[:, 0, 1] = mu - 3 * a ** 2 - b ** 2, -w - 2 * a * b
        J[:, 1, 0], J[:, 1, 1] = w - 2 * a * b, mu - a ** 2 - 3 * b ** 2
        J[:, 2, 2] = mu - m0 - 3 * z ** 2
        return J[0] if x.ndim == 1 else J

    return System.from_functions(f, fx, 12)


def test_branches_switched_at_a_branch_point_appear_in_the_diagram():
    from analysis.bifurcation import one_parameter_diagram

    m0 = 0.2
    d = one_parameter_diagram(_pitchfork_model(), (0.3, 1.2), k_beta=m0, c_delta=2.0, ntst=20,
                              angle_index={"roll": 3, "steer": 4, "beta": 5}, progress=False)
    bpc = d.points_of("BPC")
    assert len(bpc) == 1 and abs(bpc[0].speed_m_s - (0.5 + m0)) < 1e-6
    switched = [b for b in d.branches if b.origin is not None]
    # the model is odd (f(-x) = -f(x)): the branches z > 0 and z < 0 are mirror images, one stands for both
    assert [b.label.rsplit(" ", 1)[1] for b in switched] == ["bp"]
    assert switched[0].origin["with_mirror_image"]
    for b in switched:
        z = np.where(np.abs(b.branch.x_max[:, 2]) > np.abs(b.branch.x_min[:, 2]), b.branch.x_max[:, 2],
                     b.branch.x_min[:, 2])
        assert np.max(np.abs(z ** 2 - (b.speed - 0.5 - m0))) < 1e-8
        assert b.origin["type"] == "BPC" and abs(b.origin["speed_m_s"] - (0.5 + m0)) < 1e-6
    # the JSON lists them with their origin
    assert any(br["origin"] and br["origin"]["type"] == "BPC" for br in d.to_dict()["branches"])


def test_mirror_images_of_an_orbit():
    from analysis.bifurcation import one_parameter_diagram
    from analysis.bifurcation.one_parameter import is_odd, mirror_images
    from analysis.continuation.results import Cycle

    model = _pitchfork_model()
    d = one_parameter_diagram(model, (0.3, 1.2), k_beta=0.2, c_delta=2.0, ntst=20, switch_depth=0,
                              angle_index={"roll": 3, "steer": 4, "beta": 5}, progress=False)
    assert is_odd(model, d.branches[0].branch.parameters0)
    c = d.branches[0].branch.cycle(len(d.branches[0].branch) - 1)
    z_shifted = c.profile.copy()
    z_shifted[:, 2] += 0.1                               # not an orbit's mirror: z does not change sign
    mirrored = Cycle(c.mesh, -c.profile, c.period, c.parameters, c.index, c.ncol)
    assert mirror_images(c, mirrored)
    assert not mirror_images(c, Cycle(c.mesh, z_shifted, c.period, c.parameters, c.index, c.ncol))
    assert not mirror_images(c, Cycle(c.mesh, -c.profile, c.period * (1 + 1e-3), c.parameters, c.index, c.ncol))
