"""`shimmy scenario list` and `shimmy scenario run` (an alias of `shimmy ride`)."""
from __future__ import annotations

from analysis.cli.options import add_command


def _cmd_list(args) -> int:
    from scenarios.scenario import available_scenarios, load_scenario

    for name in available_scenarios():
        sc = load_scenario(name)
        print(f"{name:28s} {getattr(sc, 'description', '')}")
    return 0


def add_cli(subparsers) -> None:
    from analysis.cli.rides import ride_bike_parent, add_ride_arguments

    p = add_command(subparsers, "scenario", "named rides: list them, or run one (Figure 9 analogue)")
    sub = p.add_subparsers(dest="scenario_command", required=True)
    q = add_command(sub, "list", "the shipped scenarios (and those on SHIMMY_SCENARIO_PATH)")
    q.set_defaults(func=_cmd_list)
    q = add_command(sub, "run", "the same as `shimmy ride`", parents=[ride_bike_parent()])
    add_ride_arguments(q)
