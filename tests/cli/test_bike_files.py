"""Bike files for users (issue 17.7): `shimmy bike template` writes a complete commented file that
loads back to the same bike, `shimmy bike show` lists every parameter under the name --set takes,
`shimmy bike import` reads bicycleparameters' measured bicycles (checked against that package's own
eigenvalues), and shipped names work from any working directory."""
import json
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from bikes import available_bikes, load_bike
from bikes.bike_file import parameter_rows
from bikes.parameters import override_names

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", available_bikes())
def test_a_template_loads_back_to_the_same_bike_and_comments_every_entry(name, tmp_path, cli):
    out = tmp_path / "mine.toml"
    code, stdout, err = cli(["bike", "template", "--from", name, "--out", out])
    assert code == 0 and str(out) in stdout, err
    original, copy = load_bike(name), load_bike(out)
    assert copy == original and copy.sources == original.sources  # every value, unit and source kept
    lines = out.read_text().splitlines()
    entries = [i for i, line in enumerate(lines) if re.match(r"^\w+ = \{ value = ", line)]
    assert len(entries) == len(parameter_rows(copy))
    assert all(lines[i - 1].startswith("# ") and ":" in lines[i - 1] for i in entries)  # what, unit, range


def test_the_default_template_is_a_bike_that_runs_hopf(tmp_path, cli):
    out = tmp_path / "mine.toml"
    assert cli(["bike", "template", "--out", out])[0] == 0
    assert not load_bike(out).rigid  # not the rigid benchmark: hopf and simulate work with it


def test_show_lists_every_parameter_under_its_set_name(cli):
    code, out, err = cli(["bike", "show", "racing-hands-on", "--json"])
    assert code == 0, err
    rows = json.loads(out)["parameters"]
    bike = load_bike("racing-hands-on")
    names = set(override_names())
    for r in rows:
        assert r["name"] in names and bike.get(r["name"]) == r["value"] and r["unit"] and r["source"], r
    assert len(rows) == len(bike.sources)
    code, text, _ = cli(["bike", "show", "benchmark"])
    assert "geometry.wheelbase" in text and " m " in text and "Meijaard 2007" in text


@pytest.mark.parametrize("toml_name, attr_name, value", [
    ("front_frame.mass", "front_frame.mass_kg", 3.1), ("frame_twist.stiffness", "k_beta_Nm_rad", 5000.0),
    ("tyres.C_falpha", "tyres.coefficients.C_falpha_1_rad", 12.5), ("geometry.trail", "geometry.trail_m", 0.07)])
def test_set_takes_the_names_of_the_bike_file(toml_name, attr_name, value, cli):
    code, out, _ = cli(["bike", "show", "racing-hands-on", "--json", "--set", f"{toml_name}={value}"])
    got = {r["name"]: r["value"] for r in json.loads(out)["parameters"]}
    assert code == 0 and load_bike("racing-hands-on").with_overrides({attr_name: value}).get(toml_name) == value
    assert got.get(toml_name, value) == value


# -- bicycleparameters ----------------------------------------------------------------------------
MEASURED = ["Benchmark", "Browser", "Browserins", "Crescendo", "Fisher", "Pista", "Rigid", "Silver", "Yellow",
            "Yellowrev"]
NUDGED = {"Browser": ("rear_frame.inertia_yy", "1.3164"), "Yellow": ("front_frame.inertia_yy", "0.12"),
          "Yellowrev": ("front_frame.inertia_yy", "0.1195")}  # the published values that break the inequality


@pytest.mark.parametrize("name", MEASURED)
def test_import_matches_bicycleparameters_own_eigenvalues(name):
    import bicycleparameters as bp  # a test requirement: missing, it fails
    import contextlib
    import io

    from bikes.from_bicycleparameters import UnphysicalValueWarning, available, import_bike, shipped_data_folder
    from bikes.linear import LinearMechanics, whipple_reduction

    assert available() == MEASURED
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UnphysicalValueWarning)
        bike = import_bike(name)
    messages = [str(w.message) for w in caught if issubclass(w.category, UnphysicalValueWarning)]
    if name in NUDGED:
        field, value = NUDGED[name]
        assert len(messages) == 1 and field in messages[0] and f"= {value} kg m^2" in messages[0], messages
    else:
        assert messages == []
    speeds = np.linspace(0.0, 10.0, 11)
    ours = [np.sort_complex(whipple_reduction(LinearMechanics.of(bike)).eigenvalues(v)) for v in speeds]
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        theirs, _ = bp.Bicycle(name, pathToData=str(shipped_data_folder())).eig(speeds)
    for v, a, b in zip(speeds, ours, theirs):
        b = np.sort_complex(b)
        assert np.max(np.abs(a - b)) <= 1e-13 * max(1.0, np.max(np.abs(b))), (name, v, a, b)


def test_import_writes_a_bike_file_with_one_warning_line(tmp_path, cli):
    import bicycleparameters  # noqa: F401  (a test requirement: missing, it fails)
    out = tmp_path / "browser.toml"
    code, stdout, err = cli(["bike", "import", "Browser", "--out", out])
    assert code == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("shimmy bike import: warning: ") and "1.3164" in lines[0]
    bike = load_bike(out)
    assert bike.rigid and "nudged" in bike.sources["rear_frame.inertia_yy"]
    assert cli.error(["bike", "import", "Browsr", "--out", out]) == "NAME"


def test_shipped_names_work_from_any_working_directory(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    ride = tmp_path / "ride.toml"
    ride.write_text('[bike]\nname = "benchmark"\noverrides = { k_beta_Nm_rad = 4784.2 }\n'
                    '[speed]\nkind = "constant"\nspeed_m_s = 6.0\n[simulation]\nduration_s = 1.0\n')
    for argv in (["eig", "--rigid", "--bike", "benchmark", "--speeds", "5"], ["bike", "show", "racing-hands-on"],
                 ["scenario", "list"], ["bike", "template", "--from", "benchmark", "--out", "b.toml"],
                 ["ride", "ride.toml", "--json"], ["ride", "paper-fig7", "--model", "nope"]):
        r = subprocess.run([sys.executable, "-m", "analysis.cli", *argv], cwd=tmp_path, env=env,
                           capture_output=True, text=True)
        assert r.returncode == (2 if "nope" in argv else 0), (argv, r.stderr)
    assert (tmp_path / "b.toml").exists()
