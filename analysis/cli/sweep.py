"""`shimmy sweep frequency-map | tyre-sensitivity | monte-carlo`: the studies of `analysis.sweep.studies`."""
from __future__ import annotations

import argparse
import os

from analysis.cli.errors import UsageError, interrupted_status
from analysis.cli.options import add_command, bike_from_args, bike_parent, parse_overrides
from analysis.cli.paths import output_option
from analysis.cli.ranges import number, parse_grid, parse_range
from analysis.json_data import dumps
from bikes.physical_ranges import RANGES

DESCRIPTION = """parameter sweeps over many points, on local worker processes or a dask cluster; every
finished point is stored at once (--store), so an interrupted sweep resumes where it stopped (--resume).

examples:
    shimmy sweep frequency-map --speeds 5:25:2.5 --k-betas 3500:6000:500 --store map.jsonl --plot map.png
    shimmy sweep tyre-sensitivity --k-betas 3500:6000:500 --amplitude-speeds 15 --json
    shimmy sweep monte-carlo --speeds 10:25:2.5 --samples 100 --seed 1 --dask tcp://scheduler:8786
"""


def _values(text: str, field: str, quantity: str) -> list[float]:
    """A sweep axis: 'a:b:step' (inclusive) or 'a,b,c', every value in `RANGES[quantity]`, at most
    the points of one sweep."""
    return parse_range(text, field, quantity=quantity, max_points=int(RANGES["sweep_points"].high))


def _check_size(field: str, *counts: int) -> None:
    """The points of a sweep (the product of `counts`, its axes' lengths) within the cap; the
    error names `field`, the option that sizes it."""
    n = 1
    for c in counts:
        n *= max(1, c)
    cap = int(RANGES["sweep_points"].high)
    if n > cap:
        raise UsageError(field, f"{' x '.join(str(c) for c in counts)} = {n} points",
                         f"at most {cap} points in one sweep (the cap)")


UNCERTAINTY_SHORTCUTS = {
    "k_beta": ("k_beta_Nm_rad",), "front_frame_mass": ("front_frame.mass_kg",), "tyre_scale": ("tyre_scale",),
    "relaxation_length": ("tyres.relaxation_length_alpha_m", "tyres.relaxation_length_gamma_m"),
}


def _parse_uncertainty(text: str):
    """NAME=KIND:SPREAD with NAME a bike parameter (as in the bike file, or an alias) or one of the
    shortcuts; an unknown NAME is named with the nearest valid one."""
    from analysis.sweep.studies import Uncertainty
    from bikes.parameters import override_names
    from bikes.physical_ranges import suggest

    form = "NAME=normal:SPREAD or NAME=uniform:SPREAD (e.g. k_beta=normal:0.1)"
    name, sep, rest = text.partition("=")
    kind, sep2, spread = rest.partition(":")
    name = name.strip()
    if not sep or not sep2 or not name:
        raise UsageError("--uncertainty", f"got {text!r}", f"expected {form}")
    if name not in UNCERTAINTY_SHORTCUTS and name not in override_names():
        raise UsageError("--uncertainty", f"unknown parameter {name!r}",
                         suggest(name, [*UNCERTAINTY_SHORTCUTS, *override_names()]))
    try:
        s = float(spread)
    except ValueError:
        raise UsageError("--uncertainty", f"SPREAD of {text!r} is not a number",
                         "a relative spread, e.g. 0.1 for 10 %") from None
    try:
        return Uncertainty(name, UNCERTAINTY_SHORTCUTS.get(name, (name,)), s, kind.strip())
    except ValueError as exc:
        raise UsageError("--uncertainty", str(exc), form) from None


