"""Downhill longitudinal dynamics against closed forms."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from scenarios.longitudinal import Brake, DownhillRide, Longitudinal, Road, SitUp, downhill_profile

G = 9.81


def drive(slope_deg, crr):
    th = math.radians(slope_deg)
    return G * (math.sin(th) - crr * math.cos(th))


def test_terminal_speed_and_tanh_solution():
    m, cda, rho, crr, th = 90.0, 0.3, 1.2, 0.004, 6.0
    params = Longitudinal(mass_kg=m, cda_m2=cda, air_density_kg_m3=rho, crr=crr)
    vt = math.sqrt(2 * m * G * (math.sin(math.radians(th)) - crr * math.cos(math.radians(th))) / (rho * cda))
    assert params.terminal_speed_m_s(th) == pytest.approx(vt, rel=1e-12)
    ride = DownhillRide(5.0, 300.0, Road.constant(th), params)
    prof = ride.profile()
    t = np.linspace(0, 300, 301)
    # m v' = m g' - k v^2  =>  v = vt tanh(g' t / vt + atanh(v0 / vt))
    exact = vt * np.tanh(drive(th, crr) * t / vt + np.arctanh(5.0 / vt))
    assert np.abs(prof.speeds(t) - exact).max() < 1e-5
    assert prof.speed_m_s(300.0) == pytest.approx(vt, rel=1e-6)


def test_no_drag_constant_slope_is_uniform_acceleration():
    prof = downhill_profile(3.0, 20.0, slope_deg=4.0, air_density_kg_m3=0.0, crr=0.005)
    t = np.linspace(0, 20, 41)
    a = drive(4.0, 0.005)
    assert np.abs(prof.speeds(t) - (3.0 + a * t)).max() < 1e-8
    assert np.abs(prof.accelerations(t[:-1]) - a).max() < 1e-12


def test_brake_from_a_time_no_drag():
    m, F = 80.0, 40.0
    ride = DownhillRide(10.0, 30.0, Road.constant(5.0), Longitudinal(mass_kg=m, air_density_kg_m3=0.0),
                        (Brake(t_s=10.0, force_N=F, until_s=20.0),))
    p = ride.profile()
    a0 = drive(5.0, 0.004)
    expected = lambda t: 10.0 + a0 * t - F / m * np.clip(t - 10.0, 0, 10.0)  # noqa: E731
    t = np.linspace(0, 30, 61)
    assert np.abs(p.speeds(t) - expected(t)).max() < 1e-8
    assert p.acceleration_m_s2(15.0) == pytest.approx(a0 - F / m)
    assert p.acceleration_m_s2(25.0) == pytest.approx(a0)


def test_sit_up_changes_the_terminal_speed():
    params = Longitudinal(mass_kg=85.0)
    ride = DownhillRide(12.0, 400.0, Road.constant(5.0), params, (SitUp(t_s=200.0, cda_m2=0.45),))
    tab = ride.table()
    v = lambda t: float(np.interp(t, tab["t_s"], tab["speed_m_s"]))  # noqa: E731
    assert v(199.0) == pytest.approx(params.terminal_speed_m_s(5.0), rel=1e-4)
    assert v(400.0) == pytest.approx(params.terminal_speed_m_s(5.0, cda_m2=0.45), rel=1e-4)
    ratio = params.terminal_speed_m_s(5.0, 0.45) / params.terminal_speed_m_s(5.0)
    assert ratio == pytest.approx(math.sqrt(0.30 / 0.45))


def test_slope_table_energy_balance_without_drag():
    # no drag: v^2 / 2 = v0^2 / 2 + g int_0^s (sin th - crr cos th) ds'
    road = Road([0, 100, 150, 400], [8.0, 8.0, 1.0, -2.0])
    ride = DownhillRide(8.0, 40.0, road, Longitudinal(air_density_kg_m3=0.0, crr=0.004))
    tab = ride.table()
    for k in (500, 1500, 2500, 4000):
        s = tab["s_m"][k]
        work, _ = quad(lambda x: G * (math.sin(road.slope_rad(x)) - 0.004 * math.cos(road.slope_rad(x))), 0, s,
                       points=[100, 150], limit=200)
        assert 0.5 * tab["speed_m_s"][k] ** 2 == pytest.approx(0.5 * 8.0 ** 2 + work, rel=1e-7)


def test_tabulated_acceleration_is_the_derivative_of_the_speed():
    ride = DownhillRide(12.0, 25.0, Road([0, 130, 170, 2000], [6, 6, 2, 2]), Longitudinal(mass_kg=90.6),
                        (SitUp(10.0), Brake(12.0, 25.0, 20.0)))
    tab = ride.table()
    dv = np.gradient(tab["speed_m_s"], tab["t_s"])
    smooth = np.ones_like(dv, bool)
    for tb in (10.0, 12.0, 20.0):
        smooth &= np.abs(tab["t_s"] - tb) > 0.03
    assert np.abs(dv - tab["acceleration_m_s2"])[smooth].max() < 2e-3


@pytest.mark.parametrize("make, field", [
    (lambda: Longitudinal(mass_kg=-80), "mass_kg"),
    (lambda: Longitudinal(cda_m2=0.0), "cda_m2"),
    (lambda: Longitudinal(crr=0.2), "crr"),
    (lambda: Road.constant(45.0), "slope_deg"),
    (lambda: Road([0, 10, 5], [1, 2, 3]), "s_m"),
    (lambda: DownhillRide(12.0, 10.0, actions=(SitUp(20.0),)), "t_s"),
    (lambda: Brake(t_s=5.0, force_N=-3.0), "force_N"),
    (lambda: DownhillRide(12.0, 10.0, params=Longitudinal(mass_kg=80), actions=(Brake(1.0, 2000.0),)), "force_N"),
])
def test_bad_input_names_the_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_a_ride_that_stops_is_an_error():
    ride = DownhillRide(5.0, 60.0, Road.constant(0.0), Longitudinal(), (Brake(1.0, 200.0),))
    with pytest.raises(ValueError, match="stops"):
        ride.profile()
