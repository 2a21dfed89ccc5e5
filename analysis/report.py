"""`shimmy report`: the paper's numbers next to ours, as HTML, Markdown, PNG figures and JSON.

One function per section; each computes what it shows in this run (no number in a "model" column
comes from the paper) and records its numbers in results.json. A section whose machinery is not
available says so instead of failing the report.
"""
from __future__ import annotations

import html
import json
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from bikes._io import atomic_write_text


# The paper's published numbers (Tomiati, Colombo, Magnani 2018; analysis/data/tomiati2018_targets.json).
PAPER = {
    "H_wobble_m_s": 13.23, "H_weave_m_s": 14.21, "NS_wobble_m_s": 14.23, "NS_weave_m_s": 14.11,
    "LPC_weave_m_s": 13.13, "weave_hz_13_5": 0.91, "wobble_hz_14_1": 7.75, "weave_hz_14_1": 0.93,
    "wobble_hz_15": 7.77, "lateral_acceleration_g": (5.0, 10.0),
    "regime": {13.5: "weave", 14.1: "weave+wobble", 15.0: "wobble"},
    "phase_roll_vs_yaw_rate_deg": {13.5: 90.0, 15.0: 180.0},
}
FREQ_TOL = 0.03  # relative tolerance on frequencies (the calibration issue's aim: within 3 %)
MEIJAARD = {"weave_m_s": 4.29238253634111, "capsize_m_s": 6.02426201538837}
SPEEDS = (13.5, 14.1, 15.0)


@dataclass
class Section:
    title: str
    text: str = ""
    table: list[list[str]] = field(default_factory=list)  # first row: header
    figures: list[str] = field(default_factory=list)  # paths relative to the report folder


@dataclass
class Context:
    bike: object
    model: object
    out: Path
    quick: bool
    full: bool
    results: dict

    def figure(self, name: str) -> tuple[Path, str]:
        rel = f"figures/{name}.png"
        return self.out / rel, rel


def _fmt(x, digits: int = 4) -> str:
    if x is None:
        return "none"
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def _verdict(model, paper, tol) -> str:
    if isinstance(model, str):  # "not computed ..."
        return model.split(" (")[0]
    if model is None:
        return "model has none"
    return "agrees" if abs(model - paper) <= tol else f"differs by {model - paper:+.3g}"


# ---- sections ----------------------------------------------------------------------------------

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
    fig.savefig(path, dpi=100)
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
        f"{h.mode} {h.speed_m_s:.4f} m/s at {h.frequency_hz:.3f} Hz ({'stable' if h.stable_above else 'unstable'} above)"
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
                         *(_fmt(a.get(k), 3) for k in ("steer_deg", "beta_deg", "roll_rate_deg_s", "yaw_rate_deg_s")),
                         _fmt(a.get("lateral_acceleration_g"), 2), _fmt(reg.phase_roll_vs_yaw_rate_deg, 0)])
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
        rows.append([f"{r.acceleration_m_s2:g}", r.status, _fmt(r.onset_speed_m_s, 3),
                     _fmt(r.disappearance_speed_m_s, 3), _fmt(r.width_m_s, 3), f"{r.peak_g:.2f}"])
    text += f" Hysteresis study: {study.verdict}. {study.conclusion}"
    return Section("Downhill ride and hysteresis (paper Figure 9)", text, rows, figures)


