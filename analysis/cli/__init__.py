"""The `shimmy` command line, on top of every other package: one module per command group
(`linear`: eig, hopf; `simulate`; `report`; `bifurcation`: bifurcation, bifurcation2, damping,
export; `compare`; `calibrate`; `rides`: ride, hysteresis; `scenario`; `sweep`), the shared bike
options (`options`), the number grammar (`ranges`) and the one error path (`errors`).

Nothing outside this package imports it or argparse; the studies below take typed arguments.
"""
from analysis.cli.errors import UsageError
from analysis.cli.entry import build_parser, main

__all__ = ["UsageError", "build_parser", "main"]
