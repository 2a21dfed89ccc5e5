"""The held-out (leave-one-out) check of the calibration: the committed record is what the code computes
for today's model, and its fits are honest (the left-out target was not fitted, the others were met)."""
from importlib import resources

import pytest

from analysis.calibration import PAPER_TARGETS, PLAUSIBLE_BOUNDS, achieved_values, calibrate
from analysis.holdout import ALL_TARGETS, HoldoutResult, holdout_settings
from bikes import load_bike

RECORD = resources.files("analysis").joinpath("data", "holdout_racing-hands-on_linear.json")


@pytest.fixture(scope="module")
def record():
    return HoldoutResult.load(RECORD)


@pytest.fixture(scope="module")
def measured():
    return load_bike("racing-hands-on-measured")


def test_record_has_the_settings_of_the_code(record, measured):
    assert record.stage == "linear"
    assert record.settings == holdout_settings(measured, "linear")
    assert {f.left_out for f in record.fits} == {None, *PAPER_TARGETS}


def test_left_out_target_not_fitted_and_the_others_met(record):
    for fit in record.fits:
        assert fit.left_out not in fit.fitted
        assert set(fit.fitted) == set(PAPER_TARGETS) - {fit.left_out}
        for k in fit.fitted:  # 0.01 m/s and 0.5 % : the linear stage meets its targets
            if k == "wobble_frequency_hz" and fit.achieved["H_wobble_m_s"] is None:
                assert "no wobble Hopf point" in fit.note  # fitted at 13.23 m/s, undefined without the point
                continue
            tol = 0.005 * ALL_TARGETS[k] if k.endswith("_hz") else 0.01
            assert fit.achieved[k] == pytest.approx(ALL_TARGETS[k], abs=tol), (fit.left_out, k)


def test_recorded_values_are_todays_model_at_the_recorded_parameters(record, measured):
    """A change of the model that moves any recorded linear number by 1e-6 makes the record stale."""
    for fit in record.fits:
        now = achieved_values(measured.with_overrides(fit.values))
        for k in PAPER_TARGETS:
            assert (now[k] is None) == (fit.achieved[k] is None), (fit.left_out, k)
            if now[k] is not None:
                assert float(now[k]) == pytest.approx(fit.achieved[k], abs=1e-6), (fit.left_out, k)


def test_one_left_out_fit_reproduces(record, measured):
    """Refit with the wobble frequency left out (stage 1, 8 starts, ~15 s): same parameters, same prediction."""
    fit = record.fit("wobble_frequency_hz")
    st = record.settings
    targets = {k: v for k, v in PAPER_TARGETS.items() if k != "wobble_frequency_hz"}
    res = calibrate(measured, free=st["free"], targets=targets, starts=st["starts"], seed=st["seed"],
                    prior_weight=st["prior_weight"], progress=False, record_nonlinear=False)
    for path, value in fit.values.items():
        lo, hi, _ = PLAUSIBLE_BOUNDS[path]
        assert res.values[path] == pytest.approx(value, abs=1e-3 * (hi - lo)), path
    assert float(res.achieved["wobble_frequency_hz"]) == pytest.approx(fit.predicted, abs=1e-3)


@pytest.mark.slow
def test_whole_linear_record_recomputes(record, measured, tmp_path):
    from analysis.holdout import leave_one_out

    again = leave_one_out(measured, "linear", progress=False)
    for fit in record.fits:
        new = again.fit(fit.left_out)
        for k, v in fit.achieved.items():
            same = (new.achieved[k] is None) == (v is None)
            assert same and (v is None or new.achieved[k] == pytest.approx(v, abs=2e-3)), (fit.left_out, k)
