"""Pieces of the weave-frequency / wobble-phase study (`analysis.fidelity`)."""
import numpy as np
import pytest

from analysis.fidelity import Sensitivities, mean_frequency_hz


def test_mean_frequency_of_a_sine():
    t = np.arange(0.0, 100.0, 0.002)
    assert mean_frequency_hz(t, 0.3 + np.sin(2 * np.pi * 0.8736 * t + 0.4)) == pytest.approx(0.8736, rel=1e-6)
    assert mean_frequency_hz(t[:100], np.sin(2 * np.pi * 0.1 * t[:100])) is None


def test_phase_derivatives_wrap():
    s = Sensitivities(base={"wobble_phase_15_deg": -179.0, "x": 1.0},
                      rows={"p": {"step": 0.5, "quantities": {"wobble_phase_15_deg": 179.0, "x": 2.0}}})
    assert s.derivative("p", "wobble_phase_15_deg") == pytest.approx(-4.0)  # -179 -> 179 is -2 deg
    assert s.derivative("p", "x") == pytest.approx(2.0)
    assert s.derivative("q", "x") is None
