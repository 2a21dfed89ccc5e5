"""Spectra, amplitudes and regime classification on signals whose answer is known."""
import math
import re

import numpy as np
import pytest

from analysis.regimes import BOTH, DIVERGING, STABLE, WEAVE, WOBBLE, RegimeThresholds, classify
from analysis.spectrum import amplitude_spectrum
from bikes.result import SimulationResult

T = np.arange(0.0, 20.0, 0.002)


def test_peak_frequency_and_amplitude_of_a_sine():
    s = amplitude_spectrum(T, 0.3 * np.sin(2 * math.pi * 7.77 * T + 0.4))
    assert s.peaks_hz[0] == pytest.approx(7.77, abs=0.01)
    assert s.peak_amplitudes[0] == pytest.approx(0.3, rel=0.05)


def test_harmonics_and_combination_tones_are_not_modes():
    x = (np.sin(2 * math.pi * 0.91 * T) + 0.3 * np.sin(2 * math.pi * 2 * 0.91 * T)
         + 0.2 * np.sin(2 * math.pi * 3 * 0.91 * T))
    s = amplitude_spectrum(T, x)
    assert len(s.peaks_hz) == 1 and s.peaks_hz[0] == pytest.approx(0.91, abs=0.01)
    y = (np.sin(2 * math.pi * 0.93 * T) + 0.5 * np.sin(2 * math.pi * 7.75 * T)
         + 0.1 * np.sin(2 * math.pi * (7.75 - 0.93) * T))
    peaks = amplitude_spectrum(T, y).peaks_hz
    assert peaks[0] == pytest.approx(0.93, abs=0.01) and peaks[1] == pytest.approx(7.75, abs=0.01)
    assert len(peaks) == 2


def synthetic(roll_rate, yaw_rate, steer, beta=None, status="completed"):
    zero = np.zeros_like(T)
    outputs = dict(roll_rate_rad_s=roll_rate, yaw_rate_rad_s=yaw_rate, steer_rad=steer,
                   beta_rad=zero if beta is None else beta, lateral_acceleration_g=zero)
    return SimulationResult(t_s=T, outputs=outputs, status=status, message="", model="synthetic")


def test_regimes():
    w1, w2 = 2 * math.pi * 0.91, 2 * math.pi * 7.77
    weave = synthetic(0.2 * np.cos(w1 * T), 0.1 * np.sin(w1 * T), 0.01 * np.sin(w1 * T))
    r = classify(weave)
    assert r.regime == WEAVE and r.weave_frequency_hz == pytest.approx(0.91, abs=0.01)
    assert r.phase_roll_vs_yaw_rate_deg == pytest.approx(90, abs=2)  # cos leads sin by 90 deg
    wobble = synthetic(-0.05 * np.sin(w2 * T), 0.1 * np.sin(w2 * T), 0.02 * np.sin(w2 * T))
    r = classify(wobble)
    assert r.regime == WOBBLE and r.wobble_frequency_hz == pytest.approx(7.77, abs=0.01)
    assert abs(r.phase_roll_vs_yaw_rate_deg) == pytest.approx(180, abs=2)
    assert r.amplitudes["steer_deg"] == pytest.approx(math.degrees(0.02), rel=1e-3)
    both = synthetic(0.2 * np.cos(w1 * T) - 0.05 * np.sin(w2 * T), 0.1 * np.sin(w1 * T), 0.02 * np.sin(w2 * T))
    assert classify(both).regime == BOTH
    decay = np.exp(-T) * 0.1 * np.sin(w2 * T)
    assert classify(synthetic(decay, decay, decay)).regime == STABLE
    grow = 1e-4 * np.exp(0.4 * T) * np.sin(w1 * T)
    assert classify(synthetic(grow, grow, grow)).regime == DIVERGING
    fell = synthetic(decay, decay, decay, status="fell")
    assert classify(fell).regime == DIVERGING


W_WEAVE, W_WOBBLE = 2 * math.pi * 0.93, 2 * math.pi * 7.75
NO_DECAY_CHECK = RegimeThresholds(decay_ratio=0.0)  # the classification before the decay check


def _weave_plus(steer_wobble, roll_wobble=None):
    """A steady weave (roll rate 0.2 rad/s, 0.93 Hz) plus a wobble-band steer signal."""
    roll = 0.2 * np.cos(W_WEAVE * T) + (-2.0 * steer_wobble if roll_wobble is None else roll_wobble)
    return synthetic(roll, 0.1 * np.sin(W_WEAVE * T), 0.01 * np.sin(W_WEAVE * T) + steer_wobble)


