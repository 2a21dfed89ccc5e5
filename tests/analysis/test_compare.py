"""Cross-check of the Exudyn multibody bicycle against the reduced-order model (`analysis.compare`).

One test per claim of the issue, at the issue's tolerances (2 % on small-amplitude rates and
frequencies and on cycle frequencies, 10 % on cycle amplitudes, 0.2 m/s on the ramp onset). A claim
that does not hold is a strict xfail carrying the measured numbers and the measured reason, or is
replaced by the measured claim that holds (the ramp onset: load transfer here, the slow hysteresis
ramps in tests/analysis/test_hysteresis_models.py)
(docs/cross-check.md). The small-amplitude checks and the two cycles inside the reduced model's range
(15 m/s, and 13.5 m/s with the tyre saturation x0.1) run by default (~1.5 min); the full-size cycles, the
ramps and the isolation runs (~9 min) are marked slow.
"""
from __future__ import annotations

import argparse
import json
import math

import pytest

import exudyn  # noqa: E402,F401  (a core dependency: missing, it fails the run instead of skipping)

from analysis.compare import (AMPLITUDES, HOLDS, NA, ONSET_THRESHOLD_DEG, PERTURBATION, TOLERANCES,  # noqa: E402
                              Comparison, Row, common_initial, compare_models, run_record,
                              saturation_scaled, wobble_onset)
from analysis.cli.compare import add_cli  # noqa: E402
from bikes import load_bike  # noqa: E402

BIKE = "racing-hands-on"
SPEEDS = (13.5, 14.1, 15.0)
ONSET_ROW = f"wobble onset speed on the ramp (steer envelope > {ONSET_THRESHOLD_DEG:g} deg)"


@pytest.fixture(scope="module")
def bike():
    return load_bike(BIKE)


@pytest.fixture(scope="module")
def linear(bike) -> Comparison:
    return compare_models(bike, SPEEDS, parts=("linear",))


@pytest.fixture(scope="module")
def full(bike) -> Comparison:
    return compare_models(bike, SPEEDS, parts=("cycles", "onset"))


def _within(row: Row, tol: float) -> bool:
    return row.relative is not None and abs(row.relative) <= tol


# ---- small amplitude (default run) -----------------------------------------------------------------
@pytest.mark.parametrize("v, mode", [(v, m) for v in SPEEDS for m in ("weave", "wobble")])
def test_small_amplitude_growth_rates_within_2_percent(linear, v, mode):
    """Weave and wobble growth/decay rates: multibody (identified) vs reduced (eigenvalues).
    Measured (compliant tyres, 1 ms steps): within 0.6 % (the weave at 14.1 m/s, -0.60 %, a rate of 0.026 1/s;
    the wobble at 13.5 m/s, 0.0285 1/s, +0.05 %)."""
    row = linear.row(f"small-amplitude {mode} growth rate", v)
    assert _within(row, TOLERANCES["rate"]), (v, mode, row.reduced, row.multibody, row.relative)
    assert row.verdict == HOLDS


def test_small_amplitude_rates_give_the_same_stability_boundary(linear):
    """Every rate difference, divided by the reduced model's dRe/dv, is a speed shift of the stability
    boundary: within 0.01 m/s for all six (measured: at most 0.0006 m/s)."""
    for rec in linear.linear:
        assert abs(rec["equivalent_speed_shift_m_s"]) <= 0.01, (rec["speed_m_s"], rec["mode"], rec)


def test_small_amplitude_frequencies_within_2_percent(linear):
    """Measured: within 0.03 %."""
    for v in SPEEDS:
        for mode in ("weave", "wobble"):
            row = linear.row(f"small-amplitude {mode} frequency", v)
            assert _within(row, TOLERANCES["frequency"]), (v, mode, row.reduced, row.multibody, row.relative)


def test_small_amplitude_fit_recovers_the_reduced_eigenvalues(linear):
    """The procedure itself: the same fit of the reduced model's own run gives its exact eigenvalues
    (measured: within 0.12 %), and the multibody's numbers do not depend on the kick size or the load
    model (linear level: no load transfer, no geometric nonlinearity)."""
    for rec in linear.linear:
        exact, fitted = rec["reduced_exact"], rec["reduced_identified"]
        assert abs(fitted.real - exact.real) <= 2e-3 * abs(exact.real), rec
        assert abs(fitted.imag - exact.imag) <= 1e-4 * exact.imag, rec
        for label, z in rec["multibody_variants"].items():
            assert abs(z.real - rec["multibody"].real) <= 0.01 * abs(exact.real), (label, rec)
            assert abs(z.imag - rec["multibody"].imag) <= 1e-4 * exact.imag, (label, rec)


