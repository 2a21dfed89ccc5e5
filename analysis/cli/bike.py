"""`shimmy bike list | show | template | import`: bike files for users (issue 17.7)."""
from __future__ import annotations

import sys
import warnings

from analysis.cli.errors import UsageError, usage_from
from analysis.cli.options import DEFAULT_BIKE, add_command, bike_from_args, bike_parent
from analysis.cli.paths import output_option
from analysis.cli.ranges import number
from analysis.json_data import dumps


def _cmd_list(args) -> int:
    from bikes import available_bikes, load_bike

    for name in available_bikes():
        print(f"{name:28s} {load_bike(name).description}")
    return 0


def _short(text: str, width: int) -> str:
    return text if len(text) <= width else text[: width - 3] + "..."


def _cmd_show(args) -> int:
    from bikes.bike_file import parameter_rows

    bike = bike_from_args(args, "BIKE")
    rows = parameter_rows(bike)
    if args.json:
        print(dumps({"name": bike.name, "description": bike.description, "tyre_model": bike.tyres.model,
                     "parameters": rows}))
        return 0
    print(f"bike {bike.name!r}: {bike.description}")
    print(f"{'parameter (--set name)':36s} {'value':>14s} {'unit':10s} source")
    for r in rows:
        print(f"{r['name']:36s} {r['value']:14.6g} {r['unit']:10s} {_short(r['source'], args.width)}")
    print(f"{'tyres.model':36s} {bike.tyres.model:>14s}")
    return 0


def _write(bike, out: str, what: str) -> int:
    from bikes.atomic_files import write_text
    from bikes.bike_file import commented_toml

    write_text(out, commented_toml(bike))
    print(f"wrote {out} ({what}); use it with --bike {out}")
    return 0


def _cmd_template(args) -> int:
    if not args.out.endswith(".toml"):
        raise UsageError("--out", f"got {args.out!r}", "must name a .toml file")
    return _write(bike_from_args(args, "--from"), args.out, f"a copy of {args.bike!r} to edit")


def _cmd_import(args) -> int:
    from bikes.from_bicycleparameters import ImportFailed, UnphysicalValueWarning, import_bike

    if not args.out.endswith(".toml"):
        raise UsageError("--out", f"got {args.out!r}", "must name a .toml file")
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UnphysicalValueWarning)
            bike = import_bike(args.name, args.data)
    except ImportFailed as exc:
        raise usage_from("NAME" if "no parameter set" in str(exc) else "--data", str(exc)) from None
    for w in caught:
        if issubclass(w.category, UnphysicalValueWarning):
            print(f"{args.prog}: warning: {w.message}", file=sys.stderr)
    return _write(bike, args.out, f"bicycleparameters' {args.name}")


def add_cli(subparsers) -> None:
    p = add_command(subparsers, "bike", "bike files: list the shipped ones, show one, write a template, import one")
    sub = p.add_subparsers(dest="bike_command", required=True)
    q = add_command(sub, "list", "the shipped bikes")
    q.set_defaults(func=_cmd_list)

    q = add_command(sub, "show", "a bike's parameters with units and sources",
                    parents=[bike_parent(k_beta=None, c_delta=False, bike_flag=False)])
    q.add_argument("bike", metavar="BIKE", nargs="?", default=DEFAULT_BIKE, help="shipped bike name or TOML path")
    q.add_argument("--width", type=number("columns"), default=60, help="characters of each source shown")
    q.add_argument("--json", action="store_true", help="print the parameters as JSON on stdout")
    q.set_defaults(func=_cmd_show)

    q = add_command(sub, "template", "write a complete, commented bike file to start from",
                    parents=[bike_parent(k_beta=None, c_delta=False, bike_flag=False)])
    q.add_argument("--from", dest="bike", default=DEFAULT_BIKE, metavar="BIKE",
                   help="the shipped bike (or TOML path) the file starts from")
    output_option(q, "--out", "file", required=True, metavar="FILE.toml", help="the bike file to write")
    q.set_defaults(func=_cmd_template)

    q = add_command(sub, "import", "a bicycleparameters parameter set as a bike file (needs bicycleparameters)")
    q.add_argument("name", metavar="NAME", help="a measured bicycle bicycleparameters ships (Benchmark, Browser, "
                                                "Browserins, Crescendo, Fisher, Pista, Rigid, Silver, Yellow, "
                                                "Yellowrev) or one of --data")
    q.add_argument("--data", metavar="DIR", help="a bicycleparameters data folder (default: the one it ships)")
    output_option(q, "--out", "file", required=True, metavar="FILE.toml", help="the bike file to write")
    q.set_defaults(func=_cmd_import)

