"""The bifurcation / damping / export subcommands (parser built here, as analysis.cli does)."""
import argparse
import json

import pytest

from analysis.cli.bifurcation import add_cli

from pathlib import Path

FROZEN_BIKE = Path(__file__).resolve().parent / "racing_frozen.toml"


def run(argv, capsys):
    parser = argparse.ArgumentParser(prog="shimmy")
    sub = parser.add_subparsers(dest="command", required=True)
    add_cli(sub)
    args = parser.parse_args(argv)
    rc = args.func(args)
    return rc, capsys.readouterr().out


def test_bifurcation_json(capsys, tmp_path):
    rc, out = run(["bifurcation", "--bike", str(FROZEN_BIKE), "--c-delta", "2", "--speeds", "12:18", "--ntst", "40",
                   "--json", "--plot", str(tmp_path / "f.png")], capsys)
    assert rc == 0
    data = json.loads(out)
    types = {p["type"] for p in data["points"]}
    assert "H" in types and "NS" in types
    for p in data["points"]:
        assert p["branch"] in ("weave", "wobble", "equilibrium")
        assert 12 <= p["speed_m_s"] <= 18
    assert data["branches"] and (tmp_path / "f.json").exists() and (tmp_path / "f.npz").exists()


@pytest.mark.parametrize("argv, option", [
    (["bifurcation", "--speeds", "25:5"], "--speeds"),
    (["bifurcation", "--speeds", "x:5"], "--speeds"),
    (["bifurcation2", "--k-beta", "6000:3500"], "--k-beta"),
    (["bifurcation2", "--k-beta", "3500:3500"], "--k-beta"),
    (["bifurcation2"], "--k-beta"),
    (["damping", "--k-beta", "3500"], "--k-beta"),
    (["damping", "--k-beta", "3500:6000", "--n", "0"], "--n"),
    (["export", "--format", "xml", "--out", "x"], "--format"),
])
def test_bad_input_names_the_option(argv, option, capsys):
    from analysis.cli import main  # the real entry point: some ranges are checked when the options are parsed

    assert main(argv + ["--bike", str(FROZEN_BIKE)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f": error: {option}: " in err, err


@pytest.mark.parametrize("argv, words", [
    ([], "required but missing"),
    (["--k-beta", "6000:3500"], "inverted interval"),
    (["--k-beta", "3500:3500"], "empty interval"),
])
def test_bifurcation2_box_errors_say_what_is_wrong(argv, words, capsys):
    from analysis.cli import main

    assert main(["bifurcation2", "--bike", str(FROZEN_BIKE)] + argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"bifurcation2: error: --k-beta: {words}" in err, err


def test_bifurcation2_help_says_k_beta_is_required(capsys):
    from analysis.cli import main

    assert main(["bifurcation2", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "--k-beta START:STOP k_beta range in N m/rad (required)" in out, out


def test_bifurcation2_json_lists_every_curve_with_its_ends(capsys):
    rc, out = run(["bifurcation2", "--bike", str(FROZEN_BIKE), "--c-delta", "2", "--k-beta", "4700:4900",
                   "--speeds", "12:16", "--no-regions", "--json"], capsys)
    data = json.loads(out)
    assert rc == 0 and {c["name"] for c in data["curves"]} >= {"H_wo", "H_we", "NS_wo", "NS_we", "LPC_we"}
    (hh,) = data["points"]
    for c in data["curves"]:
        assert c["stop_reason"] and len(c["ends"]) == 2, c
        for e in c["ends"]:
            if e["type"] == "EP":   # on the edge of the box
                k, v = e["k_beta_Nm_rad"], e["speed_m_s"]
                assert min(abs(k - 4700), abs(k - 4900), 1e3 * abs(v - 12), 1e3 * abs(v - 16)) < 1e-6, (c["name"], e)
            else:                   # the NS curves emanate from the double-Hopf point
                assert e["type"] == "HH" and c["type"] == "NS", (c["name"], e)
                assert abs(e["k_beta_Nm_rad"] - hh["k_beta_Nm_rad"]) < 1e-6


def test_damping_and_export(capsys, tmp_path):
    rc, out = run(["damping", "--bike", str(FROZEN_BIKE), "--k-beta", "4000:5000", "--n", "2", "--json"], capsys)
    rows = json.loads(out)["minimum_c_delta"]
    assert [r["k_beta_Nm_rad"] for r in rows] == [4000.0, 5000.0]
    assert all(r["c_delta_Nms_rad"] > 0 for r in rows)
    rc, out = run(["export", "--bike", str(FROZEN_BIKE), "--format", "json", "--out", str(tmp_path)], capsys)
    assert rc == 0 and out.strip().endswith(".json")
