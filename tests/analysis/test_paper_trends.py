"""Paper Figures 11-12, from the linear eigenvalues (labels from the eigenvectors): the weave frequency
rises with speed and hardly depends on k_beta; the wobble frequency rises with k_beta and, in the
paper, depends only weakly on speed (section 3.3)."""
import numpy as np
import pytest

from analysis.stability import REDUCED_ANGLES, WEAVE, WOBBLE, modes
from bikes import load_bike
from bikes.reduced import ReducedBicycle

SPEEDS_M_S = (10.0, 12.5, 15.0, 17.5, 20.0)
K_BETAS_NM_RAD = (3500.0, 4784.2, 6000.0)  # the paper's k_beta window and its nominal value


@pytest.fixture(scope="module")
def frequencies_hz():
    """{label: array (k_beta, speed)} of the least-damped weave and wobble pairs of racing-hands-on."""
    out = {WEAVE: np.zeros((3, 5)), WOBBLE: np.zeros((3, 5))}
    for i, k in enumerate(K_BETAS_NM_RAD):
        model = ReducedBicycle(load_bike("racing-hands-on", {"k_beta_Nm_rad": k}))
        for j, v in enumerate(SPEEDS_M_S):
            ms = modes(model.straight_running_jacobian(v), REDUCED_ANGLES)
            for label in out:
                best = max((m for m in ms if m.label == label), key=lambda m: m.eigenvalue.real)
                out[label][i, j] = best.frequency_hz
    return out


def test_weave_frequency_rises_with_speed_not_with_k_beta(frequencies_hz):
    we = frequencies_hz[WEAVE]
    assert np.all(np.diff(we, axis=1) > 0), we  # rises with speed at every k_beta
    assert np.all(we[:, -1] / we[:, 0] > 1.5), we  # by much: 0.71 -> 1.33 Hz from 10 to 20 m/s
    assert np.all(np.ptp(we, axis=0) / we.mean(axis=0) < 0.02), we  # k_beta 3500-6000 moves it by < 2 %


def test_wobble_frequency_rises_with_k_beta(frequencies_hz):
    wo = frequencies_hz[WOBBLE]
    assert np.all(np.diff(wo, axis=0) > 0), wo


@pytest.mark.xfail(strict=True, reason=(
    "measured: the wobble frequency rises by 17 % from 10 to 20 m/s (7.35 -> 8.53 Hz at 4784.2 N m/rad), as much "
    "as over the whole k_beta window (3500 -> 6000 N m/rad: +15 % at 10 m/s); the paper's Figure 12 shows it "
    "nearly independent of speed"))
def test_wobble_frequency_depends_weakly_on_speed(frequencies_hz):
    wo = frequencies_hz[WOBBLE]
    over_speed = wo[:, -1] / wo[:, 0] - 1
    over_k_beta = wo[-1, :] / wo[0, :] - 1
    assert over_speed.max() < 0.5 * over_k_beta.min(), (over_speed, over_k_beta)
