"""The multibody's compliant tyre contact (radial spring-dampers, `normal_load="compliant"`).

References are independent of the code under test: the moment balance of `Bike.static_normal_loads_N`
(straight running), the quasi-static load transfer of an accelerating rigid bicycle m a h / w, and the
reduced model's small-amplitude eigenvalues (the radial tyre dynamics does not couple with the
lateral motion at first order in straight running).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import exudyn  # noqa: E402,F401  (a core dependency: missing, it fails the run instead of skipping)

from bikes import load_bike  # noqa: E402
from bikes.multibody import MultibodyBicycle  # noqa: E402
from bikes.multibody.model import (NORMAL_LOADS, TYRE_VERTICAL_STIFFNESS_N_M,  # noqa: E402
                                   TYRE_VERTICAL_DAMPING_NS_M)
from bikes.result import COMPLETED, FELL  # noqa: E402
from bikes.speed import LinearRamp  # noqa: E402


@pytest.fixture(scope="module")
def bike():
    return load_bike("racing-hands-on")


def test_compliant_is_the_default_and_the_normal_constraint_is_released(bike):
    model = MultibodyBicycle(bike, contact="tyre")
    assert model.normal_load == "compliant" and "compliant" in NORMAL_LOADS
    assert model.k_z_N_m == TYRE_VERTICAL_STIFFNESS_N_M and model.c_z_Ns_m == TYRE_VERTICAL_DAMPING_NS_M


def test_straight_running_carries_the_static_loads(bike):
    """No kick: the preloaded springs hold the nominal geometry, so the loads are the moment balance's."""
    res = MultibodyBicycle(bike, contact="tyre").simulate(15.0, 1.0, initial={})
    assert res.status == COMPLETED, res.summary()
    zr, zf = bike.static_normal_loads_N()
    assert res.Fz_rear_N == pytest.approx(np.full(res.t_s.size, zr), abs=0.05)
    assert res.Fz_front_N == pytest.approx(np.full(res.t_s.size, zf), abs=0.05)
    assert np.abs(res.pitch_rad).max() < 1e-6


def test_acceleration_transfers_load_to_the_rear_as_m_a_h_over_w(bike):
    """Mid-ramp (1 m/s^2) the front tyre carries m a h / w less than statically, h the height of the
    bicycle's mass centre (wheels included): the quasi-static balance of a rigid bicycle."""
    a = 1.0
    res = MultibodyBicycle(bike, contact="tyre").simulate(LinearRamp(10.0, 12.0, a, t_start_s=0.5), 2.0, initial={})
    assert res.status == COMPLETED, res.summary()
    sel = (res.t_s > 1.5) & (res.t_s < 2.3)
    masses = [(bike.rear_wheel.mass_kg, -bike.rear_wheel.radius_m),
              (bike.front_wheel.mass_kg, -bike.front_wheel.radius_m),
              (bike.rear_frame.mass_kg, bike.rear_frame.com_z_m), (bike.front_frame.mass_kg, bike.front_frame.com_z_m)]
    m = sum(mi for mi, _ in masses)
    h = -sum(mi * zi for mi, zi in masses) / m  # benchmark axes: z down
    expected = m * a * h / bike.geometry.wheelbase_m
    zr, zf = bike.static_normal_loads_N()
    # measured 90.8 / 90.6 N against 91.9 N (-1.2 %): the wheels' spin-up torques (I_yy a / r) are left
    # out of m a h / w
    assert zf - res.Fz_front_N[sel].mean() == pytest.approx(expected, rel=0.03)
    assert res.Fz_rear_N[sel].mean() - zr == pytest.approx(expected, rel=0.03)


def test_small_amplitude_wobble_unchanged_by_the_tyre_springs(bike):
    """At first order the radial dynamics decouples from the lateral motion: the identified wobble
    eigenvalue at 15 m/s is that of the static-load multibody and of the reduced model (2 %)."""
    from analysis.compare import decay_time_s, identify_weave_wobble, reduced_modes
    from bikes.reduced import ReducedBicycle

    red = ReducedBicycle(bike)
    exact = reduced_modes(red, 15.0)["wobble"]
    t_from = decay_time_s(red, 15.0)
    for load in ("compliant", "static"):
        lam = identify_weave_wobble(MultibodyBicycle(bike, contact="tyre", normal_load=load), 15.0, t_from)
        w = lam[np.argmin(np.abs(lam - exact))]
        assert w.real == pytest.approx(exact.real, rel=0.02), load
        assert w.imag == pytest.approx(exact.imag, rel=0.02), load


def test_a_fall_with_compliant_tyres_is_a_result(bike):
    res = MultibodyBicycle(bike, contact="tyre").simulate(4.0, 6.0, initial={"roll_rad": 0.2})
    assert res.status == FELL, res.summary()
    assert res.fall_time_s is not None and 0 < res.fall_time_s < 6.0
    assert "roll" in res.message or "lifts off" in res.message


@pytest.mark.parametrize("kw, field", [({"tyre_vertical_stiffness_N_m": 0.0}, "tyre_vertical_stiffness_N_m"),
                                       ({"tyre_vertical_stiffness_N_m": math.inf}, "tyre_vertical_stiffness_N_m"),
                                       ({"tyre_vertical_damping_Ns_m": -1.0}, "tyre_vertical_damping_Ns_m"),
                                       ({"normal_load": "soft"}, "normal_load")])
def test_bad_contact_settings_name_the_field(bike, kw, field):
    with pytest.raises(ValueError, match=field):
        MultibodyBicycle(bike, contact="tyre", **kw)


def test_output_step_must_be_a_whole_number_of_solver_steps(bike):
    with pytest.raises(ValueError, match="whole multiple of step_s"):
        MultibodyBicycle(bike, contact="tyre").simulate(15.0, 1.0, step_s=2e-3, output_step_s=5e-3)