def section_multibody(ctx: Context) -> Section:
    """The multibody model's own special speeds: Hopf points from identified eigenvalues, and the
    wobble onset of both models on the same slow ramp (`analysis.compare`)."""
    from analysis.compare import DEFAULT_RAMP, ONSET_THRESHOLD_DEG, compare_onset, multibody_hopf_speeds

    hopf = ctx.results.get("hopf", [])
    start = {mode: next((h["speed_m_s"] for h in hopf if h["mode"] == mode and h["stable_above"] == stable), None)
             for mode, stable in (("wobble", False), ("weave", True))}
    mb_hopf = multibody_hopf_speeds(ctx.bike, start)
    ctx.results["multibody_hopf"] = mb_hopf
    onset = compare_onset(ctx.bike, DEFAULT_RAMP, isolate=False, thresholds_deg=(ONSET_THRESHOLD_DEG,))
    speeds = {key: run["onsets"][0]["onset_speed_m_s"] for key, run in onset["runs"].items()}
    ctx.results["ramp_onset"] = {"ramp": onset["ramp"], "threshold_deg": ONSET_THRESHOLD_DEG,
                                 "band_hz": onset["band_hz"], "onset_speed_m_s": speeds, "runs": onset["runs"]}
    rows = [["quantity", "reduced ODE", "multibody", "multibody - reduced", "identification check"]]
    for mode, rec in mb_hopf.items():
        rows.append([f"{mode} Hopf speed [m/s]", _fmt(rec["reduced_speed_m_s"]), _fmt(rec["speed_m_s"]),
                     f"{rec['speed_m_s'] - rec['reduced_speed_m_s']:+.4f}",
                     f"same fit of the reduced runs: {rec['reduced_identified_speed_m_s']:.4f}"])
    r = ctx.results["ramp_onset"]["ramp"]
    red, mb = speeds.get("reduced"), speeds.get("multibody")
    rows.append(["wobble onset on the ramp [m/s]", _fmt(red), _fmt(mb),
                 "-" if red is None or mb is None else f"{mb - red:+.3f}", "-"])
    text = ("The multibody model has no Jacobian: its Hopf speeds come from weave and wobble eigenvalues "
            "identified from small-kick runs (a secant iteration on the real part; the same procedure on the "
            "reduced model's runs checks it against its exact Hopf speed). Ramp: "
            f"{r['start_m_s']:g} -> {r['end_m_s']:g} m/s at {r['rate_m_s2']:g} m/s^2 (+{r['hold_s']:g} s hold) "
            f"from the same kick; onset when the {onset['band_hz'][0]:g}-{onset['band_hz'][1]:g} Hz steer envelope "
            f"exceeds {ONSET_THRESHOLD_DEG:g} deg. The multibody's tyre normal loads (radial tyre springs) include "
            "the load transfer of the acceleration, which the constant-speed reduced model leaves out "
            "(docs/cross-check.md).")
    return Section("Multibody model: Hopf speeds and ramp onset", text, rows)


def section_crosscheck(ctx: Context) -> Section:
    """--full: the whole `shimmy compare` (small amplitude, limit cycles, ramp, isolation runs) with the
    measured reason of every difference."""
    from analysis.compare import compare_models

    cmp = compare_models(ctx.bike, SPEEDS)
    ctx.results["crosscheck"] = cmp.to_dict()
    rows = [["quantity", "v [m/s]", "reduced", "multibody", "difference", "tolerance", "verdict", "measured reason"]]
    for r in cmp.rows:
        diff, tol = r.difference_and_tolerance()
        rows.append([f"{r.quantity}" + (f" [{r.unit}]" if r.unit else ""), _fmt(r.speed_m_s, 1),
                     _fmt(r.reduced, 4), _fmt(r.multibody, 4), diff, tol, r.verdict, r.reason or ""])
    v = cmp.verdicts
    return Section("Cross-check of the two models (shimmy compare)",
                   f"{v['holds']} rows hold, {v['differs']} differ ({cmp.run_time_s:.0f} s). Isolation runs give "
                   "the reason of each difference: the multibody with the reduced model's static normal loads "
                   "(no load variation) or with rigid contact, every tyre saturation scaled by 0.3 and 0.1 (an "
                   "amplitude-dependent effect such as the geometric nonlinearity shrinks; the reduced model is "
                   "exactly self-similar), the reduced model given the multibody's ramp loads (load transfer of "
                   "the acceleration). docs/cross-check.md discusses them.", rows)


