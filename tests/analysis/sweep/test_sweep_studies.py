"""The section 3.3 studies on tiny grids, and the `shimmy sweep` command line."""
import argparse
import json
import re

import numpy as np
import pytest

from analysis.sweep import studies
from analysis.cli.ranges import parse_range as parse_values
from analysis.cli.sweep import add_cli
from analysis.sweep.tasks import resolve_bike

pytestmark = pytest.mark.timeout(120)


def test_sweep_frequency_map_tiny(tmp_path):
    png = tmp_path / "map.png"
    res = studies.frequency_map(speeds_m_s=[10.0, 16.0, 22.0], k_betas_Nm_rad=[4000.0, 5500.0], duration_s=6.0,
                                workers=1, plot=png, store=tmp_path / "map.jsonl")
    assert png.stat().st_size > 10_000
    for name in ("fft_weave_hz", "fft_wobble_hz", "linear_weave_hz", "linear_wobble_hz", "regime"):
        assert res.arrays[name].shape == (3, 2)
    lin = res.linear_wobble_hz
    assert np.all(np.isfinite(lin)) and np.all((lin > 3) & (lin < 20))  # every point has a wobble pair
    fft = res.fft_wobble_hz[np.isfinite(res.fft_wobble_hz)]
    assert np.all((fft > 3) & (fft < 20))
    assert set(res.regime.ravel()) <= {"stable", "weave", "wobble", "weave+wobble", "diverging"}
    # wobble frequency rises with k_beta (paper Figure 11)
    assert np.all(res.linear_wobble_hz[:, 1] > res.linear_wobble_hz[:, 0])
    d = json.loads(json.dumps(res.to_dict()))
    assert d["axes"] == ["speed_m_s", "k_beta_Nm_rad"] and "eigenvalues" in d["labels"]["linear_wobble_hz"]
    assert "FFT" in d["labels"]["fft_wobble_hz"]
    assert "regime" in res.text()
    eig = studies.frequency_map(speeds_m_s=[10.0, 16.0], k_betas_Nm_rad=[4000.0, 5500.0], source="eigen",
                                workers=1, plot=tmp_path / "eig.png")
    np.testing.assert_allclose(eig.linear_wobble_hz, res.linear_wobble_hz[:2])
    with pytest.raises(ValueError, match="source"):
        studies.frequency_map(source="fft")


def test_sweep_tyre_variations_keep_the_small_angle_slopes():
    bike = resolve_bike("racing-hands-on")
    var = studies.default_tyre_variations(bike)
    nominal = bike.tyres.make().slopes()
    for name, v in var.items():
        slopes = resolve_bike(bike, v["overrides"]).tyres.make().slopes()
        if name.startswith("scale"):
            np.testing.assert_allclose(slopes, 0.95 * np.array(nominal), rtol=1e-12)
        else:
            np.testing.assert_allclose(slopes, nominal, rtol=1e-12, err_msg=name)
    peak = resolve_bike(bike, var["Mz peak x0.5"]["overrides"]).tyres.coefficients
    assert peak["A4_m"] == pytest.approx(0.5 * bike.tyres.coefficients["A4_m"])
    assert {"nominal", "A1 x0.8", "A2 x1.2", "A3 x0.8", "A4 x1.2", "scale 0.95", "magic formula"} <= set(var)


def test_sweep_tyre_sensitivity_tiny(tmp_path):
    png = tmp_path / "tyres.png"
    var = studies.default_tyre_variations(saturation_factors=(0.8,))
    res = studies.tyre_sensitivity(k_betas_Nm_rad=[4000.0, 5500.0], variations=var,
                                   hopf_speeds_m_s=(2.0, 30.0, 0.5), amplitude_speeds_m_s=[16.0], duration_s=6.0,
                                   workers=2, plot=png)
    assert png.stat().st_size > 10_000
    assert res.sweep.complete and res.sweep.count("ok") == 2 * len(var)
    nominal = res.hopf["nominal"]["weave"]
    assert all(v is not None and 5 < v < 30 for v in nominal)
    shifts = res.shifts()
    for name in var:
        if name not in ("nominal", "scale 0.95"):  # slopes kept: Hopf points unchanged
            assert shifts[name]["weave"] < 1e-8, name
    assert shifts["scale 0.95"]["weave"] > 1e-3  # a softer tyre moves them
    amp = res.amplitude["A2 x0.8"][0][0]
    assert amp["speed_m_s"] == 16.0 and amp["regime"]
    d = json.loads(json.dumps(res.to_dict()))
    assert set(d["hopf_speeds_m_s"]) == set(var) and "NS" in d["note"]
    assert "largest Hopf-speed shift" in res.text()


def test_sweep_monte_carlo_tiny(tmp_path):
    png = tmp_path / "mc.png"
    kw = dict(speeds_m_s=[10.0, 18.0], n_samples=4, duration_s=6.0, workers=1)
    res = studies.monte_carlo(seed=3, plot=png, store=tmp_path / "mc.jsonl", **kw)
    assert png.stat().st_size > 10_000
    assert res.n.sum() + sum(c.get("error/missing", 0) + c.get("solver failure", 0) for c in res.regime_counts) == 8
    for p, lo, hi, n in zip(res.p_wobble, res.ci_low, res.ci_high, res.n):
        assert n == 0 or lo <= p <= hi
    assert res.sweep.shape == (2, 4)
    # the same samples at every speed; seeded: the same seed gives the same points
    pts = res.sweep.points.points
    assert pts[0]["k_beta_Nm_rad"] == pts[4]["k_beta_Nm_rad"] and pts[0]["speed_m_s"] != pts[4]["speed_m_s"]
    again = studies.monte_carlo(seed=3, store=tmp_path / "mc.jsonl", **kw)
    assert again.sweep.stats["computed"] == 0 and np.array_equal(again.n_wobble, res.n_wobble)
    other = studies.monte_carlo(seed=4, uncertainties=studies.DEFAULT_UNCERTAINTIES[:1], speeds_m_s=[18.0],
                                n_samples=2, duration_s=6.0, workers=1)
    assert other.sweep.points.points[0]["k_beta_Nm_rad"] != pts[0]["k_beta_Nm_rad"]
    json.dumps(res.to_dict())
    assert studies.binomial_ci(0, 10)[0] == 0.0 and studies.binomial_ci(10, 10)[1] == 1.0
    with pytest.raises(ValueError, match="spread"):
        studies.Uncertainty("k", ("k_beta_Nm_rad",), 0.5, "normal")