def test_small_amplitude_table_and_json(linear):
    d = json.loads(json.dumps(linear.to_dict()))
    assert d["verdicts"] == {"holds": 12, "differs": 0, "n/a": 0}, [(r["quantity"], r["speed_m_s"]) for r in d["rows"]
                                                                     if r["verdict"] != "holds"]
    assert {r["quantity"] for r in d["rows"]} == {f"small-amplitude {m} {q}" for m in ("weave", "wobble")
                                                   for q in ("growth rate", "frequency")}
    assert "| small-amplitude wobble growth rate [1/s] | 13.5 |" in linear.table()


# ---- limit cycles where the reduced model's linear mechanics hold (default run, ~1 min) ------------
def _both(bike, v, factor=1.0, duration_s=120.0):
    """The reduced and the multibody run of `bike` with its tyre saturation x `factor` from the scaled
    paper kick (the reduced model is then the unscaled one times `factor`, exactly)."""
    from bikes.multibody import MultibodyBicycle
    from bikes.reduced import ReducedBicycle

    b = saturation_scaled(bike, factor)
    ini = common_initial({k: x * factor for k, x in PERTURBATION.items()})
    return (run_record(ReducedBicycle(b), v, duration_s, ini, factor=factor),
            run_record(MultibodyBicycle(b, contact="tyre"), v, duration_s, ini, factor=factor))


def _assert_same_cycle(red, mb, frequency_key):
    assert mb["regime"] == red["regime"], (red["regime"], mb["regime"], mb["message"])
    f_r, f_m = red[frequency_key], mb[frequency_key]
    assert abs(f_m / f_r - 1) <= TOLERANCES["frequency"], (frequency_key, f_r, f_m)
    for q in AMPLITUDES:
        a_r, a_m = red["amplitudes"][q], mb["amplitudes"][q]
        assert abs(a_m / a_r - 1) <= TOLERANCES["amplitude"], (q, a_r, a_m)


def test_wobble_cycle_at_15_m_s_agrees(bike):
    """15 m/s, the paper's kick, 120 s: both on the wobble cycle. Measured: 7.9363 vs 7.9340 Hz (-0.03 %);
    steer 1.818 vs 1.762 deg, beta 0.673 vs 0.651 deg, roll rate 7.54 vs 7.28 deg/s, yaw rate 21.98 vs
    21.30 deg/s (-3.1 ... -3.4 %); front load 380 ... 383 N (static 381.4 N)."""
    red, mb = _both(bike, 15.0)
    assert red["regime"] == "wobble"
    _assert_same_cycle(red, mb, "wobble_frequency_hz")
    assert mb["front_normal_load_N"]["min"] > 0.9 * bike.static_normal_loads_N()[1]


def test_small_weave_cycle_at_13_5_m_s_agrees(bike):
    """13.5 m/s with every tyre saturation x0.1 (A1..A4 x0.1, A6 x10; slopes unchanged), so that the
    reduced model's weave cycle has +-3 deg of roll instead of +-31 deg: both on the weave cycle.
    Measured: 0.8735 vs 0.8793 Hz (+0.66 %); amplitudes (/0.1) steer 6.40 vs 6.20 deg, beta 0.382 vs
    0.371 deg, roll rate 169.7 vs 163.0 deg/s, yaw rate 99.3 vs 96.1 deg/s (-3.0 ... -4.0 %)."""
    red, mb = _both(bike, 13.5, factor=0.1)
    assert red["regime"] == "weave"
    _assert_same_cycle(red, mb, "weave_frequency_hz")