def section_comparison(ctx: Context) -> Section:
    """Every published number: paper vs reduced ODE vs multibody, with a verdict for each model."""
    r = ctx.results
    hopf = r.get("hopf", [])
    pts = r.get("special_points", {})
    sims = r.get("simulations", {})
    mb_hopf = r.get("multibody_hopf")
    onset = (r.get("ramp_onset") or {}).get("onset_speed_m_s")
    hyst_fit = (r.get("hysteresis") or {}).get("fit") or {}

    def hopf_speed(mode, stable):
        c = [h["speed_m_s"] for h in hopf if h["mode"] == mode and h["stable_above"] == stable]
        return c[0] if c else None

    def sim(kind, v, key):
        s = sims.get(f"{kind}_{v}")
        return None if s is None else s.get(key)

    def amp(kind, v, key):
        s = sims.get(f"{kind}_{v}")
        return None if s is None else s["amplitudes"].get(key)

    ran_simulation = any(k.startswith("multibody_") for k in sims)
    NO_CONTINUATION = "not computed (no continuation of the multibody model)"

    def mb_hopf_speed(mode):
        if mb_hopf is None:
            return "not computed"
        rec = mb_hopf.get(mode)
        return None if rec is None else rec["speed_m_s"]

    def nc(x, ran):
        """None from a model that was not run this time is 'not computed', not 'none'."""
        return "not computed" if x is None and not ran else x
    rows_spec = [
        ("Hopf wobble speed [m/s]", PAPER["H_wobble_m_s"], hopf_speed("wobble", False), mb_hopf_speed("wobble"), 0.05),
        ("Hopf weave speed [m/s]", PAPER["H_weave_m_s"], hopf_speed("weave", True), mb_hopf_speed("weave"), 0.05),
        ("NS wobble cycle [m/s]", PAPER["NS_wobble_m_s"], pts.get("NS_wobble"), NO_CONTINUATION, 0.1),
        ("NS weave cycle [m/s]", PAPER["NS_weave_m_s"], pts.get("NS_weave"), NO_CONTINUATION, 0.1),
        ("LPC weave cycle [m/s]", PAPER["LPC_weave_m_s"], pts.get("LPC_weave"), NO_CONTINUATION, 0.1),
        ("wobble onset on a 0.1 m/s^2 ramp from 13 m/s [m/s] (paper: near NS wobble on the road)",
         PAPER["NS_wobble_m_s"],
         None if onset is None else onset.get("reduced"), nc(None if onset is None else onset.get("multibody"),
                                                             onset is not None), 0.2),
        ("wobble onset, quasi-static limit of slow ramps (a -> 0) [m/s] (paper: near NS wobble)",
         PAPER["NS_wobble_m_s"], nc(hyst_fit.get("onset_limit_m_s"), not ctx.quick), "not computed (reduced only)",
         0.1),
        ("weave frequency at 13.5 m/s [Hz]", PAPER["weave_hz_13_5"], sim("reduced", 13.5, "weave_frequency_hz"),
         nc(sim("multibody", 13.5, "weave_frequency_hz"), ran_simulation), FREQ_TOL * PAPER["weave_hz_13_5"]),
        ("wobble frequency at 14.1 m/s [Hz]", PAPER["wobble_hz_14_1"], sim("reduced", 14.1, "wobble_frequency_hz"),
         nc(sim("multibody", 14.1, "wobble_frequency_hz"), ran_simulation), FREQ_TOL * PAPER["wobble_hz_14_1"]),
        ("weave frequency at 14.1 m/s [Hz]", PAPER["weave_hz_14_1"], sim("reduced", 14.1, "weave_frequency_hz"),
         nc(sim("multibody", 14.1, "weave_frequency_hz"), ran_simulation), FREQ_TOL * PAPER["weave_hz_14_1"]),
        ("wobble frequency at 15 m/s [Hz]", PAPER["wobble_hz_15"], sim("reduced", 15.0, "wobble_frequency_hz"),
         nc(sim("multibody", 15.0, "wobble_frequency_hz"), ran_simulation), FREQ_TOL * PAPER["wobble_hz_15"]),
        ("roll vs yaw rate phase at 13.5 m/s [deg]", 90.0, sim("reduced", 13.5, "phase_roll_vs_yaw_rate_deg"),
         nc(sim("multibody", 13.5, "phase_roll_vs_yaw_rate_deg"), ran_simulation), 20.0),
        ("roll vs yaw rate phase at 15 m/s, absolute [deg]", 180.0, _abs(sim("reduced", 15.0, "phase_roll_vs_yaw_rate_deg")),
         nc(_abs(sim("multibody", 15.0, "phase_roll_vs_yaw_rate_deg")), ran_simulation), 20.0),
        ("lateral acceleration at 15 m/s [g] (paper 5-10)", 7.5, amp("reduced", 15.0, "lateral_acceleration_g"),
         nc(amp("multibody", 15.0, "lateral_acceleration_g"), ran_simulation), 2.5),
    ]
    rows = [["quantity", "paper", "reduced ODE", "reduced - paper", "multibody", "multibody - paper", "tolerance",
             "verdict: reduced", "verdict: multibody"]]
    table = []
    for name, paper, red, multi, tol in rows_spec:
        rows.append([name, _fmt(paper, 2), _fmt(red, 4), _diff(red, paper), _fmt(multi, 4), _diff(multi, paper),
                     f"±{tol:g}", _verdict(red, paper, tol), _verdict(multi, paper, tol)])
        table.append({"quantity": name, "paper": paper, "reduced": red, "multibody": multi, "tolerance": tol,
                      "verdict": _verdict(red, paper, tol), "verdict_multibody": _verdict(multi, paper, tol)})
    for v in SPEEDS:
        paper = PAPER["regime"][v]
        red, multi = sim("reduced", v, "regime"), nc(sim("multibody", v, "regime"), ran_simulation)
        verdict_mb = multi if multi == "not computed" else "agrees" if multi == paper else "differs"
        rows.append([f"regime at {v} m/s", paper, str(red), "-", str(multi), "-", "same",
                     "agrees" if red == paper else "differs", verdict_mb])
        table.append({"quantity": f"regime at {v} m/s", "paper": paper, "reduced": red, "multibody": multi,
                      "verdict": "agrees" if red == paper else "differs", "verdict_multibody": verdict_mb})
    r["comparison"] = table
    n_ok = sum(1 for t in table if t["verdict"] == "agrees")
    n_mb = sum(1 for t in table if t["verdict_multibody"] == "agrees")
    n_mb_run = sum(1 for t in table if not str(t["verdict_multibody"]).startswith("not computed"))
    return Section("Cross-model comparison against the paper", f"{n_ok} of {len(table)} published numbers agree "
                   f"with the reduced ODE and {n_mb} of the {n_mb_run} computed with the multibody model agree "
                   "with it, within the stated tolerance. Numbers in the model columns are computed by this run; "
                   "'none' means the model has no such point, 'not computed' that this run did not compute it. "
                   "Where the two models differ from each other, the reasons measured by `shimmy compare` are in "
                   "docs/cross-check.md (geometric nonlinearity on the large weave cycles, load transfer on a ramp).", rows)