def _common() -> argparse.ArgumentParser:
    """The options every study has: the bike, the executor, the store, the output."""
    p = bike_parent(k_beta=None, c_delta=False,
                    set_help="override a parameter for every point, e.g. front_frame.mass_kg=1.6 (SI units)")
    p.add_argument("--workers", type=number("workers"),
                   help="local worker processes (default: all cores; 1 = in this process)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler, e.g. tcp://host:8786")
    output_option(p, "--store", "store", metavar="FILE.jsonl", help="results store (one JSON line per finished point)")
    p.add_argument("--resume", action="store_true", help="continue the sweep of an existing --store")
    p.add_argument("--retry-failed", action="store_true", help="with --resume: recompute failed/errored points")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    output_option(p, "--plot", "file", metavar="F.png", help="write the study's plot")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def add_cli(subparsers) -> argparse.ArgumentParser:
    """Add `sweep` with its three studies to an argparse subparsers object."""
    sweep = add_command(subparsers, "sweep", "parameter sweeps: frequency maps, tyre sensitivity, Monte Carlo",
                        description=DESCRIPTION)
    studies = sweep.add_subparsers(dest="study", required=True)

    p = add_command(studies, "frequency-map", "weave/wobble frequencies over (v, k_beta) (paper Figs 11-12)",
                    parents=[_common()])
    p.add_argument("--speeds", default="5:25:2.5", help="START:STOP:STEP or a,b,c in m/s")
    p.add_argument("--k-betas", default="3500:6000:500", help="START:STOP:STEP or a,b,c in N m/rad")
    p.add_argument("--source", choices=["simulation", "eigen", "both"], default="both",
                   help="FFT of time simulations, eigenvalues of straight running, or both")
    p.add_argument("--duration", type=number("duration_s"), default=20.0, help="simulated time per point, s")
    p.set_defaults(func=cmd_sweep)

    p = add_command(studies, "tyre-sensitivity", "Hopf speeds under the tyre variations of section 3.3",
                    parents=[_common()])
    p.add_argument("--k-betas", default="3500:6000:500", help="START:STOP:STEP or a,b,c in N m/rad")
    p.add_argument("--hopf-speeds", default="1:40:0.25", help="Hopf search grid START:STOP:STEP, m/s")
    p.add_argument("--saturation-factors", default="0.8,1.2", help="factors on A1..A4 at fixed slopes")
    p.add_argument("--peak-factor", type=number("open_fraction"), default=0.5,
                   help="aligning-torque peak factor, in (0, 1)")
    p.add_argument("--scale", type=number("factor"), default=0.95,
                   help="tyre scale factor of the 'softer tyre' variation")
    p.add_argument("--no-magic-formula", action="store_true", help="leave out the Magic Formula variation")
    p.add_argument("--amplitude-speeds", default="", help="also simulate at these speeds (m/s), e.g. 15,20")
    p.add_argument("--cycles", action="store_true",
                   help="also the NS / LPC speeds of the cycles, by continuation (~5 s per point)")
    p.add_argument("--duration", type=number("duration_s"), default=20.0,
                   help="simulated time of the amplitude runs, s")
    p.set_defaults(func=cmd_sweep)

    p = add_command(studies, "monte-carlo", "probability of wobble per speed under parameter uncertainty",
                    parents=[_common()])
    p.add_argument("--speeds", default="10:25:2.5", help="START:STOP:STEP or a,b,c in m/s")
    p.add_argument("--samples", type=number("samples"), default=40, help="parameter samples per speed")
    p.add_argument("--seed", type=number("seed"), default=0, help="random seed of the samples")
    p.add_argument("--uncertainty", action="append", default=[], metavar="NAME=KIND:SPREAD",
                   help="replace the default uncertainties; NAME a bike path or k_beta, front_frame_mass, "
                        "relaxation_length, tyre_scale; KIND normal (SPREAD = sd) or uniform (+-SPREAD)")
    p.add_argument("--confidence", type=number("open_fraction"), default=0.95,
                   help="confidence level of the intervals, in (0, 1)")
    p.add_argument("--duration", type=number("duration_s"), default=20.0, help="simulated time per point, s")
    p.set_defaults(func=cmd_sweep)
    return sweep


def _run_options(args) -> dict:
    """The executor and store options of the engine (`analysis.sweep.run_sweep`), checked."""
    if args.dask is not None and args.workers is not None:
        raise UsageError("--workers", "given with --dask", "one of the two (the dask cluster has its own workers)")
    if args.dask is not None and "://" not in args.dask and ":" not in args.dask:
        raise UsageError("--dask", f"got {args.dask!r}", "expected a scheduler address like tcp://host:8786")
    if args.resume and not args.store:
        raise UsageError("--resume", "given without --store", "--resume needs --store FILE.jsonl")
    if args.retry_failed and not args.resume:
        raise UsageError("--retry-failed", "given without --resume", "--retry-failed needs --resume")
    if args.store and not args.resume and os.path.exists(args.store) and os.path.getsize(args.store) > 0:
        raise UsageError("--store", f"{args.store} exists", "pass --resume to continue it, or choose another file")
    if args.store and args.resume:
        _check_store(args.store, args.prog)
    opts = {"workers": args.workers, "store": args.store, "resume": True, "retry_failed": args.retry_failed,
            "progress": False if args.no_progress else None}
    if args.dask:
        opts["dask"] = args.dask
        opts.pop("workers")
    return opts