# ---- regimes, limit cycles at full size, ramps (slow) ---------------------------------------------
XFAIL_13_5 = pytest.mark.xfail(strict=True, reason=(
    "13.5 m/s, full size: both models settle on the weave cycle, but the reduced model's reaches +-31 deg of "
    "roll (roll rate 169.7 deg/s at 0.8735 Hz) where its linear mechanics no longer hold; the multibody's "
    "saturates at +-10 deg (59.6 deg/s) at 0.9504 Hz (+8.8 %); steer 2.49 vs 6.40 deg, beta 0.181 vs 0.382 deg, "
    "yaw rate 38.5 vs 99.3 deg/s (-53 ... -65 %). Measured reason, geometric nonlinearity: with every amplitude "
    "scaled down (tyre saturation x0.3 / x0.1) the difference falls to +3.6 / +0.66 % in frequency and -24 / "
    "-4.0 % in roll rate (test_large_weave_cycle_difference_is_geometric)"))
XFAIL_14_1 = pytest.mark.xfail(strict=True, reason=(
    "14.1 m/s, full size: both models settle on the weave cycle (the reduced model's wobble decays 0.98 -> 1e-4 deg "
    "over 100-500 s: 14.1 m/s is 0.022 m/s below its NS_weave 14.122 m/s; the multibody's too), at 0.928 vs 0.940 Hz "
    "(+1.2 %, holds), but the reduced model's cycle is 2.8x larger: roll rate 66.3 vs 23.2 deg/s, steer 2.38 vs "
    "0.85 deg (-64 ... -65 %). Measured reason, geometric nonlinearity: at tyre saturation x0.1 the cycles agree "
    "within 4 % (test_large_weave_cycle_difference_is_geometric)"))
def _skip_without_reduced_cycle(full, v):
    row = full.row("regime", v)
    if row.reduced == "diverging":
        pytest.skip(f"{v} m/s: no limit cycle to compare: {row.reason}")


@pytest.mark.slow
@pytest.mark.parametrize("v", SPEEDS)
def test_regimes_agree(full, v):
    """13.5 and 14.1 m/s: both on the weave cycle; 15 m/s: both wobble."""
    row = full.row("regime", v)
    assert row.verdict == HOLDS, (row.reduced, row.multibody, row.reason)
    settled = next(e for e in full.cycles if e["speed_m_s"] == v)["reduced_settled_change"]
    assert settled is not None and settled <= 0.02, settled


@pytest.mark.slow
@pytest.mark.parametrize("v", [pytest.param(13.5, marks=XFAIL_13_5), 14.1, 15.0])
def test_cycle_frequencies_within_2_percent(full, v):
    _skip_without_reduced_cycle(full, v)
    rows = [r for r in full.rows if r.speed_m_s == v and r.quantity.endswith("frequency")
            and r.quantity.startswith("cycle") and r.reduced is not None]
    assert rows
    for row in rows:
        assert _within(row, TOLERANCES["frequency"]), (row.quantity, row.reduced, row.multibody, row.reason)


@pytest.mark.slow
@pytest.mark.parametrize("v", [pytest.param(13.5, marks=XFAIL_13_5), pytest.param(14.1, marks=XFAIL_14_1), 15.0])
def test_cycle_amplitudes_within_10_percent(full, v):
    """Steer, twist, roll-rate and yaw-rate amplitudes of the steady cycle."""
    _skip_without_reduced_cycle(full, v)
    for q in AMPLITUDES:
        row = full.row(f"cycle amplitude {q}", v)
        assert _within(row, TOLERANCES["amplitude"]), (q, row.reduced, row.multibody, row.reason)


def _relative(entry, label, q):
    rec = entry["variants"][label] if label else entry
    return rec["multibody"]["amplitudes"][q] / rec["reduced"]["amplitudes"][q] - 1


@pytest.mark.slow
@pytest.mark.parametrize("v", [13.5, 14.1])
def test_large_weave_cycle_difference_is_geometric(full, v):
    """The measured reason at 13.5 and 14.1 m/s: the difference grows with the size of the cycle, which the
    tyre saturation scales exactly in the reduced model, and vanishes (within the tolerances) when the cycle
    is small (saturation x0.1: roll +-3 deg at 13.5 m/s instead of +-31); at full size the static-load
    multibody differs as much or more (it falls at 13.5 m/s): not the normal-load variation."""
    entry = next(e for e in full.cycles if e["speed_m_s"] == v)
    for q in ("roll_rate_deg_s", "yaw_rate_deg_s", "steer_deg"):
        d1, d03, d01 = (abs(_relative(entry, label, q)) for label in (None, "saturation x0.3", "saturation x0.1"))
        assert d01 <= TOLERANCES["amplitude"] and d01 < d03 < d1, (q, d1, d03, d01)
    small = entry["variants"]["saturation x0.1"]
    assert small["multibody"]["regime"] == small["reduced"]["regime"] == "weave"
    assert abs(small["multibody"]["weave_frequency_hz"] / small["reduced"]["weave_frequency_hz"] - 1) <= 0.01
    static = entry["variants"]["static loads"]["multibody"]
    assert static["regime"] == "diverging" or abs(_relative(entry, "static loads", "roll_rate_deg_s")) > 0.3


