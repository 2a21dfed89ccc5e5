"""`shimmy calibrate`: fit a bike's uncertain parameters to the paper's published numbers."""
from __future__ import annotations

import json
from pathlib import Path

from analysis.cli.errors import UsageError
from analysis.cli.options import add_command, bike_from_args, bike_parent
from analysis.cli.paths import output_option
from analysis.cli.ranges import number
from analysis.json_data import dumps


def add_cli(subparsers) -> None:
    from analysis.calibration import DEFAULT_FREE, NONLINEAR_MAX_NFEV

    p = add_command(subparsers, "calibrate", "fit uncertain parameters to the paper's published numbers",
                    parents=[bike_parent()])
    p.add_argument("--targets", default="paper", choices=["paper"], help="target set (the paper's numbers)")
    p.add_argument("--free", default=",".join(DEFAULT_FREE), help="comma-separated parameter paths to fit")
    p.add_argument("--starts", type=number("starts"), default=6, help="number of starting points")
    p.add_argument("--seed", type=number("seed"), default=0, help="random seed of the starting points")
    p.add_argument("--nonlinear", action="store_true",
                   help="also fit the NS/LPC speeds, with the continuation in the loop (~5 s per evaluation, "
                        "tens of minutes); by default they are computed and recorded, not fitted")
    p.add_argument("--max-evaluations", type=number("evaluations"), default=NONLINEAR_MAX_NFEV,
                   help="budget of the nonlinear stage in trust-region steps (each: one evaluation per free "
                        "parameter + 1, ~5 s per evaluation)")
    p.add_argument("--start", metavar="FILE.json",
                   help="continue the nonlinear stage from the values of a checkpoint or record (skips stage 1)")
    p.add_argument("--from-record", metavar="RECORD.json",
                   help="re-run the calibration a record describes (its settings): a record file, or a shipped "
                        "bike name whose record ships (racing-hands-on); other fit options are ignored")
    output_option(p, "--out", "file", required=True, metavar="FILE.toml",
                  help="calibrated bike file (.toml); the record goes beside it")
    p.add_argument("--json", action="store_true", help="print the calibration as JSON on stdout")
    p.set_defaults(func=_cmd_calibrate)


def _start_values(path: str, free) -> dict:
    """{path: value} from a checkpoint ({"values": ..}) or a record ({"free_parameters": {p: {"value": ..}}})."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise UsageError("--start", f"cannot read {path!r}: {exc}", "a checkpoint or record JSON file") from None
    values = data.get("values") or {k: v["value"] for k, v in data.get("free_parameters", {}).items()}
    missing = [k for k in free if k not in values]
    if missing:
        raise UsageError("--start", f"{path} has no value for {missing}", "a file with a value for every --free path")
    return {k: float(values[k]) for k in free}


def _check(args) -> None:
    if not args.out.endswith(".toml"):
        raise UsageError("--out", f"got {args.out!r}", "must name a .toml file")
    if args.from_record and not Path(args.from_record).is_file():
        from bikes.parameters import DATA_DIR

        shipped = DATA_DIR / f"{args.from_record}.calibration.json"
        if not shipped.is_file():
            raise UsageError("--from-record", f"no such file {args.from_record!r}",
                             "the path of a calibration record, or a shipped bike with one")
        args.from_record = str(shipped)


def _print(result, free, out, record) -> None:
    print(f"calibrated {len(free)} parameters from {result.starts} starts in {result.run_time_s:.1f} s; "
          f"residual norm {result.residual_norm:.3g}")
    for k, v in result.values.items():
        lo, hi, _ = result.bounds[k]
        flag = "  (on a bound)" if k in result.on_bound else ""
        print(f"  {k:38s} {v:10.5g}   [{lo:g}, {hi:g}]{flag}")
    for k, target in result.targets.items():
        got = result.achieved.get(k)
        print(f"  {k:38s} target {target:8.3f}  achieved {'none' if got is None else f'{got:8.4f}'}")
    print(f"written {out} and {record}")


def _cmd_calibrate(args) -> int:
    from analysis.calibration import PAPER_NONLINEAR_TARGETS, calibrate, calibrate_from_record, write_calibration

    _check(args)
    checkpoint = Path(args.out).with_suffix(".checkpoint.json")
    if args.from_record:
        result = calibrate_from_record(args.from_record, progress=not args.json, checkpoint=checkpoint)
        free = result.free
    else:
        free = tuple(s.strip() for s in args.free.split(",") if s.strip())
        start = _start_values(args.start, free) if args.start else None
        result = calibrate(bike_from_args(args), free=free, starts=args.starts, seed=args.seed,
                           nonlinear=PAPER_NONLINEAR_TARGETS if args.nonlinear else None, start=start,
                           max_nfev_nonlinear=args.max_evaluations, checkpoint=checkpoint, progress=not args.json)
        if args.start:
            result.settings["start_from"] = str(args.start)
    record = write_calibration(result, args.out)
    if args.json:
        print(dumps(result))
        return 0
    _print(result, free, args.out, record)
    return 0
