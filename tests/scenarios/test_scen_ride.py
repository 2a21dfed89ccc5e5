"""Rides with random road kicks: reproducible, continuous with the unkicked run, floor where stable."""
import numpy as np
import pytest

from bikes import load_bike
from bikes.reduced import ReducedBicycle
from scenarios.profiles import Shifted, ramp
from scenarios.ride import Kicks, simulate_ride


@pytest.fixture(scope="module")
def model():
    return ReducedBicycle(load_bike("benchmark", {"k_beta_Nm_rad": 4784.2}))


def test_kicks_are_reproducible_and_chunks_join(model):
    prof = ramp(15.0, 13.0, 0.5)
    kicks = Kicks(std=0.01, interval_s=0.25, seed=4)
    a = simulate_ride(model, prof, 3.0, kicks=kicks)
    b = simulate_ride(model, prof, 3.0, kicks=kicks)
    c = simulate_ride(model, prof, 3.0, kicks=Kicks(std=0.01, interval_s=0.25, seed=5))
    plain = model.simulate(prof, 3.0)
    assert a.t_s.size == plain.t_s.size and np.allclose(a.t_s, plain.t_s)
    assert np.array_equal(a.steer_rad, b.steer_rad)
    assert not np.allclose(a.steer_rad, c.steer_rad)
    first = a.t_s < 0.25  # before the first kick: identical to the plain run
    assert np.allclose(a.steer_rad[first], plain.steer_rad[first], atol=1e-12)
    assert np.allclose(a.speed_m_s, plain.speed_m_s)
    # the one run equals the chunked construction: up to the kick, then a restart from the end state
    # with the first increment added to the steer rate (the sample at the kick time is the kicked state)
    head = model.simulate(prof, 0.25)
    state = dict(zip(head.state_names, head.states[:, -1]))
    state["steer_rate_rad_s"] += kicks.increments(12)[0]
    tail = model.simulate(Shifted(prof, 0.25), 0.25, initial=state)
    k = int(np.searchsorted(a.t_s, 0.25))
    assert np.allclose(a.states[:, k], tail.states[:, 0], rtol=0, atol=1e-12)
    n = tail.t_s.size - 1  # up to the next kick (its sample holds the next kicked state)
    assert np.allclose(a.states[:, k:k + n], tail.states[:, :n], rtol=1e-9, atol=1e-12)
    jump = a.steer_rate_rad_s[k] - plain.steer_rate_rad_s[k]
    assert jump == pytest.approx(kicks.increments(12)[0], rel=1e-9)
    assert a.parameters["disturbance"]["std"] == 0.01


def test_kicks_keep_a_floor_where_straight_running_is_stable(model):
    res = simulate_ride(model, 14.5, 20.0, initial={}, kicks=Kicks(std=0.01, seed=1))
    late = res.t_s > 5
    rms = np.sqrt(np.mean(res.lateral_acceleration_g[late] ** 2))
    assert 1e-3 < rms < 0.1  # neither decayed to nothing nor grown into a wobble
    plain = model.simulate(14.5, 20.0)
    assert np.abs(plain.lateral_acceleration_g[plain.t_s > 15]).max() < 1e-4  # the kick-free run decays


def test_bad_kicks(model):
    with pytest.raises(ValueError, match="disturbance.std"):
        Kicks(std=-1.0)
    with pytest.raises(ValueError, match="not a state"):
        simulate_ride(model, 14.0, 1.0, kicks=Kicks(std=0.01, state="pedal_rate"))
