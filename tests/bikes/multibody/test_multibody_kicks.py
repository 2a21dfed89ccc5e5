"""Kicks inside one multibody run (`MultibodyBicycle.simulate(kicks=...)`), against a restart from the
kicked state and against the reduced model given the same kicks."""
import numpy as np
import pytest

import exudyn  # noqa: E402,F401  (a core dependency: missing, it fails the run instead of skipping)

from bikes import load_bike  # noqa: E402
from bikes.kicks import KickSchedule  # noqa: E402
from bikes.multibody import MultibodyBicycle  # noqa: E402
from bikes.reduced import ReducedBicycle  # noqa: E402
from scenarios.ride import Kicks, simulate_ride  # noqa: E402

# both models from exact straight running: no yaw rate, lateral velocity or tyre state
STRAIGHT = {"yaw_rate_rad_s": 0.0, "lateral_velocity_m_s": 0.0, "slip_rear_rad": 0.0, "slip_front_rad": 0.0,
            "camber_rear_rad": 0.0, "camber_front_rad": 0.0}


def test_a_kick_equals_a_restart_from_the_kicked_state():
    """Ideal contact (the Whipple bicycle at 5 m/s): a restart from a run's end state reproduces it
    exactly, so a steer-rate kick inside the run must give the restarted run. Measured: within 4e-4 of
    the peak (the trapezoidal rule's first step after the kick starts from the accelerations before it)."""
    mb = MultibodyBicycle(load_bike("benchmark"), contact="ideal")
    one = mb.simulate(5.0, 1.5, kicks=KickSchedule("steer_rate_rad_s", (0.5,), (0.1,)))
    head = mb.simulate(5.0, 0.5)
    state = {n: float(x) for n, x in zip(head.state_names, head.states[:, -1])
             if n not in ("yaw_rate_rad_s", "lateral_velocity_m_s", "pitch_rad")}  # these follow from rolling
    state["steer_rate_rad_s"] += 0.1
    tail = mb.simulate(5.0, 1.0, initial=state)
    k = int(np.searchsorted(one.t_s, 0.5))
    assert np.allclose(one.states[:, k - 1], head.states[:, -2], atol=1e-12)  # before the kick: the same run
    for name in ("steer_rate_rad_s", "roll_rate_rad_s", "yaw_rate_rad_s", "steer_rad"):
        a, b = getattr(one, name)[k:], getattr(tail, name)  # from the kicked state on
        assert np.abs(a - b).max() < 1e-3 * np.abs(b).max(), name


def test_both_models_answer_the_same_kick_alike():
    """Racing bicycle at 14 m/s, linear range: the small-amplitude dynamics of the two models agree
    (rates within 0.6 %, frequencies 0.02 %, docs/cross-check.md), so must their response to the same
    steer-rate kick. Measured over 2 s after it: steer rate within 2.0 %, roll rate 0.9 %, yaw rate 1.6 %
    of the peak."""
    bike = load_bike("racing-hands-on")
    kick = KickSchedule("steer_rate_rad_s", (0.5,), (0.01,))
    mb = MultibodyBicycle(bike, contact="tyre").simulate(14.0, 2.5, initial=dict(STRAIGHT), kicks=kick)
    red = ReducedBicycle(bike).simulate(14.0, 2.5, initial={}, kicks=kick)
    k = int(np.searchsorted(mb.t_s, 0.5))
    for name, tol in (("steer_rate_rad_s", 0.03), ("roll_rate_rad_s", 0.015), ("yaw_rate_rad_s", 0.025)):
        a, b = getattr(mb, name), getattr(red, name)
        assert np.abs(a[:k]).max() < 1e-12  # nothing moves before the kick
        a, b = a[k:], b[k:]
        assert np.abs(a - b).max() < tol * np.abs(b).max(), name


def test_a_ride_restarts_from_a_compliant_end_state_and_rejects_unknown_kicks():
    """The end state of a compliant-tyre run (its pitch off the rigid contact's by the tyre deflection)
    starts the next ride; a state the multibody cannot kick is a one-line error."""
    mb = MultibodyBicycle(load_bike("racing-hands-on"), contact="tyre")
    first = simulate_ride(mb, 14.0, 2.0, kicks=Kicks(std=0.01, seed=3))
    end = {n: float(x) for n, x in zip(first.state_names, first.states[:, -1])}
    again = simulate_ride(mb, 14.0, 0.5, initial=end, kicks=Kicks(std=0.01, seed=3))
    assert again.status == "completed", again.message
    with pytest.raises(ValueError, match="not a state"):
        simulate_ride(mb, 14.0, 0.5, kicks=Kicks(std=0.01, state="pitch_rad"))