@pytest.mark.slow
def test_compliant_tyres_remove_the_rigid_contact_load_oscillation(full):
    """Why the tyres are radial springs: with rigid contact (tyre loads = the normal constraint forces, through
    a 5 ms lag) the front wheel lifts off at 13.5 and 14.1 m/s (measured 15.1 and 35.4 s) and the 15 m/s cycle
    doubles (steer 3.70 vs 1.82 deg); with the tyre springs both wheels stay loaded (no lift-off) at every speed
    and the 15 m/s cycle is the reduced model's (test_wobble_cycle_at_15_m_s_agrees)."""
    for entry in full.cycles:
        rigid = entry["variants"]["rigid contact"]["multibody"]
        assert entry["multibody"]["status"] == "completed", entry["multibody"]["message"]
        assert entry["multibody"]["front_normal_load_N"]["min"] > 0.0, entry["speed_m_s"]  # no lift-off
        if entry["speed_m_s"] < 14.5:
            assert rigid["status"] == "fell" and "lifts off" in rigid["message"], rigid["message"]
        else:
            assert _relative(entry, "rigid contact", "steer_deg") > 0.5


# ---- wobble onset on a ramp (slow) -------------------------------------------------------------------
@pytest.mark.slow
def test_ramp_wobble_onset_load_transfer_moves_the_reduced_onset_towards_the_multibodys(full):
    """13 -> 16 m/s at 0.1 m/s^2 from the paper's kick (0.5 deg steer envelope). The two onsets differ by
    more than 0.2 m/s (measured reduced 14.880, multibody 15.243 m/s); the claim that holds: the
    multibody is later, and giving the reduced model the multibody's ramp loads (load transfer) moves
    its onset later, towards the multibody's (measured 15.085 m/s), on the ramp in all three runs. The
    onset agreement within 0.1 m/s on the slow hysteresis ramps, relative to each model's own wobble
    cycle, is tested in tests/analysis/test_hysteresis_models.py."""
    row = full.row(ONSET_ROW)
    runs = full.onset["runs"]

    def onset(key):
        want = pytest.approx(ONSET_THRESHOLD_DEG * runs[key]["kick_scale"])
        o = next(o for o in runs[key]["onsets"] if o["threshold_deg"] == want)
        assert not o.get("after_ramp_end"), (key, o)  # a crossing on the ramp, not a bound from the hold
        return o["onset_speed_m_s"]

    red, mb, fed = onset("reduced"), onset("multibody"), onset("reduced, multibody's ramp loads")
    assert row.difference is not None and row.difference > 0, (row.reduced, row.multibody)
    assert red < fed < mb, (red, fed, mb)


@pytest.mark.slow
def test_ramp_onset_difference_is_the_load_transfer(full):
    """The measured reason of the onset difference: the reduced model given the multibody's mid-ramp loads
    reproduces the multibody's onset within 0.2 m/s (measured +0.16), and without load transfer and with a
    small weave (static loads, 10x smaller kick and thresholds) the two models agree (measured +0.03)."""
    runs = full.onset["runs"]

    def onset(key, threshold_deg=ONSET_THRESHOLD_DEG):
        run = runs[key]
        o = next(o for o in run["onsets"] if o["threshold_deg"] == pytest.approx(threshold_deg * run["kick_scale"]))
        assert not o.get("after_ramp_end"), (key, o)
        return o["onset_speed_m_s"]

    assert abs(onset("reduced, multibody's ramp loads") - onset("multibody")) <= TOLERANCES["onset_m_s"]
    assert abs(onset("multibody, static loads, kick x0.1") - onset("reduced, kick x0.1")) <= TOLERANCES["onset_m_s"]
    rear, front = runs["multibody"]["mean_normal_loads_mid_ramp_N"]
    zr, zf = load_bike(BIKE).static_normal_loads_N()
    assert front < zf - 5 and rear > zr + 5  # load transfer to the rear while accelerating


