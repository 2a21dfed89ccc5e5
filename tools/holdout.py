#!/usr/bin/env python
"""Run the held-out (leave-one-out) check of the calibration and print its markdown table.

    nice -n 10 python tools/holdout.py --stage linear --record analysis/data/holdout-linear.json
    nice -n 10 python tools/holdout.py --stage nonlinear --record holdout-nonlinear.json   # hours

The record is written after every finished fit; running the same command again resumes. See
`analysis.holdout` for what is fitted and what is predicted.
"""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stage", choices=("linear", "nonlinear"), default="linear")
    ap.add_argument("--bike", default="racing-hands-on-measured", help="the bicycle the fits start from")
    ap.add_argument("--record", required=True, help="JSON record (written after every fit; resumes)")
    ap.add_argument("--only", help="comma-separated left-out targets to run ('all': the fit to every target)")
    ap.add_argument("--starts", type=int, default=8, help="starting points of stage 1 (>= 1)")
    ap.add_argument("--max-steps", type=int, default=20,
                    help="trust-region steps of each nonlinear fit (>= 1; each ~12 continuation runs)")
    ap.add_argument("--table-only", action="store_true", help="print the recorded table, fit nothing")
    args = ap.parse_args(argv)
    from analysis.holdout import HoldoutResult, leave_one_out, markdown_table
    from bikes import load_bike

    for name, value in (("--starts", args.starts), ("--max-steps", args.max_steps)):
        if value < 1:
            print(f"{name} must be >= 1, got {value}", file=sys.stderr)
            return 2
    if args.table_only:
        result = HoldoutResult.load(args.record)
    else:
        only = None if not args.only else [s.strip() for s in args.only.split(",") if s.strip()]
        try:
            result = leave_one_out(load_bike(args.bike), stage=args.stage, starts=args.starts, record=args.record,
                                   only=only, max_nfev_nonlinear=args.max_steps)
        except ValueError as exc:
            print(exc, file=sys.stderr)
            return 2
    print(markdown_table(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