def _diff(model, paper) -> str:
    if not isinstance(model, (int, float)) or isinstance(model, bool) or not isinstance(paper, (int, float)):
        return "-"
    return f"{model - paper:+.3g}"


def _abs(x):
    return None if x is None else abs(x)


def _curve_span(curves, label_key, label, coordinate) -> tuple | None:
    vals = [np.asarray(c[coordinate], float) for c in curves if c.get(label_key) == label and len(c[coordinate])]
    if not vals:
        return None
    allv = np.concatenate(vals)
    return float(np.nanmin(allv)), float(np.nanmax(allv))


def section_two_parameter(ctx: Context) -> Section:
    """Paper Figure 10: Hopf, NS and LPC curves and the regions in (v, k_beta)."""
    from analysis.bifurcation import two_parameter_diagram

    d = two_parameter_diagram(ctx.model, (5.0, 25.0), (3500.0, 6000.0), progress_bar=False)
    path, rel = ctx.figure("bifurcation_2p")
    d.plot(path, title=f"{ctx.bike.name}: (v, k_beta) diagram (paper Figure 10)")
    data = d.to_dict()
    data.pop("regions", None)  # the raster is in the figure; keep results.json readable
    ctx.results["two_parameter"] = data
    rows = [["curve", "speed range [m/s]", "k_beta range [N m/rad]"]]
    for c in d.hopf_curves + d.cycle_curves:
        v, k = np.asarray(c["speed_m_s"], float), np.asarray(c["k_beta"], float)
        if v.size:
            rows.append([c["name"], f"{np.nanmin(v):.3f} - {np.nanmax(v):.3f}", f"{np.nanmin(k):.0f} - {np.nanmax(k):.0f}"])
    for hh in d.hh_points:
        rows.append(["HH (double Hopf)", f"{hh['speed_m_s']:.4f}", f"{hh['k_beta']:.1f}"])
    weave = _curve_span(d.hopf_curves, "label", "weave", "speed_m_s")
    wobble = _curve_span(d.hopf_curves, "label", "wobble", "speed_m_s")
    shape = []
    if weave:
        shape.append(f"the weave Hopf curve spans {weave[1] - weave[0]:.3f} m/s of speed over the k_beta window "
                     "(paper: nearly vertical)")
    if wobble:
        shape.append(f"the wobble Hopf curve spans {wobble[0]:.2f}-{wobble[1]:.2f} m/s (paper: strongly dependent "
                     "on k_beta)")
    shape.append(f"{len(d.hh_points)} double-Hopf point(s) (paper: one, where the two Hopf curves cross)")
    return Section("Two-parameter bifurcation diagram (paper Figure 10)",
                   "Curves continued in (v, k_beta) over 5-25 m/s and 3500-6000 N m/rad; regions numbered as in the "
                   "paper (docs/bifurcation.md). Shape: " + "; ".join(shape) + ".", rows, [rel])


