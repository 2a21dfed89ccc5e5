"""The catalogue of bad inputs (issue 16.7): each case runs the real entry point in this process and
asserts exit status 2, one stderr line ``shimmy <command>: error: <field>: ...; ...`` and the field
it names. Every case fails before any computation starts (the slowest takes a bike load).

Placeholders in an argv: {tmp} the test's folder, {file} a plain file in it, {bike:NAME} /
{scenario:NAME} a bad bike / scenario file of `BAD_BIKES` / `BAD_SCENARIOS` written there.
"""
from pathlib import Path

import pytest

from bikes.parameters import DATA_DIR as BIKE_DIR
from scenarios.scenario import DATA_DIR as SCENARIO_DIR

BENCHMARK = (BIKE_DIR / "benchmark.toml").read_text()
RIDE = (SCENARIO_DIR / "paper-fig7.toml").read_text()

# -- output paths: every output option x every way a path cannot be written ---------------------------
OUTPUTS = [  # (argv before the output option, the option, kind)
    (["simulate", "--speed", "5"], "--plot", "file"),
    (["ride", "paper-fig7"], "--plot", "file"),
    (["ride", "paper-fig7"], "--out", "folder"),
    (["scenario", "run", "paper-fig7"], "--out", "folder"),
    (["hysteresis"], "--plot", "file"),
    (["bifurcation"], "--plot", "file"),
    (["bifurcation2", "--k-beta", "3500:6000"], "--plot", "file"),
    (["damping", "--k-beta", "3500:6000"], "--plot", "file"),
    (["export", "--format", "json"], "--out", "folder"),
    (["report"], "--out", "folder"),
    (["calibrate"], "--out", "file"),
    (["sweep", "frequency-map"], "--store", "store"),
    (["sweep", "monte-carlo"], "--plot", "file"),
]
BAD_PATHS = {  # kind of failure -> (path for a file output, path for a folder output)
    "missing folder": ("{tmp}/no/such/x.png", "{tmp}/no/such/dir"),
    "a folder, not a file": ("{tmp}", None),
    "under a file": ("{file}/x.png", "{file}/dir"),
    "a file, not a folder": (None, "{file}"),
    "read-only file system": ("/proc/x.png", "/proc/shimmy-out"),
    "empty": ("", ""),
}


def _output_cases():
    for argv, option, kind in OUTPUTS:
        for what, (file_path, dir_path) in BAD_PATHS.items():
            path = dir_path if kind == "folder" else file_path
            if path is not None:
                if option == "--out" and argv[0] == "calibrate" and path:
                    path = path.replace(".png", ".toml")
                yield pytest.param([*argv, option, path], option, id=f"{' '.join(argv[:2])} {option}: {what}")


