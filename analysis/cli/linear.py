"""`shimmy eig` and `shimmy hopf`: straight running, linearised."""
from __future__ import annotations

import numpy as np

from analysis.cli.errors import UsageError
from analysis.cli.options import add_command, bike_from_args, bike_parent
from analysis.cli.ranges import parse_range
from analysis.json_data import dumps


def eigen_table(bike, speeds: np.ndarray, rigid: bool) -> dict:
    """Eigenvalues (sorted), mode labels and, for the rigid Whipple limit, the critical speeds."""
    from analysis.stability import REDUCED_ANGLES, WHIPPLE_ANGLES, modes, whipple_critical_speeds
    from bikes.linear import LinearMechanics, whipple_reduction
    from bikes.reduced import ReducedBicycle

    if rigid:
        wm = whipple_reduction(LinearMechanics.of(bike))
        eig = [np.sort_complex(wm.eigenvalues(v)) for v in speeds]
        crit = whipple_critical_speeds(wm, np.linspace(0.0, max(10.0, speeds.max()), 401))
        labels = [[m.label for m in modes(wm.state_matrix(v), WHIPPLE_ANGLES)] for v in speeds]
    else:
        model = ReducedBicycle(bike)
        eig = [np.sort_complex(model.eigenvalues(v)) for v in speeds]
        crit = {}
        labels = [[m.label for m in modes(model.straight_running_jacobian(v), REDUCED_ANGLES)] for v in speeds]
    return {"eigenvalues": eig, "critical_speeds_m_s": crit, "labels": labels}


def cmd_eig(args) -> int:
    bike = bike_from_args(args)
    speeds = np.array(parse_range(args.speeds, "--speeds", quantity="speed_or_rest_m_s"))
    if not args.rigid and speeds.min() <= 0:
        raise UsageError("--speeds", f"got {speeds.min():g} m/s",
                         "the tyre model needs speeds > 0 m/s (slip is undefined at rest)")
    table = eigen_table(bike, speeds, args.rigid)
    eig, crit = table["eigenvalues"], table["critical_speeds_m_s"]
    if args.json:
        print(dumps({"speeds_m_s": speeds, "eigenvalues": eig, "critical_speeds_m_s": crit}))
        return 0
    print(f"bike {bike.name!r} ({'rigid Whipple limit' if args.rigid else '12-state tyre model'})")
    for v, e, lab in zip(speeds, eig, table["labels"]):
        shown = ", ".join(f"{z.real:+.4f}{z.imag:+.4f}j" for z in e if z.imag >= -1e-12)
        print(f"  v = {v:6.2f} m/s: {shown}   [{', '.join(lab)}]")
    for k, v in crit.items():
        print(f"  {k} speed: {v:.6f} m/s")
    return 0


def cmd_hopf(args) -> int:
    from analysis.stability import REDUCED_ANGLES, hopf_points
    from bikes.reduced import ReducedBicycle

    speeds = np.array(parse_range(args.speeds, "--speeds", default_step=0.25, quantity="speed_m_s"))
    model = ReducedBicycle(bike_from_args(args))
    points = hopf_points(model.straight_running_jacobian, speeds, REDUCED_ANGLES)
    if args.json:
        print(dumps({"hopf": points}))
        return 0
    print(f"Hopf points of straight running, bike {model.bike.name!r}, k_beta = {model.k_beta_Nm_rad:g} N m/rad, "
          f"c_delta = {model.c_delta_Nms_rad:g} N m s/rad:")
    for p in points:
        side = "stable" if p.stable_above else "unstable"
        print(f"  {p.mode:7s} {p.speed_m_s:10.6f} m/s  {p.frequency_hz:6.3f} Hz  ({side} above)")
    if not points:
        print("  none in the speed range")
    return 0


def add_cli(subparsers) -> None:
    p = add_command(subparsers, "eig", "eigenvalues of straight running", parents=[bike_parent()])
    p.add_argument("--rigid", action="store_true", help="rigid frame, ideal rolling (Whipple limit)")
    p.add_argument("--speeds", default="0:10:1", help="START:STOP:STEP or a,b,c in m/s")
    p.add_argument("--json", action="store_true", help="print the eigenvalues as JSON on stdout")
    p.set_defaults(func=cmd_eig)

    p = add_command(subparsers, "hopf", "Hopf points of straight running in speed", parents=[bike_parent()])
    p.add_argument("--speeds", default="1:30:0.25", help="search range START:STOP[:STEP] in m/s")
    p.add_argument("--json", action="store_true", help="print the Hopf points as JSON on stdout")
    p.set_defaults(func=cmd_hopf)