def test_steady_weave_with_a_decaying_wobble_is_weave():
    """The wobble decays by e^-1 from one half of the steady window (12-20 s) to the other: a transient
    onto the weave cycle, above the wobble floor over the whole window, and not a torus."""
    res = _weave_plus(0.05 * np.exp(-0.25 * T) * np.sin(W_WOBBLE * T))
    assert classify(res, NO_DECAY_CHECK).regime == BOTH  # what the floor alone says
    r = classify(res)
    assert r.regime == WEAVE and r.decaying == ("wobble",)
    assert r.wobble_frequency_hz is None and r.frequencies_hz == (r.weave_frequency_hz,)
    assert r.weave_frequency_hz == pytest.approx(0.93, abs=0.01)
    m = re.fullmatch(r"wobble decaying \(([0-9.e+-]+) -> ([0-9.e+-]+) deg steer.*\): transient", r.message)
    assert m, r.message
    first, second = map(float, m.groups())
    assert second / first == pytest.approx(math.exp(-0.25 * 4.0), rel=0.1)  # halves 4 s apart
    assert second > math.degrees(RegimeThresholds().wobble_floor_rad)  # decaying, not yet below the floor


def test_steady_wobble_with_a_decaying_weave_is_wobble():
    res = synthetic(0.5 * np.exp(-0.25 * T) * np.cos(W_WEAVE * T) - 0.05 * np.sin(W_WOBBLE * T),
                    0.1 * np.sin(W_WOBBLE * T), 0.02 * np.sin(W_WOBBLE * T))
    assert classify(res, NO_DECAY_CHECK).regime == BOTH
    r = classify(res)
    assert r.regime == WOBBLE and r.decaying == ("weave",) and r.weave_frequency_hz is None
    assert r.message.startswith("weave decaying (") and r.message.endswith("deg/s roll rate over the steady "
                                                                             "window's halves): transient")


def test_steady_weave_and_steady_wobble_is_weave_plus_wobble():
    r = classify(_weave_plus(0.02 * np.sin(W_WOBBLE * T)))
    assert r.regime == BOTH and r.decaying == () and r.message == ""
    assert r.weave_frequency_hz == pytest.approx(0.93, abs=0.01)
    assert r.wobble_frequency_hz == pytest.approx(7.75, abs=0.01)


@pytest.mark.parametrize("beat_hz", [0.93, 0.3])
@pytest.mark.parametrize("phase", [0.0, 1.6, 3.1, 4.7])
def test_beating_torus_is_weave_plus_wobble(beat_hz, phase):
    """Quasi-periodic torus motion: the wobble envelope beats between 0.2 and 1.8 times its mean, at the
    weave frequency (combination tones 7.75 +- 0.93 Hz) or slowly (0.3 Hz: a beat period of 3.3 s
    against halves of 4 s), from any phase of the beat: not a decay."""
    envelope = 1.0 + 0.8 * np.cos(2 * math.pi * beat_hz * T + phase)
    r = classify(_weave_plus(0.02 * envelope * np.sin(W_WOBBLE * T)))
    assert r.regime == BOTH and r.decaying == (), (r.regime, r.message)
    assert r.wobble_frequency_hz == pytest.approx(7.75, abs=0.02)


def test_growing_wobble_on_a_weave_still_diverges():
    r = classify(_weave_plus(1e-3 * np.exp(0.3 * T) * np.sin(W_WOBBLE * T)))
    assert r.regime == DIVERGING and r.message.startswith("oscillation still growing")


def test_harmonics_of_a_large_weave_in_the_steer_are_not_a_wobble():
    """A large weave cycle distorts the steer: its 7th harmonic (6.51 Hz) lies in the wobble band and
    above the wobble floor, yet it is the weave (the multibody's 13.5 m/s cycle had one at 6.65 Hz)."""
    from analysis.spectrum import harmonics_hz

    assert harmonics_hz(0.93, 3.0, 20.0) == pytest.approx([k * 0.93 for k in range(4, 22)])
    distorted = _weave_plus(0.003 * np.sin(7 * W_WEAVE * T) + 0.002 * np.sin(5 * W_WEAVE * T), roll_wobble=0.0)
    r = classify(distorted)
    assert r.regime == WEAVE, (r.regime, r.frequencies_hz)
    # the same content 0.4 Hz away from any harmonic is a wobble
    detuned = _weave_plus(0.003 * np.sin((7 * W_WEAVE + 2 * math.pi * 0.4) * T), roll_wobble=0.0)
    r = classify(detuned)
    assert r.regime == BOTH and r.wobble_frequency_hz == pytest.approx(7 * 0.93 + 0.4, abs=0.02)