# -- numbers: sizes (caps), absurd values, malformed ------------------------------------------------
NUMBERS = [
    # sizes: a cap on the points, named in the message
    (["eig", "--speeds", "0:1e9:1e-9"], "--speeds"),
    (["hopf", "--speeds", "1:40:1e-9"], "--speeds"),
    (["simulate", "--speed", "5", "--duration", "1e9"], "--duration"),
    (["sweep", "frequency-map", "--speeds", "1:40:0.001", "--k-betas", "1000:100000:1"], "--speeds"),
    (["sweep", "monte-carlo", "--samples", "1000000"], "--samples"),
    (["sweep", "monte-carlo", "--speeds", "1:40:0.01", "--samples", "100"], "--samples"),
    (["sweep", "tyre-sensitivity", "--hopf-speeds", "1:40:1e-9"], "--hopf-speeds"),
    (["hysteresis", "--accelerations", ",".join(["0.1"] * 101)], "--accelerations"),
    (["bifurcation", "--ntst", "100000"], "--ntst"),
    (["bifurcation2", "--k-beta", "3500:6000", "--slices", "100000"], "--slices"),
    (["damping", "--k-beta", "3500:6000", "--n", "100000"], "--n"),
    (["calibrate", "--starts", "100000", "--out", "{tmp}/c.toml"], "--starts"),
    # absurd values
    (["simulate", "--speed", "5", "--k-beta", "1e300"], "--k-beta"),
    (["simulate", "--speed", "5", "--k-beta", "-5"], "--k-beta"),
    (["simulate", "--speed", "5", "--c-delta", "-1"], "--c-delta"),
    (["simulate", "--speed", "5", "--c-delta", "1e12"], "--c-delta"),
    (["simulate", "--speed", "1e9"], "--speed"),
    (["simulate", "--speed", "-3"], "--speed"),
    (["simulate", "--speed", "nan"], "--speed"),
    (["simulate", "--speed", "inf"], "--speed"),
    (["simulate", "--speed", "5", "--duration", "0"], "--duration"),
    (["bifurcation", "--ntst", "0"], "--ntst"),
    (["bifurcation", "--speeds", "5:1e9"], "--speeds"),
    (["sweep", "monte-carlo", "--seed", "-1"], "--seed"),
    (["calibrate", "--seed", "-1", "--out", "{tmp}/c.toml"], "--seed"),
    (["sweep", "frequency-map", "--workers", "0"], "--workers"),
    (["sweep", "frequency-map", "--workers", "100000"], "--workers"),
    (["sweep", "monte-carlo", "--confidence", "1"], "--confidence"),
    (["sweep", "tyre-sensitivity", "--peak-factor", "0"], "--peak-factor"),
    (["sweep", "tyre-sensitivity", "--scale", "-1"], "--scale"),
    (["sweep", "frequency-map", "--k-betas", "0,1e300"], "--k-betas"),
    (["hysteresis", "--accelerations", "0.1,1e6"], "--accelerations"),
    (["hysteresis", "--hold", "-1"], "--hold"),
    (["hysteresis", "--threshold", "1e9"], "--threshold"),
    (["hysteresis", "--onset-fraction", "2"], "--onset-fraction"),
    (["hysteresis", "--quasi-static", "1e9"], "--quasi-static"),
    (["ride", "paper-fig7", "--threshold", "0"], "--threshold"),
    (["compare", "--ramp", "13:16:1e6"], "--ramp"),
    (["compare", "--speeds", "100"], "--speeds"),
    (["bifurcation2", "--k-beta", "0:1e300"], "--k-beta"),
    # malformed
    (["simulate", "--speed", "fast"], "--speed"),
    (["sweep", "monte-carlo", "--samples", "2.5"], "--samples"),
    (["eig", "--speeds", "1:2:3:4"], "--speeds"),
    (["eig", "--speeds", ""], "--speeds"),
    (["hopf", "--speeds", "1,,2"], "--speeds"),
]

# -- bike and scenario files: strict schema, types, ranges, unreadable ---------------------------------
BAD_BIKES = {  # name -> (replace this, with that) in benchmark.toml, or bytes for the whole file
    "wheelbase 1e308": ("wheelbase = { value = 1.02", "wheelbase = { value = 1e308"),
    "boolean wheelbase": ("wheelbase = { value = 1.02", "wheelbase = { value = true"),
    "text wheelbase": ("wheelbase = { value = 1.02", 'wheelbase = { value = "1.02"'),
    "nan mass": ('mass = { value = 85.0', 'mass = { value = nan'),
    "inf trail": ("trail = { value = 0.08", "trail = { value = inf"),
    "mass 1e9 g": ('mass = { value = 85.0, unit = "kg"', 'mass = { value = 1e9, unit = "g"'),
    "unknown key": ("[geometry]\n", "[geometry]\nwheel_base = { value = 1.0, unit = \"m\" }\n"),
    "misspelled section": ("[steering]", "[steerring]"),
    "misspelled optional section": ("[steering]\n", "[rider_arm]\nmass = { value = 1.0, unit = \"kg\" }\n[steering]\n"),
    "unknown entry field": ('trail = { value = 0.08, unit = "m"', 'trail = { value = 0.08, unit = "m", sauce = "x"'),
    "unknown [bike] key": ("[bike]\n", "[bike]\ncolour = \"red\"\n"),
    "boolean unit": ('trail = { value = 0.08, unit = "m"', 'trail = { value = 0.08, unit = true'),
    "unknown unit": ('trail = { value = 0.08, unit = "m"', 'trail = { value = 0.08, unit = "furlong"'),
    "misspelled tyre model": ('model = "paper"', 'model = "papr"'),
    "missing section": ("[steering]\ndamper", "[steering_]\ndamper"),
    "section not a table": ("[steering]\ndamper = {", "steering = 3\n[steering_x]\ndamper = {"),
    "negative stiffness": ("stiffness = { value = inf", "stiffness = { value = -5"),
    "stiffness 1e300": ("stiffness = { value = inf", "stiffness = { value = 1e300"),
    "not TOML": ("[geometry]", "[geometry"),
    "binary": b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe",
    "NUL bytes": b"[bike]\nname = \"x\"\x00\n",
    "empty": b"",
}
BAD_SCENARIOS = {
    "unknown section": ("[speed]", "[sped]\n[speed]"),
    "unknown key": ("[speed]\n", "[speed]\nspeeed_m_s = 1.0\n"),
    "boolean speed": (None, "speed"),
    "nan duration": (None, "duration"),
    "binary": b"\xff\xfe\x00garbage",
    "not TOML": b"[speed\nkind = 3",
}


