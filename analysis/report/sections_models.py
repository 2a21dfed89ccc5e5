"""The sections of the default and --full reports: the multibody model's Hopf speeds and ramp onset,
the whole cross-check, and paper Figures 10-14 (two-parameter diagram, frequency maps, damper)."""
from __future__ import annotations

import numpy as np

from analysis.report.context import SPEEDS, Context, Section, fmt


def section_multibody(ctx: Context) -> Section:
    """The multibody model's own special speeds: Hopf points from identified eigenvalues, and the
    wobble onset of both models on the same slow ramp (`analysis.compare`)."""
    from analysis.compare import DEFAULT_RAMP, ONSET_THRESHOLD_DEG, compare_onset, multibody_hopf_speeds

    jobs = ctx.scratch.get("multibody_jobs")
    if jobs is not None and jobs.models is not None:
        ctx.say("waiting for the multibody Hopf speeds and ramp onset (second process)")
        done = jobs.models.result()
        mb_hopf, onset = done["hopf"], done["onset"]
    else:
        hopf = ctx.results.get("hopf", [])
        start = {mode: next((h["speed_m_s"] for h in hopf if h["mode"] == mode and h["stable_above"] == stable), None)
                 for mode, stable in (("wobble", False), ("weave", True))}
        ctx.say("multibody Hopf speeds from identified eigenvalues")
        mb_hopf = multibody_hopf_speeds(ctx.bike, start, progress=ctx.say)
        ctx.say("wobble onset on a slow ramp, both models")
        onset = compare_onset(ctx.bike, DEFAULT_RAMP, isolate=False, thresholds_deg=(ONSET_THRESHOLD_DEG,),
                              progress=ctx.say)
    ctx.results["multibody_hopf"] = mb_hopf
    speeds = {key: run["onsets"][0]["onset_speed_m_s"] for key, run in onset["runs"].items()}
    ctx.results["ramp_onset"] = {"ramp": onset["ramp"], "threshold_deg": ONSET_THRESHOLD_DEG,
                                 "band_hz": onset["band_hz"], "onset_speed_m_s": speeds, "runs": onset["runs"]}
    rows = [["quantity", "reduced ODE", "multibody", "multibody - reduced", "identification check"]]
    for mode, rec in mb_hopf.items():
        rows.append([f"{mode} Hopf speed [m/s]", fmt(rec["reduced_speed_m_s"]), fmt(rec["speed_m_s"]),
                     f"{rec['speed_m_s'] - rec['reduced_speed_m_s']:+.4f}",
                     f"same fit of the reduced runs: {rec['reduced_identified_speed_m_s']:.4f}"])
    r = ctx.results["ramp_onset"]["ramp"]
    red, mb = speeds.get("reduced"), speeds.get("multibody")
    rows.append(["wobble onset on the ramp [m/s]", fmt(red), fmt(mb),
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

    cmp = compare_models(ctx.bike, SPEEDS, progress=ctx.say)
    ctx.results["crosscheck"] = cmp.to_dict()
    rows = [["quantity", "v [m/s]", "reduced", "multibody", "difference", "tolerance", "verdict", "measured reason"]]
    for r in cmp.rows:
        diff, tol = r.difference_and_tolerance()
        rows.append([f"{r.quantity}" + (f" [{r.unit}]" if r.unit else ""), fmt(r.speed_m_s, 1),
                     fmt(r.reduced, 4), fmt(r.multibody, 4), diff, tol, r.verdict, r.reason or ""])
    v = cmp.verdicts
    return Section("Cross-check of the two models (shimmy compare)",
                   f"{v['holds']} rows hold, {v['differs']} differ ({cmp.run_time_s:.0f} s). Isolation runs give "
                   "the reason of each difference: the multibody with the reduced model's static normal loads "
                   "(no load variation) or with rigid contact, every tyre saturation scaled by 0.3 and 0.1 (an "
                   "amplitude-dependent effect such as the geometric nonlinearity shrinks; the reduced model is "
                   "exactly self-similar), the reduced model given the multibody's ramp loads (load transfer of "
                   "the acceleration). docs/cross-check.md discusses them.", rows)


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
            rows.append([c["name"], f"{np.nanmin(v):.3f} - {np.nanmax(v):.3f}",
                         f"{np.nanmin(k):.0f} - {np.nanmax(k):.0f}"])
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
        rows.append([f"{k:.0f}", f"{np.nanmin(we):.3f} - {np.nanmax(we):.3f}",
                     f"{np.nanmin(wo):.3f} - {np.nanmax(wo):.3f}"])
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
            rows.append([f"{k:.0f}", fmt(float(c), 3), fmt(float(v), 2), st])
    maxk = ", ".join(f"c_delta {c:g}: {fmt(k, 0)}" for c, k in zip(d.c_deltas, d.max_k_wobble()))
    return Section("Steering damper (paper Figures 13-14)",
                   f"Additional steering damper c_delta on top of the bicycle's own ({c0:g} N m s/rad). Largest "
                   f"k_beta of the wobble Hopf curve: {maxk} N m/rad (paper: the wobble regions shrink strongly "
                   "while the weave curves barely move). Below the minimum-damping curve some speed in 5-25 m/s "
                   "has an unstable wobble.", rows, figures)
