"""`shimmy sweep frequency-map | tyre-sensitivity | monte-carlo`: the studies of `analysis.sweep.studies`
from the command line. Bad input raises a UsageError naming the option and the allowed range (the
entry point prints it as one line and exits 2).

    shimmy sweep frequency-map --speeds 5:25:2.5 --k-betas 3500:6000:500 --store map.jsonl --plot map.png
    shimmy sweep tyre-sensitivity --k-betas 3500:6000:500 --amplitude-speeds 15 --json
    shimmy sweep monte-carlo --speeds 10:25:2.5 --samples 100 --seed 1 --dask tcp://scheduler:8786
"""
from __future__ import annotations

import argparse
import os

from analysis.cli.errors import UsageError
from analysis.cli.options import add_command, bike_from_args, bike_parent, parse_overrides, positive
from analysis.cli.ranges import MAX_POINTS, parse_grid, parse_range
from analysis.json_data import dumps


def _values(text: str, field: str, unit: str = "") -> list[float]:
    """A sweep axis: 'a:b:step' (inclusive) or 'a,b,c', every value > 0."""
    return parse_range(text, field, low=0.0, low_open=True, unit=unit)


def _parse_uncertainty(text: str):
    """NAME=KIND:SPREAD with NAME a bike path (or k_beta / relaxation_length shortcuts)."""
    from analysis.sweep.studies import Uncertainty

    shortcuts = {
        "k_beta": ("k_beta_Nm_rad",), "front_frame_mass": ("front_frame.mass_kg",), "tyre_scale": ("tyre_scale",),
        "relaxation_length": ("tyres.relaxation_length_alpha_m", "tyres.relaxation_length_gamma_m"),
    }
    name, sep, rest = text.partition("=")
    kind, sep2, spread = rest.partition(":")
    if not sep or not sep2 or not name.strip():
        raise UsageError("--uncertainty", f"got {text!r}",
                         "expected NAME=normal:SPREAD or NAME=uniform:SPREAD (e.g. k_beta=normal:0.1)")
    try:
        s = float(spread)
    except ValueError:
        raise UsageError("--uncertainty", f"SPREAD of {text!r} is not a number",
                         "a relative spread, e.g. 0.1 for 10 %") from None
    name = name.strip()
    try:
        return Uncertainty(name, shortcuts.get(name, (name,)), s, kind.strip())
    except ValueError as exc:
        raise UsageError("--uncertainty", str(exc), "NAME=normal:SPREAD or NAME=uniform:SPREAD") from None