MINIMAL_RIDE = ('[bike]\nname = "benchmark"\n[speed]\nkind = "constant"\nspeed_m_s = {speed}\n'
                '[simulation]\nduration_s = {duration}\n')


def _scenario_text(name):
    edit = BAD_SCENARIOS[name]
    if name == "boolean speed":
        return MINIMAL_RIDE.format(speed="true", duration="1.0")
    if name == "nan duration":
        return MINIMAL_RIDE.format(speed="5.0", duration="nan")
    return edit if isinstance(edit, bytes) else RIDE.replace(*edit)


FILES = [
    *[pytest.param(["eig", "--rigid", "--bike", f"{{bike:{name}}}"], "--bike", id=f"bike file: {name}")
      for name in BAD_BIKES],
    pytest.param(["eig", "--bike", "{tmp}"], "--bike", id="bike file: a folder"),
    pytest.param(["eig", "--bike", "{tmp}/none.toml"], "--bike", id="bike file: missing"),
    pytest.param(["eig", "--bike", "racing-hands-of"], "--bike", id="bike name: misspelled"),
    *[pytest.param(["ride", f"{{scenario:{name}}}"], "SCENARIO", id=f"scenario file: {name}")
      for name in BAD_SCENARIOS],
    pytest.param(["ride", "paper-fig77"], "SCENARIO", id="scenario name: misspelled"),
    pytest.param(["ride", "{tmp}/none.toml"], "SCENARIO", id="scenario file: missing"),
]

# -- overrides, choices, combinations, Monte Carlo names ------------------------------------------------
OPTIONS = [
    (["simulate", "--speed", "5", "--set", "geometry.wheelbase=true"], "--set"),
    (["simulate", "--speed", "5", "--set", "geometry.wheelbase=1e308"], "--set"),
    (["simulate", "--speed", "5", "--set", "geometry.wheelbse=1.0"], "--set"),
    (["simulate", "--speed", "5", "--set", "geometri.wheelbase=1.0"], "--set"),
    (["simulate", "--speed", "5", "--set", "tyres.model=pacejka"], "--set"),
    (["simulate", "--speed", "5", "--set", "=3"], "--set"),
    (["simulate", "--speed", "5", "--set", "front_frame.mass=abc"], "--set"),
    (["ride", "paper-fig7", "--set", "front_frame.masss=3"], "--set"),
    (["ride", "paper-fig7", "--bike", "nope"], "--bike"),
    (["simulate", "--speed", "5", "--model", "rigid"], "--model"),
    (["ride", "paper-fig7", "--model", "bogus"], "--model"),
    (["scenario", "run", "paper-fig7", "--model", "bogus"], "--model"),
    (["export", "--format", "xml", "--out", "{tmp}"], "--format"),
    (["sweep", "frequency-map", "--source", "fft"], "--source"),
    (["simulate", "--speed", "5", "--contact", "ideal"], "--contact"),
    (["compare", "--parts", "linear,bogus"], "--parts"),
    (["report", "--quick", "--full"], "--full"),
    (["sweep", "frequency-map", "--resume"], "--resume"),
    (["sweep", "frequency-map", "--workers", "2", "--dask", "tcp://h:1"], "--workers"),
    (["sweep", "monte-carlo", "--uncertainty", "k_bta=normal:0.1"], "--uncertainty"),
    (["sweep", "monte-carlo", "--uncertainty", "front_frame.masss=normal:0.1"], "--uncertainty"),
    (["sweep", "monte-carlo", "--uncertainty", "k_beta=gauss:0.1"], "--uncertainty"),
    (["sweep", "monte-carlo", "--uncertainty", "k_beta=normal:-0.1"], "--uncertainty"),
    (["sweep", "monte-carlo", "--uncertainty", "k_beta=normal:1e9"], "--uncertainty"),
    (["sweep", "monte-carlo", "--uncertainty", "k_beta"], "--uncertainty"),
    (["nonsense"], "command"),
    (["eig", "--bogus"], "--bogus"),
]