def section_frequencies(ctx: Context) -> Section:
    """Paper Figures 11-12: weave and wobble frequencies over (v, k_beta)."""
    from analysis.sweep import frequency_map

    bike = ctx.bike.origin or ctx.bike.name
    res = frequency_map(bike, speeds_m_s=np.arange(10.0, 20.01, 1.0), k_betas_Nm_rad=np.arange(3500.0, 6000.01, 500.0),
                        source="both", progress=False)
    path, rel = ctx.figure("frequency_map")
    res.plot(path)
    data = res.to_dict()
    ctx.results["frequency_map"] = data
    rows = [["k_beta [N m/rad]", "linear weave [Hz] (10-20 m/s)", "linear wobble [Hz] (10-20 m/s)"]]
    for j, k in enumerate(res.k_betas_Nm_rad):
        we, wo = res.arrays["linear_weave_hz"][:, j], res.arrays["linear_wobble_hz"][:, j]
        rows.append([f"{k:.0f}", f"{np.nanmin(we):.3f} - {np.nanmax(we):.3f}", f"{np.nanmin(wo):.3f} - {np.nanmax(wo):.3f}"])
    return Section("Weave and wobble frequencies over (v, k_beta) (paper Figures 11-12)",
                   "From the eigenvalues of straight running and from 20 s time simulations (FFT of the last 40 %). "
                   "Paper: the weave frequency rises with speed and hardly depends on k_beta; the wobble frequency "
                   "rises with k_beta and depends weakly on speed.", rows, [rel])


def section_damping(ctx: Context) -> Section:
    """Paper Figures 13-14: the (v, k_beta) curves for several steering dampers, and the minimum damper."""
    from analysis.bifurcation import damping_diagram

    c0 = ctx.bike.steering.damper_Nms_rad
    d = damping_diagram(ctx.model, c_deltas=(0.0, 0.2, 0.4, 0.6), progress_bar=False)
    path, rel = ctx.figure("damping_curves")
    d.plot(path, title=f"{ctx.bike.name}: curves for several c_delta (paper Figure 13)")
    figures = [rel]
    data = d.to_dict()
    ctx.results["damping"] = data
    rows = [["k_beta [N m/rad]", "minimum c_delta [N m s/rad]", "at speed [m/s]", "status"]]
    if d.minimum is not None:
        mpath, mrel = ctx.figure("minimum_damping")
        d.minimum.plot(mpath, title=f"{ctx.bike.name}: damper that prevents wobble (paper Figure 14)")
        figures.append(mrel)
        for k, c, v, st in zip(d.minimum.k_betas, d.minimum.c_min, d.minimum.speed_m_s, d.minimum.status):
            rows.append([f"{k:.0f}", _fmt(float(c), 3), _fmt(float(v), 2), st])
    maxk = ", ".join(f"c_delta {c:g}: {_fmt(k, 0)}" for c, k in zip(d.c_deltas, d.max_k_wobble()))
    return Section("Steering damper (paper Figures 13-14)",
                   f"Additional steering damper c_delta on top of the bicycle's own ({c0:g} N m s/rad). Largest "
                   f"k_beta of the wobble Hopf curve: {maxk} N m/rad (paper: the wobble regions shrink strongly "
                   "while the weave curves barely move). Below the minimum-damping curve some speed in 5-25 m/s "
                   "has an unstable wobble.", rows, figures)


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


