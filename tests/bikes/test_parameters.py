"""Bike parameter files: loading, units, validation messages, overrides."""
import math
import subprocess
import sys
from pathlib import Path

import pytest

from bikes import BikeParameterError, available_bikes, load_bike
from bikes.parameters import DATA_DIR

BENCHMARK_TEXT = (DATA_DIR / "benchmark.toml").read_text()


def write_variant(tmp_path: Path, old: str, new: str) -> Path:
    assert old in BENCHMARK_TEXT, old
    path = tmp_path / "variant.toml"
    path.write_text(BENCHMARK_TEXT.replace(old, new, 1))
    return path


def test_benchmark_converted_to_si():
    bike = load_bike("benchmark")
    assert bike.geometry.steer_axis_tilt_rad == pytest.approx(math.pi / 10, rel=1e-15)
    assert bike.rear_frame.mass_kg == 85.0 and bike.front_wheel.radius_m == 0.35
    assert bike.rigid
    assert "Meijaard 2007" in bike.sources["geometry.wheelbase"]


def test_static_loads_balance_weight():
    bike = load_bike("benchmark")
    rear, front = bike.static_normal_loads_N()
    assert rear + front == pytest.approx(94.0 * 9.81)
    # moment about the rear contact: front load * w = g * sum(m x)
    assert front * 1.02 == pytest.approx(9.81 * (85 * 0.3 + 4 * 0.9 + 3 * 1.02))


@pytest.mark.parametrize("old,new,expected", [
    ('mass = { value = 85.0', 'mass = { value = -85.0', "rear_frame.mass: got -85 kg; must be a finite number > 0"),
    ('inertia_xz = { value = 2.4,', 'inertia_xz = { value = 24.0,',
     "rear_frame inertia tensor must be positive semi-definite"),
    ('unit = "kg m^2", source = "Meijaard 2007, Table 1" }\ninertia_yy = { value = 11.0',
     'unit = "lb", source = "Meijaard 2007, Table 1" }\ninertia_yy = { value = 11.0', "unknown unit 'lb'"),
    ('trail = { value = 0.08', 'trail = { value = nan', "trail: got nan"),
    ('trail = { value = 0.08', 'trail = { value = 1.5', "trail: |1.5| m must be smaller than the wheelbase"),
    ('steer_axis_tilt = { value = 18.0', 'steer_axis_tilt = { value = 95.0',
     "steer_axis_tilt: got 95 deg; must lie in [0, 90) deg"),
    ('com_z = { value = -0.9,', 'com_z = { value = 0.9,', "com_z: got 0.9 m; must be a finite number < 0"),
    ('model = "paper"', 'model = "pacejka96"', "tyres.model: got 'pacejka96' (text)"),
    ('A6 = { value = 11.8258', 'A6 = { value = -11.8258', "A6"),
])
def test_invalid_file_names_file_field_and_rule(tmp_path, old, new, expected):
    path = write_variant(tmp_path, old, new)
    with pytest.raises(BikeParameterError) as err:
        load_bike(path)
    assert str(path) in str(err.value)
    assert expected in str(err.value)


def test_missing_field_and_bad_toml(tmp_path):
    gravity_line = 'gravity = { value = 9.81, unit = "m/s^2", source = "Meijaard 2007, Table 1" }\n'
    path = write_variant(tmp_path, gravity_line, "")
    with pytest.raises(BikeParameterError, match=r"geometry.gravity: missing"):
        load_bike(path)
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry\n")
    with pytest.raises(BikeParameterError, match="not valid TOML"):
        load_bike(bad)
    with pytest.raises(BikeParameterError, match="unknown bike 'nope'"):
        load_bike("nope")


def test_units_converted(tmp_path):
    path = write_variant(tmp_path, 'wheelbase = { value = 1.02, unit = "m"', 'wheelbase = { value = 1020, unit = "mm"')
    assert load_bike(path).geometry.wheelbase_m == pytest.approx(1.02)


def test_overrides_python_and_aliases():
    bike = load_bike("benchmark")
    other = bike.with_overrides(k_beta_Nm_rad=5000.0, **{"front_frame.mass_kg": 3.5, "tyres.coefficients.A2": 0.5})
    assert other.frame_twist.stiffness_Nm_rad == 5000.0 and not other.rigid
    assert other.front_frame.mass_kg == 3.5 and other.tyres.coefficients["A2"] == 0.5
    assert bike.frame_twist.stiffness_Nm_rad == math.inf  # immutable original
    with pytest.raises(BikeParameterError, match="front_frame.mass_kg: -1.0 kg|must be a finite number > 0"):
        bike.with_overrides({"front_frame.mass_kg": -1.0})
    with pytest.raises(BikeParameterError,
                       match="front_frame.masss: unknown parameter; did you mean 'front_frame.mass'"):
        bike.with_overrides({"front_frame.masss": 1.0})


def test_round_trip_save(tmp_path):
    bike = load_bike("benchmark").with_overrides(k_beta_Nm_rad=4000.0)
    path = tmp_path / "mine.toml"
    bike.save(path)
    again = load_bike(path)
    assert again == bike


def test_cli_set_override_and_errors():
    run = [sys.executable, "-m", "analysis.cli", "eig", "--bike", "benchmark", "--rigid", "--speeds", "5", "--json"]
    base = subprocess.run(run, capture_output=True, text=True, check=True).stdout
    heavier = subprocess.run(run + ["--set", "rear_frame.mass_kg=95"], capture_output=True, text=True,
                             check=True).stdout
    assert base != heavier
    bad = subprocess.run(run + ["--set", "rear_frame.mass_kg=-3"], capture_output=True, text=True)
    assert bad.returncode == 2 and "rear_frame.mass_kg" in bad.stderr and "Traceback" not in bad.stderr


def test_shipped_bikes_load():
    for name in available_bikes():
        load_bike(name)


def test_arm_mass_moves_to_the_front_frame_conserving_mass_and_centre(tmp_path):
    bike = load_bike("benchmark").with_overrides({"rider_arms.mass_kg": 3.0, "rider_arms.grip_x_m": 0.95,
                                                   "rider_arms.grip_z_m": -1.0, "rider_arms.grip_half_width_m": 0.2})
    rear, front = bike.effective_bodies()
    assert rear.mass_kg == pytest.approx(82.0) and front.mass_kg == pytest.approx(7.0)
    # centre of mass of front frame + arms, by hand: (4*0.9 + 3*0.95)/7
    assert front.com_x_m == pytest.approx((4 * 0.9 + 3 * 0.95) / 7)
    total_x = rear.mass_kg * rear.com_x_m + front.mass_kg * front.com_x_m
    assert total_x == pytest.approx(85 * 0.3 + 4 * 0.9)
    # two point masses at +-0.2 m add m*w^2 to Ixx and Izz of the front frame (plus the parallel-axis shift)
    dz = -1.0 - front.com_z_m
    dz0 = -0.7 - front.com_z_m
    expected_ixx = 0.05892 + 4 * dz0 ** 2 + 3 * (dz ** 2 + 0.2 ** 2)
    assert front.inertia_xx_kg_m2 == pytest.approx(expected_ixx)
    assert bike.static_normal_loads_N() == pytest.approx(load_bike("benchmark").static_normal_loads_N())
    with pytest.raises(BikeParameterError, match="rider_arms.mass"):
        bike.with_overrides({"rider_arms.mass_kg": 90.0})
    path = tmp_path / "arms.toml"
    bike.save(path)
    assert load_bike(path).rider_arms == bike.rider_arms