def _fill(argv, tmp_path: Path):
    plain = tmp_path / "plain.txt"
    plain.write_text("a file")
    out = []
    for a in argv:
        if a.startswith("{bike:"):
            name = a[6:-1]
            edit = BAD_BIKES[name]
            path = tmp_path / "bad-bike.toml"
            if isinstance(edit, bytes):
                path.write_bytes(edit)
            else:
                assert edit[0] in BENCHMARK, edit
                path.write_text(BENCHMARK.replace(*edit))
            a = str(path)
        elif a.startswith("{scenario:"):
            path = tmp_path / "bad-ride.toml"
            text = _scenario_text(a[10:-1])
            path.write_bytes(text) if isinstance(text, bytes) else path.write_text(text)
            a = str(path)
        out.append(a.replace("{tmp}", str(tmp_path)).replace("{file}", str(plain)))
    return out


CATALOGUE = {
    "output paths": list(_output_cases()),
    "numbers (sizes, absurd, malformed)": [pytest.param(a, f, id=" ".join(a)[:70]) for a, f in NUMBERS],
    "files (bike, scenario)": FILES,
    "options (overrides, choices, Monte Carlo names)": [pytest.param(a, f, id=" ".join(a)[:70]) for a, f in OPTIONS],
}


@pytest.mark.parametrize("argv, field", [c for cases in CATALOGUE.values() for c in cases])
def test_bad_input_is_one_line_naming_its_field(argv, field, cli, tmp_path):
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.error(_fill(argv, tmp_path)) == field
    after = sorted(p.name for p in tmp_path.iterdir())
    assert set(after) - set(before) <= {"plain.txt", "bad-bike.toml", "bad-ride.toml"}  # nothing created


def test_file_errors_name_the_file_the_key_and_the_range(cli, tmp_path):
    _, _, err = cli(_fill(["eig", "--rigid", "--bike", "{bike:wheelbase 1e308}"], tmp_path))
    assert "bad-bike.toml" in err and "geometry.wheelbase" in err and "[-10, 10] m" in err, err
    _, _, err = cli(_fill(["eig", "--rigid", "--bike", "{bike:boolean wheelbase}"], tmp_path))
    assert "true (a boolean)" in err and "geometry.wheelbase" in err, err
    _, _, err = cli(_fill(["eig", "--rigid", "--bike", "{bike:misspelled section}"], tmp_path))
    assert "did you mean 'steering'" in err, err
    _, _, err = cli(_fill(["eig", "--rigid", "--bike", "{bike:unknown key}"], tmp_path))
    assert "geometry.wheel_base: unknown key; did you mean 'wheelbase'" in err, err
    _, _, err = cli(_fill(["eig", "--rigid", "--bike", "{bike:misspelled optional section}"], tmp_path))
    assert "did you mean 'rider_arms'" in err, err
    _, _, err = cli(_fill(["eig", "--rigid", "--bike", "{bike:binary}"], tmp_path))
    assert "bad-bike.toml: not a text file" in err, err
    _, _, err = cli(_fill(["ride", "{scenario:unknown key}"], tmp_path))
    assert "[speed] speeed_m_s: unknown key; did you mean 'speed_m_s'" in err, err


def test_the_caps_are_in_the_messages(cli):
    assert "at most 1000000" in cli(["eig", "--speeds", "0:1e9:1e-9"])[2]
    assert "at most 100000 points in one sweep" in cli(["sweep", "monte-carlo", "--speeds", "1:40:0.01",
                                                        "--samples", "100"])[2]
    assert "(0, 3600] s" in cli(["simulate", "--speed", "5", "--duration", "1e9"])[2]


def test_catalogue_size():
    counts = {k: len(v) for k, v in CATALOGUE.items()}
    assert sum(counts.values()) >= 80, counts
