"""Both accelerometer channels, the rear-frame IMU and the head tube, in the JSON of simulate, ride, scenario run
and compare: each named with its body and point, its amplitude beside the existing fields (in-process, short
runs)."""
import json

import pytest

from bikes import load_bike
from bikes.linear import Sensor

BIKE = "racing-hands-on"


@pytest.fixture(scope="module")
def points():
    bike = load_bike(BIKE)
    return Sensor.default_for(bike), Sensor.head_tube_default_for(bike)


def _check_channels(sensors: dict, head_tube: Sensor, imu: Sensor) -> None:
    assert set(sensors) == {"imu", "head_tube"}
    assert sensors["imu"]["body"] == "rear frame" and sensors["head_tube"]["body"] == "twist body"
    assert sensors["imu"]["output"] == "lateral_acceleration_g"
    assert sensors["head_tube"]["output"] == "head_tube_lateral_acceleration_g"
    for key, point in (("imu", imu), ("head_tube", head_tube)):
        assert sensors[key]["x_m"] == pytest.approx(point.x_m) and sensors[key]["z_m"] == pytest.approx(point.z_m)
        assert sensors[key]["height_m"] == pytest.approx(-point.z_m)


@pytest.mark.parametrize("model, duration", [("reduced", "3"), ("multibody", "1")])
def test_simulate_json_carries_both_channels(cli, points, model, duration):
    code, out, err = cli(["simulate", "--model", model, "--speed", "15", "--duration", duration, "--json"])
    assert code == 0, err
    d = json.loads(out)
    _check_channels(d["sensors"], points[1], points[0])
    assert d["sensor"].startswith("IMU on the rear frame")  # the existing field is unchanged
    amps = d["amplitudes"]
    assert amps["lateral_acceleration_g"] > 0 and amps["head_tube_lateral_acceleration_g"] > 0


def _scenario(tmp_path, sensor: str) -> str:
    path = tmp_path / "short.toml"
    path.write_text(f'[bike]\nname = "{BIKE}"\n[speed]\nkind = "constant"\nspeed_m_s = 15.0\n'
                    f'[simulation]\nduration_s = 2.0\n[sensor]\n{sensor}\n')
    return str(path)


@pytest.mark.parametrize("command", [["ride"], ["scenario", "run"]])
def test_ride_json_carries_both_channels_at_the_configured_point(cli, points, tmp_path, command):
    """[sensor] head_tube_z_m moves the head-tube sensor (here to the fork crown's height, 0.678 m)."""
    code, out, err = cli([*command, _scenario(tmp_path, "head_tube_z_m = -0.678"), "--json",
                          "--out", str(tmp_path / "out")])
    assert code == 0, err
    d = json.loads(out)
    moved = Sensor(x_m=points[1].x_m, z_m=-0.678, body="twist body")
    _check_channels(d["sensors"], moved, points[0])
    assert d["signals"]["channels"] == d["sensors"]
    assert d["signals"]["options"]["head_tube_z_m"] == pytest.approx(-0.678)
    assert d["max_abs_head_tube_lateral_acceleration_g"] > 0 and d["max_abs_lateral_acceleration_g"] > 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["sensors"] == d["sensors"]


def test_a_head_tube_point_below_the_road_is_a_one_line_error(cli, tmp_path):
    field = cli.error(["ride", _scenario(tmp_path, "head_tube_z_m = 0.3")])
    assert field == "SCENARIO"
    code, _, err = cli(["ride", _scenario(tmp_path, "head_tube_z_m = 0.3")])
    assert "sensor.head_tube_z_m" in err


def test_compare_json_carries_both_channels(cli, points):
    code, out, err = cli(["compare", "--speeds", "15", "--parts", "cycles", "--duration", "10", "--no-isolate",
                          "--json"])
    assert code == 0, err
    entry = json.loads(out)["cycles"][0]
    for model in ("reduced", "multibody"):
        rec = entry[model]
        _check_channels(rec["sensors"], points[1], points[0])
        assert rec["amplitudes"]["head_tube_lateral_acceleration_g"] > rec["amplitudes"]["lateral_acceleration_g"]
