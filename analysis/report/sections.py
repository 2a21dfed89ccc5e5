"""The sections every report has (also in --quick): the bicycle, tyres, straight-running stability,
the one-parameter diagram, the time simulations, the downhill ride and hysteresis, the Whipple check."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from analysis.plots import save_png
from analysis.report.context import MEIJAARD, PAPER, SPEEDS, Context, Section, fmt



def section_bicycle(ctx: Context) -> Section:
    from bikes.parameters import _OPTIONAL_SECTIONS, _SECTIONS, _TYRE_COEFFICIENTS, _TYRE_FIELDS

    bike = ctx.bike
    rows = [["parameter", "value (SI)", "source"]]
    for path, source in sorted(bike.sources.items()):
        section, key = path.split(".", 1)
        if section == "tyres":
            value = (bike.tyres.coefficients.get(_TYRE_COEFFICIENTS[key][0]) if key in _TYRE_COEFFICIENTS
                     else getattr(bike.tyres, next(f.attr for f in _TYRE_FIELDS if f.key == key)))
        else:
            spec = next(f for f in {**_SECTIONS, **_OPTIONAL_SECTIONS}[section][1] if f.key == key)
            value = getattr(getattr(bike, section), spec.attr)
        rows.append([path, f"{value:.6g}" if isinstance(value, float) else str(value), source])
    text = (f"{bike.name}: {bike.description}. Axes of Meijaard 2007 (x forward, y right, z down); SI units, "
            "angles in rad. Sources say which numbers are measured, assumed or calibrated.")
    record = Path(bike.origin).with_suffix(".calibration.json") if bike.origin else None
    if record is not None and record.exists():
        cal = json.loads(record.read_text())
        ctx.results["calibration"] = cal
        text += (f" Calibrated ({record.name}): {len(cal['free_parameters'])} parameters fitted to "
                 f"{sorted(cal['targets'])}; on a bound: {cal['on_bound'] or 'none'}.")
    return Section("The bicycle", text, rows)


def section_tyres(ctx: Context) -> Section:
    from tyres.plot import plot_characteristics

    tyre = ctx.bike.tyres.make()
    fig, _ = plot_characteristics({"linear (Table 1)": tyre.linearised(), f"{ctx.bike.tyres.model}": tyre})
    path, rel = ctx.figure("tyres")
    save_png(fig, path, dpi=100)
    return Section("Tyre characteristics (paper Figure 4)", "Normalised lateral force and aligning torque, "
                   "linear (Table 1) against the nonlinear characteristic in use.", figures=[rel])


def section_stability(ctx: Context) -> Section:
    from analysis.plots import plot_eigenvalues
    from analysis.stability import REDUCED_ANGLES, hopf_points

    speeds = np.linspace(1.0, 30.0, 59 if ctx.quick else 117)
    eig = [ctx.model.eigenvalues(v) for v in speeds]
    path, rel = ctx.figure("eigenvalues")
    plot_eigenvalues(speeds, eig, path, title=f"{ctx.bike.name}: straight running (reduced ODE)")
    hopf = hopf_points(ctx.model.straight_running_jacobian, speeds, REDUCED_ANGLES)
    ctx.results["hopf"] = [h.to_dict() for h in hopf]
    text = "Hopf points of the straight-running equilibrium (reduced ODE): " + "; ".join(
        f"{h.mode} {h.speed_m_s:.4f} m/s at {h.frequency_hz:.3f} Hz "
        f"({'stable' if h.stable_above else 'unstable'} above)"
        for h in hopf) + "."
    unstable = all(ctx.model.eigenvalues(v).real.max() > 0 for v in np.arange(5.0, 25.01, 0.5))
    ctx.results["straight_running_unstable_5_25"] = unstable
    text += (" Straight running is unstable over the whole range 5-25 m/s, as in the paper." if unstable else
             " Unlike the paper, straight running is stable somewhere in 5-25 m/s.")
    return Section("Straight-running stability", text, figures=[rel])


def section_bifurcation(ctx: Context) -> Section:
    """Continuation of the cycles born at the Hopf points (paper Figure 8)."""
    try:
        from analysis.bifurcation import one_parameter_diagram
    except ImportError:
        one_parameter_diagram = None
    if one_parameter_diagram is not None:
        diagram = one_parameter_diagram(ctx.model, speeds=(5.0, 25.0))
        path, rel = ctx.figure("bifurcation_1p")
        diagram.plot(path)
        data = diagram.to_dict()
        ctx.results["bifurcation"] = data
        points = {f"{p['type']}_{p['branch']}": p["speed_m_s"] for p in data.get("points", [])}
        figures = [rel]
    else:
        from analysis.calibration import nonlinear_points

        nl = nonlinear_points(ctx.bike)
        points = {"NS_wobble": nl["NS_wobble_m_s"], "NS_weave": nl["NS_weave_m_s"], "LPC_weave": nl["LPC_weave_m_s"]}
        ctx.results["bifurcation"] = {"points": points}
        figures = []
    ctx.results["special_points"] = points
    return Section("One-parameter bifurcation diagram (paper Figure 8)",
                   "Cycles continued by orthogonal collocation from the wobble and weave Hopf points; Floquet "
                   "multipliers give their stability; NS = Neimark-Sacker, LPC = fold of cycles.", figures=figures)


def _simulate(model, v: float, duration_s: float):
    from analysis.regimes import classify

    res = model.simulate(v, duration_s)
    return res, classify(res)


# The reduced ODE runs until it has settled, in every mode (~1 s a run): at 14.1 m/s, just below its NS_weave,
# the kick's wobble decays for ~400 s onto the weave cycle (wobble-band steer envelope 0.98 deg at 100 s, 1e-4
# deg from 500 s on), so a 60 s run still shows it and would be classified weave + wobble (docs/calibration.md)
REDUCED_SETTLE_S = 500.0


def section_simulations(ctx: Context) -> Section:
    from analysis.plots import plot_simulation

    from analysis.compare import cycle_duration_s

    # the multibody runs as long as the cross-check's (120 s; 480 s at 14.1 m/s, where the kick's wobble
    # decays slowly onto the weave cycle: a 60 s run still showed it and read as weave + wobble)
    duration = {v: 10.0 if ctx.quick else cycle_duration_s(v) for v in SPEEDS}
    models = [("reduced", ctx.model)]
    if not ctx.quick:
        try:
            from bikes.multibody import MultibodyBicycle

            models.append(("multibody", MultibodyBicycle(ctx.bike, contact="tyre")))
        except ImportError:
            pass
    rows = [["speed [m/s]", "model", "regime (paper)", "frequencies [Hz]", "steer [deg]", "beta [deg]",
             "roll rate [deg/s]", "yaw rate [deg/s]", "lat. acc. [g]", "roll vs yaw phase [deg]"]]
    figs, sims, notes = [], {}, []
    for v in SPEEDS:
        for kind, model in models:
            run_s = REDUCED_SETTLE_S if kind == "reduced" else duration[v]
            res, reg = _simulate(model, v, run_s)
            path, rel = ctx.figure(f"simulation_{kind}_{v:.1f}")
            plot_simulation(res, path, title=f"{kind}, v = {v} m/s: {reg.regime}")
            figs.append(rel)
            a = reg.amplitudes
            rows.append([f"{v}", kind, f"{reg.regime} ({PAPER['regime'][v]})",
                         ", ".join(f"{f:.3f}" for f in reg.frequencies_hz) or "-",
                         *(fmt(a.get(k), 3) for k in ("steer_deg", "beta_deg", "roll_rate_deg_s", "yaw_rate_deg_s")),
                         fmt(a.get("lateral_acceleration_g"), 2), fmt(reg.phase_roll_vs_yaw_rate_deg, 0)])
            sims[f"{kind}_{v}"] = {"status": res.status, "message": res.message, "regime": reg.regime,
                                   "frequencies_hz": list(reg.frequencies_hz), "amplitudes": reg.amplitudes,
                                   "phase_roll_vs_yaw_rate_deg": reg.phase_roll_vs_yaw_rate_deg,
                                   "weave_frequency_hz": reg.weave_frequency_hz,
                                   "wobble_frequency_hz": reg.wobble_frequency_hz,
                                   "duration_s": run_s, "regime_message": reg.message}
            if reg.message:
                notes.append(f"{kind} at {v} m/s after {run_s:g} s: {reg.message}.")
    ctx.results["simulations"] = sims
    ns_weave = (ctx.results.get("special_points") or {}).get("NS_weave")
    at_14_1 = sims.get("reduced_14.1", {})
    if at_14_1.get("regime") == "weave" and ns_weave is not None and ns_weave > 14.1:
        notes.append(f"At 14.1 m/s the reduced ODE settles on the weave cycle alone, not on the paper's torus: 14.1 "
                     f"lies below its NS of the weave cycle, {ns_weave:.3f} m/s, where the torus is born (the paper's "
                     f"own NS_weave, {PAPER['NS_weave_m_s']:g} m/s, is also above 14.1).")
    sensor = ctx.model.sensor_description()
    lengths = (f"{REDUCED_SETTLE_S:g} s (reduced ODE, long enough to settle)"
               + (", " + " / ".join(f"{duration[v]:g}" for v in SPEEDS) + " s (multibody, as in shimmy compare)"
                  if len(models) > 1 else ""))
    return Section("Time simulations (paper Figures 5-7)", f"{lengths} from a small roll- and steer-rate kick; "
                   f"amplitudes over the last 40 %. Sensor: {sensor}." + "".join(" " + n for n in notes), rows, figs)


def section_ride(ctx: Context) -> Section:
    from analysis.rides import default_sweep_scenario, hysteresis_study, plot_hysteresis, plot_ride, run_scenario

    ride = run_scenario("downhill")
    path, rel = ctx.figure("descent")
    plot_ride(ride, path, title="downhill descent (reduced ODE)")
    ctx.results["descent"] = ride.to_dict()
    text = ride.summary().replace("\n", "; ")
    figures, rows = [rel], []
    # The bicycle of this report (with any --set / --k-beta), as a file the study can load.
    bike_file = ctx.out / "bike.toml"
    ctx.bike.save(bike_file)
    scenario = default_sweep_scenario(ctx.bike.name)  # the bike's shipped sweep: ramps between its attractors
    if scenario is not None:
        # quick: two slow ramps, no constant-speed bistability check; otherwise the sweep as shipped
        quick = dict(accelerations_m_s2=[0.002, 0.005], quasi_static_duration_s=0.0) if ctx.quick else {}
        study = hysteresis_study(scenario, bike=str(bike_file), progress=False,
                                 overrides={"k_beta_Nm_rad": ctx.bike.frame_twist.stiffness_Nm_rad}, **quick)
    else:
        study = hysteresis_study(bike=str(bike_file), progress=False,
                                 accelerations_m_s2=[0.1, 0.5] if ctx.quick else [0.05, 0.1, 0.2, 0.5, 1.0])
    ctx.results["hysteresis"] = study.to_dict()
    hpath, hrel = ctx.figure("hysteresis")
    plot_hysteresis(study, hpath, title=f"{ctx.bike.name}: wobble onset vs acceleration")
    figures.append(hrel)
    rows = [["a [m/s^2]", "status", "onset [m/s]", "disappears [m/s]", "width [m/s]", "peak [g]"]]
    for r in study.runs:
        rows.append([f"{r.acceleration_m_s2:g}", r.status, fmt(r.onset_speed_m_s, 3),
                     fmt(r.disappearance_speed_m_s, 3), fmt(r.width_m_s, 3), f"{r.peak_g:.2f}"])
    text += f" Hysteresis study: {study.verdict}. {study.conclusion}"
    return Section("Downhill ride and hysteresis (paper Figure 9)", text, rows, figures)


def section_whipple(ctx: Context) -> Section:
    from analysis.stability import whipple_critical_speeds
    from bikes import load_bike
    from bikes.linear import LinearMechanics, whipple_reduction

    wm = whipple_reduction(LinearMechanics.of(load_bike("benchmark")))
    crit = whipple_critical_speeds(wm)
    ctx.results["whipple"] = crit
    rows = [["speed", "Meijaard 2007 [m/s]", "derived (reduced) [m/s]", "difference"]]
    for k in ("weave", "capsize"):
        rows.append([k, f"{MEIJAARD[k + '_m_s']:.10f}", f"{crit[k]:.10f}", f"{crit[k] - MEIJAARD[k + '_m_s']:.2e}"])
    return Section("Whipple benchmark (rigid limit)", "The derived mechanics of the `benchmark` bicycle with a rigid "
                   "frame and ideal rolling, against Meijaard et al. (2007).", rows)
