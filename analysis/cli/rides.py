"""`shimmy ride` (a named scenario and its wobble onset) and `shimmy hysteresis` (onset and
disappearance speed against the ramp acceleration)."""
from __future__ import annotations

import math

from analysis.cli.errors import UsageError
from analysis.cli.options import add_command, bike_from_args, bike_parent, parse_overrides, scenario_from
from analysis.cli.ranges import parse_list
from analysis.json_data import dumps

MODELS = ("reduced", "multibody")


def _in(field: str, value, low: float, high: float, low_open: bool = True, unit: str = "") -> None:
    """None passes; else a finite number in (low, high] (or [low, high]) or a UsageError."""
    if value is None:
        return
    ok = math.isfinite(value) and (value > low if low_open else value >= low) and value <= high
    if not ok:
        rng = f"{'(' if low_open else '['}{low:g}, {high:g}]" + (f" {unit}" if unit else "")
        raise UsageError(field, f"got {value!r}", f"must lie in {rng}")


def _cmd_ride(args) -> int:
    from analysis.rides import plot_ride, run_scenario

    if args.model not in MODELS:
        raise UsageError("--model", f"got {args.model!r}", "one of reduced, multibody")
    _in("--threshold", args.threshold, 0.0, 100.0, unit="g")
    ride = run_scenario(scenario_from("SCENARIO", args.scenario), model_kind=args.model, threshold_g=args.threshold)
    if args.plot:
        plot_ride(ride, args.plot)
    if args.json:
        print(dumps(ride))
        return 0
    print(ride.summary())
    if args.plot:
        print(f"  plot written to {args.plot}")
    return 0


def _hysteresis_options(args) -> dict:
    """The study's keyword arguments from the options, each checked."""
    accs = (None if args.accelerations is None else
            parse_list(args.accelerations, "--accelerations", names="A1,A2,... in m/s^2", low=0.0, low_open=True,
                       high=10.0, unit="m/s^2"))
    speeds = (None, None)
    if args.speeds is not None:
        speeds = parse_list(args.speeds, "--speeds", count=2, names="START,TURN in m/s", low=0.0, low_open=True,
                            high=40.0, unit="m/s")
        if speeds[0] == speeds[1]:
            raise UsageError("--speeds", f"got {args.speeds!r}", "START and TURN must differ")
    _in("--hold", args.hold, 0.0, 600.0, low_open=False, unit="s")
    _in("--threshold", args.threshold, 0.0, 100.0, unit="g")
    _in("--onset-fraction", args.onset_fraction, 0.0, 1.0)
    if args.threshold is not None and args.onset_fraction is not None:
        raise UsageError("--threshold", "given with --onset-fraction",
                         "the two exclude each other (absolute or relative criterion)")
    _in("--quasi-static", args.quasi_static, 0.0, 1e4, low_open=False, unit="s")
    return dict(accelerations_m_s2=accs, start_m_s=speeds[0], turn_m_s=speeds[1], hold_s=args.hold,
                threshold_g=args.threshold, onset_fraction=args.onset_fraction,
                quasi_static_duration_s=args.quasi_static, progress=not args.json and not args.no_progress)


def _print_hysteresis(result, plot) -> None:
    vh = "" if result.hopf_speed_m_s is None else f", wobble Hopf at {result.hopf_speed_m_s:.3f} m/s"
    ns = ("" if result.reference is None or result.reference.ns_speed_m_s is None
          else f", v_NSwo (continuation) {result.reference.ns_speed_m_s:.3f} m/s")
    print(f"hysteresis of {result.bike} ({result.direction}-sweep {result.start_m_s:g} -> {result.turn_m_s:g} m/s; "
          f"criterion: {result.criterion}{vh}{ns})")
    print(result.table())
    if result.quasi_static:
        print(result.quasi_static_table())
    print(result.conclusion)
    if plot:
        print(f"plot written to {plot}")


def _cmd_hysteresis(args) -> int:
    from analysis.rides import DEFAULT_SWEEP_BIKE, default_sweep_scenario, hysteresis_study, plot_hysteresis

    kwargs = _hysteresis_options(args)
    overrides = parse_overrides(args.set, k_beta=args.k_beta)
    if args.bike is not None:
        bike_from_args(args)  # --bike, --set and --k-beta checked before the ramps start
    if args.scenario is not None:
        scenario_from("--scenario", args.scenario)
    scenario = args.scenario
    if scenario is None:
        # the bike's shipped sweep (its ramp speeds and settling suit its attractors), if there is one
        scenario = default_sweep_scenario(args.bike or DEFAULT_SWEEP_BIKE)
    if scenario is not None and args.bike is None:
        result = hysteresis_study(scenario, overrides=overrides or None, **kwargs)
    else:
        result = hysteresis_study(scenario, bike=args.bike, overrides=overrides, **kwargs)
    if args.plot:
        plot_hysteresis(result, args.plot)
    if args.json:
        print(dumps(result))
    else:
        _print_hysteresis(result, args.plot)
    return 0


def add_cli(subparsers) -> None:
    """Add `ride` and `hysteresis` to an argparse subparsers object (commands set `func`)."""
    from analysis.rides import STUDY_THRESHOLD_G

    p = add_command(subparsers, "ride", "simulate a named scenario and find the wobble onset (Figure 9 analogue)")
    p.add_argument("scenario", metavar="SCENARIO", help="shipped scenario name or path of a TOML file")
    p.add_argument("--model", default="reduced", help="reduced (default) or multibody")
    p.add_argument("--threshold", type=float, help="envelope threshold in g (default: the scenario's)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE.png", help="lateral acceleration, spectrogram, speed with v_NS")
    p.set_defaults(func=_cmd_ride)

    bike = bike_parent(bike_default=None, c_delta=False, set_help="override a bike parameter",
                       bike_help="bike name or TOML path (default: the sweep-racing-hands-on scenario; a bike "
                                 "with a shipped sweep scenario uses it)")
    p = add_command(subparsers, "hysteresis", "wobble onset / disappearance speed against the ramp acceleration",
                    parents=[bike])
    p.add_argument("--scenario", help="a sweep scenario (there_and_back speed) to take the setup from")
    p.add_argument("--accelerations", metavar="A1,A2,...",
                   help="ramp accelerations in m/s^2 (default 0.05,0.1,0.2,0.5,1)")
    p.add_argument("--speeds", metavar="START,TURN",
                   help="ramp from START to TURN and back (default: around the wobble Hopf)")
    p.add_argument("--hold", type=float, help="hold at the turn speed, s (default 5)")
    p.add_argument("--threshold", type=float,
                   help=f"envelope threshold in g (default: the scenario's, or {STUDY_THRESHOLD_G:g})")
    p.add_argument("--onset-fraction", type=float, metavar="F",
                   help="relative criterion: wobble while the envelope >= F x the wobble cycle's amplitude "
                        "(continuation)")
    p.add_argument("--quasi-static", type=float, metavar="SECONDS",
                   help="constant-speed check across the slowest loop from both sides, SECONDS per run (0: off)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE.png")
    p.set_defaults(func=_cmd_hysteresis)
