"""`shimmy report`: the cross-model report against the paper."""
from __future__ import annotations

from analysis.cli.errors import UsageError
from analysis.cli.options import add_command, bike_from_args, bike_parent
from analysis.cli.paths import output_option


def cmd_report(args) -> int:
    from analysis.report import build_report
    from analysis.report.staging import is_replaceable

    if not is_replaceable(args.out):
        raise UsageError("--out", f"{args.out} exists and is not a shimmy report",
                         "a new folder, an empty one, or the folder of an earlier report (it is replaced)")
    path = build_report(bike_from_args(args), args.out, quick=args.quick, full=args.full, cache=not args.no_cache)
    print(f"report written to {path}")
    return 0


def add_cli(subparsers) -> None:
    p = add_command(subparsers, "report", "the cross-model report against the paper", parents=[bike_parent()])
    output_option(p, "--out", "folder", default="report", metavar="DIR",
                  help="output folder (built beside it and swapped in when complete; default: report)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="smaller grids, no multibody runs (for tests)")
    mode.add_argument("--full", action="store_true",
                      help="add the two-parameter, frequency and steering-damper diagrams (paper Figures 10-14), "
                           "the multibody run at 14.1 m/s, the constant-speed hysteresis check and the full "
                           "cross-check of the two models (long: see README)")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute every section (default: reuse the results cache in ~/.cache/shimmy/report "
                        "or $SHIMMY_CACHE_DIR/report, keyed by the bike, the code version and the mode)")
    p.set_defaults(func=cmd_report)