# ---- pieces (default run, cheap) ---------------------------------------------------------------------
def test_common_initial_gives_all_twelve_states():
    ini = common_initial({"roll_rate_rad_s": 0.05})
    assert len(ini) == 12 and ini["roll_rate_rad_s"] == 0.05 and ini["yaw_rate_rad_s"] == 0.0
    with pytest.raises(ValueError, match="unknown states"):
        common_initial({"pitch_rad": 0.1})


def test_saturation_scaling_makes_the_reduced_model_self_similar(bike):
    from bikes.reduced import ReducedBicycle

    half = saturation_scaled(bike, 0.5)
    t_full, t_half = bike.tyres.make(), half.tyres.make()
    for a, g in ((0.01, 0.0), (0.08, 0.2), (-0.3, 0.05)):
        f, h = t_full.evaluate_scalar(2 * a, 2 * g), t_half.evaluate_scalar(a, g)
        assert h[0] == pytest.approx(0.5 * f[0], rel=1e-12) and h[1] == pytest.approx(0.5 * f[1], rel=1e-12)
    assert saturation_scaled(bike, 1.0) is bike
    ini = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}
    a = ReducedBicycle(bike).simulate(15.0, 3.0, initial=ini)
    b = ReducedBicycle(half).simulate(15.0, 3.0, initial={k: v / 2 for k, v in ini.items()})
    assert max(abs(x - 2 * y) for x, y in zip(a.steer_rad, b.steer_rad)) < 1e-6 * max(abs(a.steer_rad))


def test_wobble_onset_of_a_synthetic_ramp():
    import numpy as np

    from bikes.result import SimulationResult
    from bikes.speed import LinearRamp

    ramp = LinearRamp(13.0, 15.0, 0.1)
    t = np.arange(0.0, 25.0, 0.005)
    env = np.radians(0.1) * np.exp(0.2 * np.clip(t - 5.0, 0.0, None))  # grows from t = 5 s
    res = SimulationResult(t_s=t, outputs={"steer_rad": env * np.sin(2 * math.pi * 7.8 * t)}, status="completed",
                           message="", model="synthetic")
    o = wobble_onset(res, ramp, 0.5)
    t_expected = 5.0 + math.log(5.0) / 0.2
    assert o["onset_time_s"] == pytest.approx(t_expected, abs=0.05)
    assert o["onset_speed_m_s"] == pytest.approx(ramp.speed_m_s(t_expected), abs=0.01)
    assert wobble_onset(res, ramp, 100.0)["onset_speed_m_s"] is None


def _cli(*argv):
    from analysis.cli import UsageError

    parser = argparse.ArgumentParser(prog="shimmy")
    add_cli(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["compare", *argv])
    try:
        return args.func(args)
    except UsageError as exc:
        return str(exc)


def test_cli_json_side_by_side(capsys):
    assert _cli("--bike", BIKE, "--speeds", "15", "--parts", "linear", "--no-isolate", "--json") == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bike"] == BIKE and out["settings"]["speeds_m_s"] == [15.0]
    rows = {r["quantity"]: r for r in out["rows"]}
    wob = rows["small-amplitude wobble growth rate"]
    assert {"reduced", "multibody", "difference", "relative_difference", "tolerance", "verdict"} <= set(wob)
    assert wob["verdict"] == "holds" and wob["difference"] == pytest.approx(wob["multibody"] - wob["reduced"])
    assert _cli("--bike", BIKE, "--speeds", "15", "--parts", "linear", "--no-isolate") == 0
    text = capsys.readouterr().out
    assert "| quantity | v [m/s] | reduced | multibody | difference | tolerance | verdict |" in text


def test_cli_usage_errors():
    assert "--speeds" in _cli("--speeds", "a,b")
    assert "--duration" in _cli("--duration", "5")
    assert "--parts" in _cli("--parts", "linear,bogus")
    assert "--ramp" in _cli("--ramp", "13:15")
    assert "--speeds: got 0; every value must be a finite number in (0, 40] m/s" in _cli("--speeds", "0,15")


def test_row_verdicts():
    r = Row("x", 1.0, "Hz", 10.0, 10.15, 0.02)
    assert r.difference == pytest.approx(0.15) and r.relative == pytest.approx(0.015)
    assert Row("x", 1.0, "", "wobble", None).difference is None
    assert NA == "n/a"