# (key, builder, modes it runs in): "quick" leaves out the multibody runs, "full" adds Figures 10-14.
ALL, NOT_QUICK, FULL = ("quick", "default", "full"), ("default", "full"), ("full",)
SECTIONS = (("bicycle", section_bicycle, ALL), ("tyres", section_tyres, ALL), ("stability", section_stability, ALL),
            ("bifurcation", section_bifurcation, ALL), ("two_parameter", section_two_parameter, FULL),
            ("frequencies", section_frequencies, FULL), ("damping", section_damping, FULL),
            ("simulations", section_simulations, ALL), ("ride", section_ride, ALL),
            ("multibody", section_multibody, NOT_QUICK), ("crosscheck", section_crosscheck, FULL),
            ("comparison", section_comparison, ALL),
            ("whipple", section_whipple, ALL))


def build_report(bike, out_dir, quick: bool = False, full: bool = False) -> Path:
    """Write the report of `bike` (a `bikes.Bike`, or a shipped name / TOML path) into `out_dir`;
    returns the path of its index.html."""
    from bikes import Bike, load_bike
    from bikes.reduced import ReducedBicycle

    started = time.time()
    out = Path(out_dir)
    bike = bike if isinstance(bike, Bike) else load_bike(bike)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    ctx = Context(bike=bike, model=ReducedBicycle(bike), out=out, quick=quick, full=full,
                  results={"version": _version(), "bike": bike.to_dict(), "paper": _jsonable(PAPER),
                           "mode": "quick" if quick else "full" if full else "default", "section_times_s": {}})
    sections: list[Section] = []
    mode = ctx.results["mode"]
    bar = tqdm([s for s in SECTIONS if mode in s[2]], desc="shimmy report", unit="section")
    for key, make, _ in bar:
        bar.set_postfix_str(key)
        t0 = time.time()
        try:
            sections.append(make(ctx))
        except Exception as exc:  # one failing section must not lose the others; the page says what failed
            sections.append(Section(f"{key} (failed)", f"{type(exc).__name__}: {exc}"))
            ctx.results.setdefault("errors", {})[key] = traceback.format_exc()
        ctx.results["section_times_s"][key] = time.time() - t0
    ctx.results["run_time_s"] = time.time() - started
    _write(out, bike.name, sections, ctx.results)
    return out / "index.html"


def _jsonable(d):
    return json.loads(json.dumps(d, default=str))


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("shimmy")
    except Exception:  # not installed (running from a checkout)
        return "unknown"


def _write(out: Path, bike_name: str, sections: list[Section], results: dict) -> None:
    md = [f"# shimmy report: {bike_name}", ""]
    body = [f"<h1>shimmy report: {html.escape(bike_name)}</h1>"]
    for s in sections:
        md += [f"## {s.title}", "", s.text, ""]
        body += [f"<h2>{html.escape(s.title)}</h2>", f"<p>{html.escape(s.text)}</p>"]
        if s.table:
            md.append("| " + " | ".join(_md_cell(c) for c in s.table[0]) + " |")
            md.append("|" + "---|" * len(s.table[0]))
            md += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in s.table[1:]]
            md.append("")
            body.append("<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in s.table[0]) + "</tr>")
            body += ["<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in s.table[1:]]
            body.append("</table>")
        for f in s.figures:
            md += [f"![{s.title}]({f})", ""]
            body.append(f'<img src="{html.escape(f)}" alt="{html.escape(s.title)}">')
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
             "td,th{border:1px solid #999;padding:2px 6px;font-size:90%}img{max-width:100%}")
    # After loading, the page records how many of its figures decoded (checked by a headless-browser test).
    script = ("<script>window.addEventListener('load',function(){var i=document.images,n=0;"
              "for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0)n++;}"
              "document.body.setAttribute('data-images-loaded',n+'/'+i.length);});</script>")
    page = f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>shimmy report</title><style>{style}</style>" \
           f"{script}</head><body>{''.join(body)}</body></html>"
    atomic_write_text(out / "index.html", page)
    atomic_write_text(out / "report.md", "\n".join(md))
    atomic_write_text(out / "results.json", json.dumps(results, indent=1, default=_json_default))


def _md_cell(text: str) -> str:
    """A Markdown table cell: a literal '|' (e.g. |roll| in a reason) must not split the cell."""
    return str(text).replace("|", "\\|")


def _json_default(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.bool_):
        return bool(x)
    return str(x)
