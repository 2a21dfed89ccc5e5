"""`shimmy report`: the cross-model report against the paper."""
from __future__ import annotations

from analysis.cli.options import add_command, bike_from_args, bike_parent
from analysis.cli.paths import output_option


def cmd_report(args) -> int:
    from analysis.report import build_report

    path = build_report(bike_from_args(args), args.out, quick=args.quick, full=args.full)
    print(f"report written to {path}")
    return 0


def add_cli(subparsers) -> None:
    p = add_command(subparsers, "report", "the cross-model report against the paper", parents=[bike_parent()])
    output_option(p, "--out", "folder", default="report", metavar="DIR", help="output folder")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="smaller grids (for tests)")
    mode.add_argument("--full", action="store_true",
                      help="add the two-parameter, frequency and steering-damper diagrams (paper Figures 10-14) "
                           "and the full cross-check of the two models (~18 min)")
    p.set_defaults(func=cmd_report)
