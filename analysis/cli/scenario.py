"""`shimmy scenario list` and `shimmy scenario run NAME [--model reduced|multibody] [--out DIR] [--json]`."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.cli.errors import UsageError
from analysis.cli.options import add_command, scenario_from
from analysis.json_data import dumps, write_json
from bikes.atomic_files import write_npz

MODELS = ("reduced", "multibody")


def _summary(ride) -> dict:
    """The issue's JSON: status, onset / disappearance speeds (first episode), frequency, peak."""
    d = ride.to_dict()
    episodes = d["onset"].get("episodes", [])
    first = episodes[0] if episodes else {}
    return {"scenario": d["scenario"], "model": d["model"], "status": d["status"], "message": d["message"],
            "onset_speed_m_s": None if first.get("started_before_record") else first.get("speed_start_m_s"),
            "disappearance_speed_m_s": first.get("speed_end_m_s"),
            "wobble_frequency_hz": first.get("frequency_hz"),
            "peak_lateral_acceleration_g": d["max_abs_lateral_acceleration_g"], "sensor": d["sensor"],
            "episodes": episodes}


def _write_outputs(ride, out: Path) -> list[str]:
    """Time series (NPZ), the Figure 9 analogue (spectrogram and speed) and the summary JSON."""
    from analysis.rides import plot_ride

    sim, sig = ride.simulation, ride.signals
    write_npz(out / "timeseries.npz", t_s=sim.t_s, **{k: np.asarray(v) for k, v in sim.outputs.items()},
              imu_lateral_acceleration_g=sig.lateral_acceleration_g)
    plot_ride(ride, out / "ride.png", title=f"{ride.scenario.name} ({ride.model_kind})")
    write_json(out / "summary.json", _summary(ride), indent=1)
    return ["timeseries.npz", "ride.png", "summary.json"]


def _cmd_list(args) -> int:
    from scenarios.scenario import available_scenarios, load_scenario

    for name in available_scenarios():
        sc = load_scenario(name)
        print(f"{name:28s} {getattr(sc, 'description', '')}")
    return 0


def _cmd_run(args) -> int:
    from analysis.rides import run_scenario

    if args.model not in MODELS:
        raise UsageError("--model", f"got {args.model!r}", "one of reduced, multibody")
    ride = run_scenario(scenario_from("NAME", args.name), model_kind=args.model)
    files = _write_outputs(ride, Path(args.out)) if args.out else []
    if args.json:
        print(dumps(_summary(ride)))
        return 0
    print(ride.summary())
    if files:
        print(f"  wrote {', '.join(files)} to {args.out}")
    return 0


def add_cli(subparsers) -> None:
    p = add_command(subparsers, "scenario", "named rides: list them, or run one (Figure 9 analogue)")
    sub = p.add_subparsers(dest="scenario_command", required=True)
    q = add_command(sub, "list", "the shipped scenarios (and those on SHIMMY_SCENARIO_PATH)")
    q.set_defaults(func=_cmd_list)
    q = add_command(sub, "run", "simulate a scenario and find the wobble onset")
    q.add_argument("name", help="scenario name (see `shimmy scenario list`) or path of a TOML file")
    q.add_argument("--model", default="reduced", help="reduced (default) or multibody")
    q.add_argument("--out", help="folder for the time series (NPZ), the figures and summary.json")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=_cmd_run)