def _check_store(path: str, prog: str) -> None:
    """Read the store to resume: a store with damaged lines is resumed with one warning line that
    names them (their points are recomputed); a file that holds more damage than records is
    refused (it is probably not a results store)."""
    import sys
    import warnings

    from analysis.sweep.store import JsonlStore, describe_damage

    store = JsonlStore(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        n = sum(1 for _ in store.iter_records())
    if store.damaged and len(store.damaged) >= max(1, n):
        raise UsageError("--store", describe_damage(path, store.damaged).replace(": skipped", ": holds", 1)
                         + f" and {n} valid records", "a results store of shimmy sweep (one JSON record per line)")
    if store.damaged:
        print(f"{prog}: warning: --store: {describe_damage(path, store.damaged)}; their points are recomputed",
              file=sys.stderr)
    warnings.filterwarnings("ignore", category=RuntimeWarning, module="analysis.sweep")


def cmd_sweep(args) -> int:
    """Run the chosen study; an interruption (Ctrl-C, lost executor) prints one line and returns 1
    (130 for Ctrl-C): what finished is in the store."""
    import sys

    from analysis.sweep.engine import SweepInterrupted
    from analysis.sweep.store import StoreBusyError

    try:
        return _cmd_sweep(args)
    except StoreBusyError as exc:
        raise UsageError("--store", str(exc), "one sweep at a time per store") from None
    except (SweepInterrupted, KeyboardInterrupt) as exc:
        where = (f"; the finished points are in {args.store}: rerun with --resume to continue" if args.store
                 else "; nothing was kept (no --store)")
        print(f"{args.prog}: interrupted: {str(exc) or 'Ctrl-C'}{where}", file=sys.stderr)
        return interrupted_status(exc) if isinstance(exc, KeyboardInterrupt) else 1


def _frequency_map(st, args, common):
    speeds = _values(args.speeds, "--speeds", "speed_m_s")
    ks = _values(args.k_betas, "--k-betas", "k_beta_Nm_rad")
    _check_size("--speeds", len(speeds), len(ks))
    return st.frequency_map(args.bike, speeds, ks, source=args.source, duration_s=args.duration, **common)


def _tyre_sensitivity(st, args, common):
    from analysis.sweep.tasks import resolve_bike

    ks = _values(args.k_betas, "--k-betas", "k_beta_Nm_rad")
    hopf = parse_grid(args.hopf_speeds, "--hopf-speeds", max_points=100_001)
    speed = RANGES["speed_m_s"]
    if not (speed.contains(hopf.start) and speed.contains(hopf.stop)) or hopf.stop <= hopf.start:
        raise UsageError("--hopf-speeds", f"got {args.hopf_speeds!r}",
                         f"need START < STOP, both {speed.describe()}, STEP > 0")
    factors = _values(args.saturation_factors, "--saturation-factors", "factor") if args.saturation_factors else []
    amp = _values(args.amplitude_speeds, "--amplitude-speeds", "speed_m_s") if args.amplitude_speeds else []
    _check_size("--k-betas", len(ks), len(factors) + 3, len(amp) + 1)  # variations: factors, peak, scale, MF
    variations = st.default_tyre_variations(resolve_bike(args.bike, common["overrides"]), factors,
                                            args.peak_factor, args.scale, not args.no_magic_formula)
    return st.tyre_sensitivity(args.bike, ks, variations=variations,
                               hopf_speeds_m_s=(hopf.start, hopf.stop, hopf.step), amplitude_speeds_m_s=amp,
                               duration_s=args.duration, cycle_bifurcations=args.cycles, **common)


def _monte_carlo(st, args, common):
    speeds = _values(args.speeds, "--speeds", "speed_m_s")
    _check_size("--samples", len(speeds), args.samples)
    unc = [_parse_uncertainty(u) for u in args.uncertainty] or list(st.DEFAULT_UNCERTAINTIES)
    return st.monte_carlo(args.bike, speeds, n_samples=args.samples, uncertainties=unc, seed=args.seed,
                          duration_s=args.duration, confidence=args.confidence, **common)


STUDIES = {"frequency-map": _frequency_map, "tyre-sensitivity": _tyre_sensitivity, "monte-carlo": _monte_carlo}


def _cmd_sweep(args) -> int:
    from analysis.sweep import studies as st

    opts = _run_options(args)
    bike_from_args(args)  # --bike and --set checked before the sweep starts
    overrides = parse_overrides(args.set)
    common = {"overrides": overrides or None, "plot": args.plot, **opts}
    res = STUDIES[args.study](st, args, common)
    if args.json:
        print(dumps(res))
        return 0
    print(res.text())
    summ = res.sweep.summary()
    print(f"{res.sweep.outcome_text()} ({summ['reused']} from the store, {summ['computed']} computed in "
          f"{summ['wall_time_s']:.1f} s)")
    for e in res.sweep.errors()[:5]:
        print(f"  {e['status']}: {e['point']}: {e['type']}: {e['message']}")
    if args.store:
        print(f"store: {args.store}")
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0