# ---- command line ---------------------------------------------------------------------------

def run_cli(argv, capsys):
    parser = argparse.ArgumentParser(prog="shimmy")
    add_cli(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    code = args.func(args)
    return code, capsys.readouterr()


@pytest.mark.parametrize("argv, match", [
    (["sweep", "frequency-map", "--speeds", "0,10"],
     r"--speeds: got 0; every value must be a finite number in \(0, 40\] m/s"),
    (["sweep", "frequency-map", "--k-betas", "6000:3500:100"], r"--k-betas: malformed"),
    (["sweep", "frequency-map", "--workers", "0"], r"--workers: got 0; must be an integer in \[1, 256\]"),
    (["sweep", "frequency-map", "--duration", "-1"], r"--duration: got -1; must be a finite number in \(0, 3600\] s"),
    (["sweep", "frequency-map", "--workers", "2", "--dask", "tcp://h:1"], r"--workers: given with --dask"),
    (["sweep", "frequency-map", "--dask", "nowhere"], r"--dask: got 'nowhere'; expected a scheduler address"),
    (["sweep", "frequency-map", "--resume"], r"--resume: given without --store"),
    (["sweep", "monte-carlo", "--samples", "0"], r"--samples: got 0; must be an integer in \[1, "),
    (["sweep", "monte-carlo", "--confidence", "1.5"], r"--confidence: got 1.5; must be a finite number in \(0, 1\)"),
    (["sweep", "monte-carlo", "--uncertainty", "k_beta=gauss:0.1"], r"--uncertainty: .*'normal' or 'uniform'"),
    (["sweep", "tyre-sensitivity", "--peak-factor", "1.2"],
     r"--peak-factor: got 1.2; must be a finite number in \(0, 1\)"),
    (["sweep", "tyre-sensitivity", "--hopf-speeds", "5:1:0.1"],
     r"--hopf-speeds: malformed range '5:1:0.1'; expected START:STOP:STEP with STOP >= START"),
])
def test_sweep_cli_bad_input_is_one_line_value_error(argv, match, capsys):
    from analysis.cli import main

    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and re.search(match, err) and len(err.strip().splitlines()) == 1, err


def test_sweep_cli_runs_resumes_and_refuses_an_existing_store(tmp_path, capsys):
    store = str(tmp_path / "s.jsonl")
    argv = ["sweep", "frequency-map", "--speeds", "12,18", "--k-betas", "4500", "--duration", "4",
            "--workers", "1", "--store", store, "--source", "eigen", "--no-progress"]
    code, out = run_cli(argv + ["--json"], capsys)
    d = json.loads(out.out)
    assert code == 0 and d["summary"]["computed"] == 2 and len(d["linear_wobble_hz"]) == 2
    with pytest.raises(ValueError, match="--store: .* exists; pass --resume"):
        run_cli(argv, capsys)
    code, out = run_cli(argv + ["--resume", "--plot", str(tmp_path / "m.png")], capsys)
    assert code == 0 and "2 from the store, 0 computed" in out.out and (tmp_path / "m.png").exists()
    code, out = run_cli(["sweep", "monte-carlo", "--speeds", "18", "--samples", "2", "--duration", "4",
                         "--workers", "1", "--uncertainty", "relaxation_length=uniform:0.3", "--json"], capsys)
    d = json.loads(out.out)
    assert code == 0 and d["n_samples"] == 2 and "relaxation_length" in d["uncertainties"][0]


def test_sweep_parse_values():
    assert parse_values("5:10:2.5", "--speeds") == [5.0, 7.5, 10.0]
    assert parse_values("3,1", "--speeds") == [3.0, 1.0]
    with pytest.raises(ValueError, match="--x: malformed"):
        parse_values("1:2", "--x")


def test_lower_aligning_torque_peak_moves_the_weave_fold_up_as_in_the_paper():
    """Tomiati 2018 section 3.3: reducing the peak of eq. 9 at fixed small-angle slope shifts LPC_we to
    higher speed and the NS curves slightly up (here at k_beta = 4784.2 N m/rad, by continuation)."""
    from analysis.sweep import studies as st
    from analysis.sweep.tasks import resolve_bike

    every = st.default_tyre_variations(resolve_bike("racing-hands-on"))
    chosen = {name: every[name] for name in ("nominal", "Mz peak x0.5")}
    res = st.tyre_sensitivity("racing-hands-on", [4784.2], variations=chosen, cycle_bifurcations=True,
                              workers=1, progress=False)
    nominal, lowered = res.cycles["nominal"][0], res.cycles["Mz peak x0.5"][0]
    assert lowered["LPC_weave_m_s"] > nominal["LPC_weave_m_s"] + 0.1
    assert lowered["NS_wobble_m_s"] > nominal["NS_wobble_m_s"]
    assert res.hopf["Mz peak x0.5"]["wobble"] == pytest.approx(res.hopf["nominal"]["wobble"], abs=1e-9)