def _common() -> argparse.ArgumentParser:
    """The options every study has: the bike, the executor, the store, the output."""
    p = bike_parent(k_beta=None, c_delta=False,
                    set_help="override a parameter for every point, e.g. front_frame.mass_kg=1.6 (SI units)")
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores; 1 = in this process)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler, e.g. tcp://host:8786")
    p.add_argument("--store", metavar="FILE.jsonl", help="results store (one JSON line per finished point)")
    p.add_argument("--resume", action="store_true", help="continue the sweep of an existing --store")
    p.add_argument("--retry-failed", action="store_true", help="with --resume: recompute failed/errored points")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="F.png", help="write the study's plot")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def add_cli(subparsers) -> argparse.ArgumentParser:
    """Add `sweep` with its three studies to an argparse subparsers object."""
    sweep = add_command(subparsers, "sweep", "parameter sweeps: frequency maps, tyre sensitivity, Monte Carlo",
                        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    studies = sweep.add_subparsers(dest="study", required=True)

    p = add_command(studies, "frequency-map", "weave/wobble frequencies over (v, k_beta) (paper Figs 11-12)",
                    parents=[_common()])
    p.add_argument("--speeds", default="5:25:2.5", help="START:STOP:STEP or a,b,c in m/s (default 5:25:2.5)")
    p.add_argument("--k-betas", default="3500:6000:500", help="N m/rad (default 3500:6000:500)")
    p.add_argument("--source", choices=["simulation", "eigen", "both"], default="both",
                   help="FFT of time simulations, eigenvalues of straight running, or both (default)")
    p.add_argument("--duration", type=float, default=20.0, help="simulated time per point, s (default 20)")
    p.set_defaults(func=cmd_sweep)

    p = add_command(studies, "tyre-sensitivity", "Hopf speeds under the tyre variations of section 3.3",
                    parents=[_common()])
    p.add_argument("--k-betas", default="3500:6000:500", help="N m/rad (default 3500:6000:500)")
    p.add_argument("--hopf-speeds", default="1:40:0.25", help="Hopf search grid START:STOP:STEP, m/s")
    p.add_argument("--saturation-factors", default="0.8,1.2", help="factors on A1..A4 at fixed slopes")
    p.add_argument("--peak-factor", type=float, default=0.5, help="aligning-torque peak factor, in (0, 1)")
    p.add_argument("--scale", type=float, default=0.95, help="tyre scale factor of the 'softer tyre' variation")
    p.add_argument("--no-magic-formula", action="store_true", help="leave out the Magic Formula variation")
    p.add_argument("--amplitude-speeds", default="", help="also simulate at these speeds (m/s), e.g. 15,20")
    p.add_argument("--cycles", action="store_true",
                   help="also the NS / LPC speeds of the cycles, by continuation (~5 s per point)")
    p.add_argument("--duration", type=float, default=20.0, help="simulated time of the amplitude runs, s")
    p.set_defaults(func=cmd_sweep)

    p = add_command(studies, "monte-carlo", "probability of wobble per speed under parameter uncertainty",
                    parents=[_common()])
    p.add_argument("--speeds", default="10:25:2.5", help="START:STOP:STEP or a,b,c in m/s (default 10:25:2.5)")
    p.add_argument("--samples", type=int, default=40, help="parameter samples per speed (default 40)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--uncertainty", action="append", default=[], metavar="NAME=KIND:SPREAD",
                   help="replace the default uncertainties; NAME a bike path or k_beta, front_frame_mass, "
                        "relaxation_length, tyre_scale; KIND normal (SPREAD = sd) or uniform (+-SPREAD)")
    p.add_argument("--confidence", type=float, default=0.95, help="confidence level of the intervals, in (0, 1)")
    p.add_argument("--duration", type=float, default=20.0, help="simulated time per point, s (default 20)")
    p.set_defaults(func=cmd_sweep)
    return sweep


def _run_options(args) -> dict:
    """The executor and store options of the engine (`analysis.sweep.run_sweep`), checked."""
    if args.workers is not None and not 1 <= args.workers <= 4096:
        raise UsageError("--workers", f"got {args.workers}", "must be an integer >= 1 and at most 4096")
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
    opts = {"workers": args.workers, "store": args.store, "resume": True, "retry_failed": args.retry_failed,
            "progress": False if args.no_progress else None}
    if args.dask:
        opts["dask"] = args.dask
        opts.pop("workers")
    return opts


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
        print(f"shimmy sweep: interrupted: {str(exc) or 'Ctrl-C'}{where}", file=sys.stderr)
        return 130 if isinstance(exc, KeyboardInterrupt) else 1


def _frequency_map(st, args, common):
    speeds = _values(args.speeds, "--speeds", "m/s")
    ks = _values(args.k_betas, "--k-betas", "N m/rad")
    return st.frequency_map(args.bike, speeds, ks, source=args.source, duration_s=args.duration, **common)


def _tyre_sensitivity(st, args, common):
    from analysis.sweep.tasks import resolve_bike

    ks = _values(args.k_betas, "--k-betas", "N m/rad")
    hopf = parse_grid(args.hopf_speeds, "--hopf-speeds", max_points=100_001)
    if hopf.start <= 0 or hopf.stop <= hopf.start:
        raise UsageError("--hopf-speeds", f"got {args.hopf_speeds!r}", "need 0 < START < STOP, STEP > 0")
    factors = _values(args.saturation_factors, "--saturation-factors") if args.saturation_factors else []
    if not (0 < args.peak_factor < 1):
        raise UsageError("--peak-factor", f"got {args.peak_factor!r}", "must lie in (0, 1)")
    positive("--scale", args.scale)
    amp = _values(args.amplitude_speeds, "--amplitude-speeds", "m/s") if args.amplitude_speeds else []
    variations = st.default_tyre_variations(resolve_bike(args.bike, common["overrides"]), factors,
                                            args.peak_factor, args.scale, not args.no_magic_formula)
    return st.tyre_sensitivity(args.bike, ks, variations=variations,
                               hopf_speeds_m_s=(hopf.start, hopf.stop, hopf.step), amplitude_speeds_m_s=amp,
                               duration_s=args.duration, cycle_bifurcations=args.cycles, **common)


def _monte_carlo(st, args, common):
    speeds = _values(args.speeds, "--speeds", "m/s")
    if not (1 <= args.samples <= MAX_POINTS):
        raise UsageError("--samples", f"got {args.samples}", f"must be an integer in [1, {MAX_POINTS}]")
    if not (0 < args.confidence < 1):
        raise UsageError("--confidence", f"got {args.confidence!r}", "must lie in (0, 1)")
    unc = [_parse_uncertainty(u) for u in args.uncertainty] or list(st.DEFAULT_UNCERTAINTIES)
    return st.monte_carlo(args.bike, speeds, n_samples=args.samples, uncertainties=unc, seed=args.seed,
                          duration_s=args.duration, confidence=args.confidence, **common)


STUDIES = {"frequency-map": _frequency_map, "tyre-sensitivity": _tyre_sensitivity, "monte-carlo": _monte_carlo}


def _cmd_sweep(args) -> int:
    from analysis.sweep import studies as st

    positive("--duration", args.duration, "s")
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
    print(f"points: {summ['n_points']} ({summ['reused']} from the store, {summ['computed']} computed; "
          f"{summ['failed']} failed, {summ['error']} errors) in {summ['wall_time_s']:.1f} s")
    for e in res.sweep.errors()[:5]:
        print(f"  {e['status']}: {e['point']}: {e['type']}: {e['message']}")
    if args.store:
        print(f"store: {args.store}")
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0
