"""The command line: JSON shapes, agreement with the reference, and one-line errors with exit code 2."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

AMPLITUDES = {"steer_deg", "beta_deg", "roll_rate_deg_s", "yaw_rate_deg_s", "lateral_acceleration_g",
              "head_tube_lateral_acceleration_g"}
REF = json.loads((Path(__file__).resolve().parents[1] / "data" / "meijaard2007_benchmark.json").read_text())


def shimmy(*args):
    return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True)


def test_eig_rigid_json_matches_benchmark():
    r = shimmy("eig", "--bike", "benchmark", "--rigid", "--speeds", "0:10:1", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["speeds_m_s"] == [float(v) for v in range(11)]
    assert len(out["eigenvalues"]) == 11 and all(len(e) == 4 for e in out["eigenvalues"])
    assert set(out["eigenvalues"][5][0]) == {"re", "im"}
    assert out["critical_speeds_m_s"]["weave"] == pytest.approx(REF["critical_speeds"]["weave"], abs=1e-6)
    assert out["critical_speeds_m_s"]["capsize"] == pytest.approx(REF["critical_speeds"]["capsize"], abs=1e-6)


def test_hopf_and_simulate_json():
    r = shimmy("hopf", "--bike", "benchmark", "--k-beta", "4784.2", "--json")
    assert r.returncode == 0, r.stderr
    hopf = json.loads(r.stdout)["hopf"]
    assert hopf and set(hopf[0]) == {"mode", "speed_m_s", "frequency_hz", "stable_above"}
    r = shimmy("simulate", "--bike", "benchmark", "--k-beta", "4784.2", "--speed", "15", "--duration", "5", "--json")
    assert r.returncode == 0, r.stderr
    sim = json.loads(r.stdout)
    assert {"status", "regime", "frequencies_hz", "amplitudes"} <= set(sim)
    assert set(sim["amplitudes"]) == AMPLITUDES


def test_simulate_plot(tmp_path):
    png = tmp_path / "run.png"
    r = shimmy("simulate", "--bike", "benchmark", "--k-beta", "4784.2", "--speed", "6", "--duration", "3",
               "--plot", str(png))
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args,needle", [
    (("simulate", "--bike", "benchmark", "--k-beta", "4784.2", "--speed", "0"),
     "--speed: got 0; must be a finite number in (0, 40] m/s"),
    (("simulate", "--bike", "nope", "--speed", "10"), "unknown bike 'nope'"),
    (("eig", "--bike", "benchmark", "--speeds", "3:1:1"), "malformed range"),
    (("hopf", "--bike", "benchmark"), "k_beta"),
    (("simulate", "--bike", "benchmark", "--k-beta", "-5", "--speed", "10"), "stiffness"),
])
def test_bad_arguments_exit_2_with_one_line(args, needle):
    r = shimmy(*args)
    assert r.returncode == 2
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("argv, message", [
    (["calibrate", "--bike", "racing-hands-on-measured", "--max-evaluations", "0", "--out", "x.toml"],
     "--max-evaluations: got 0; must be an integer in [1, 100000]"),
    (["calibrate", "--bike", "racing-hands-on-measured", "--start", "no-such.json", "--out", "x.toml"],
     "--start: cannot read"),
    (["calibrate", "--from-record", "no-such.json", "--out", "x.toml"], "--from-record: no such file"),
])
def test_usage_errors_run_as_module_give_one_line_and_exit_2(tmp_path, argv, message):
    """`python -m analysis.cli` (how the tests and scripts call it) reports a UsageError raised inside a
    subcommand as one line with exit code 2, not a traceback."""
    r = subprocess.run([sys.executable, "-m", "analysis.cli", *argv], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_simulate_multibody_in_both_contact_modes():
    """`--model multibody --contact ideal`: the Whipple benchmark bicycle is self-stable at 5 m/s (all
    eigenvalues of Meijaard 2007 have Re < 0 between 4.29 and 6.02 m/s) and not at 3 m/s (unstable weave);
    `--contact tyre` (the default) runs the paper's tyres with the same JSON."""
    runs = {}
    for v in ("5", "3"):
        r = shimmy("simulate", "--model", "multibody", "--contact", "ideal", "--bike", "benchmark", "--speed", v,
                   "--duration", "8", "--json")
        assert r.returncode == 0, r.stderr
        runs[v] = json.loads(r.stdout)
        assert "ideal contact" in runs[v]["model"]
    assert runs["5"]["regime"] == "stable", runs["5"]
    assert runs["3"]["regime"] != "stable", runs["3"]
    r = shimmy("simulate", "--model", "multibody", "--bike", "benchmark", "--k-beta", "4784.2", "--speed", "6",
               "--duration", "2", "--normal-load", "static", "--json")
    assert r.returncode == 0, r.stderr
    sim = json.loads(r.stdout)
    assert "tyre contact" in sim["model"] and sim["status"] == "completed"
    assert set(sim["amplitudes"]) == AMPLITUDES


@pytest.mark.parametrize("args, needle", [
    (("--contact", "ideal"), "--model multibody only"),
    (("--model", "multibody", "--contact", "ideal", "--normal-load", "static"), "--contact tyre only"),
])
def test_contact_options_need_the_multibody(args, needle):
    r = shimmy("simulate", "--bike", "benchmark", "--speed", "5", "--duration", "1", *args)
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr, r.stderr
