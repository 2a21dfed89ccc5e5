"""Figure by figure (paper Figures 4-14): what the paper shows, with its numbers; what this run shows,
the same quantity in the same units; a verdict (reproduced, partly, not) with its reason; and the
tests that check it. Figures 10-14 are computed only with --full; without it their row says so and
gives the verdict of the tests that check them."""
from __future__ import annotations

from analysis.report.context import FREQ_TOL, PAPER, Context, Section, fmt, words

CAL = "tests/analysis/test_calibration.py::"
RIDES = "tests/analysis/test_rides.py::"
HEADER = ["paper figure", "the paper shows", "this run shows", "verdict", "reason", "checked by"]


def _sim(results, kind, v):
    return (results.get("simulations") or {}).get(f"{kind}_{v}")


def _cycle(results, v, freq_key) -> str:
    parts = []
    for kind in ("reduced", "multibody"):
        s = _sim(results, kind, v)
        if s is None:
            continue
        f = [f"{x:.3f}" for x in s.get("frequencies_hz") or []]
        phase = s.get("phase_roll_vs_yaw_rate_deg")
        parts.append(f"{kind}: {s['regime']}, {' + '.join(f) or 'no'} Hz"
                     + ("" if phase is None else f", roll vs yaw rate {phase:.0f} deg"))
    return "; ".join(parts) or "not computed"


def _simulation_verdict(results, v, freq_key, paper_hz, phase_deg) -> tuple[str, str]:
    s = _sim(results, "reduced", v)
    if s is None:
        return "not computed", "-"
    if s["regime"] != PAPER["regime"][v]:
        return "not", f"the reduced ODE settles on {s['regime']}, the paper shows {PAPER['regime'][v]}"
    misses = []
    f = s.get(freq_key)
    if f is None or abs(f - paper_hz) > FREQ_TOL * paper_hz:
        off = "-" if f is None else f"{100 * (f / paper_hz - 1):+.1f} %"
        misses.append(f"frequency {fmt(f, 3)} Hz against {paper_hz:g} ({off})")
    phase = s.get("phase_roll_vs_yaw_rate_deg")
    if phase_deg is not None and (phase is None or abs(abs(phase) - phase_deg) > 20.0):
        misses.append(f"roll vs yaw-rate phase {fmt(phase, 0)} deg against {phase_deg:g}")
    if misses:
        return "partly", "regime as in the paper; " + "; ".join(misses)
    return "reproduced", "regime, frequency and phase within tolerance"


def _fig5(r):
    v, f = _simulation_verdict(r, 13.5, "weave_frequency_hz", PAPER["weave_hz_13_5"], 90.0)
    return _cycle(r, 13.5, "weave_frequency_hz"), v, f


def _fig6(r):
    v, why = _simulation_verdict(r, 14.1, "wobble_frequency_hz", PAPER["wobble_hz_14_1"], None)
    ns = (r.get("special_points") or {}).get("NS_weave")
    if v == "not" and ns is not None:
        why += f": 14.1 m/s lies below this model's NS of the weave cycle, {ns:.3f} m/s, where the torus is born"
    return _cycle(r, 14.1, "wobble_frequency_hz"), v, why


def _fig7(r):
    v, why = _simulation_verdict(r, 15.0, "wobble_frequency_hz", PAPER["wobble_hz_15"], 180.0)
    s = _sim(r, "reduced", 15.0)
    lat = None if s is None else s["amplitudes"].get("lateral_acceleration_g")
    head = None if s is None else s["amplitudes"].get("head_tube_lateral_acceleration_g")
    if lat is not None:
        why += (f"; lateral acceleration {lat:.2f} g at the rear-frame IMU"
                + ("" if head is None else f", {head:.2f} g at the head tube (twist body)")
                + " (paper 5-10 g at the head tube)")
    return _cycle(r, 15.0, "wobble_frequency_hz"), v, why


def _fig8(r):
    p = r.get("special_points") or {}
    h = {x["mode"]: x["speed_m_s"] for x in r.get("hopf", [])}
    shown = (f"H wobble {fmt(h.get('wobble'), 3)}, H weave {fmt(h.get('weave'), 3)}, NS wobble "
             f"{fmt(p.get('NS_wobble'), 3)}, NS weave {fmt(p.get('NS_weave'), 3)}, "
             f"LPC weave {fmt(p.get('LPC_weave'), 3)} m/s")
    got = [h.get("wobble"), h.get("weave"), p.get("NS_wobble"), p.get("NS_weave"), p.get("LPC_weave")]
    paper = [PAPER[k] for k in ("H_wobble_m_s", "H_weave_m_s", "NS_wobble_m_s", "NS_weave_m_s", "LPC_weave_m_s")]
    ok = all(g is not None and abs(g - q) <= 0.05 for g, q in zip(got, paper))
    fitted = bool((r.get("calibration") or {}).get("targets"))
    return (shown, "reproduced" if ok else "partly",
            ("all five within 0.05 m/s, but FITTED: the calibration's targets, agreement by construction" if fitted
             else "all five within 0.05 m/s") if ok else "a special speed misses the paper by more than 0.05 m/s")


def _fig9(r):
    d = (r.get("descent") or {}).get("onset") or {}
    h = (r.get("hysteresis") or {}).get("fit") or {}
    eps = d.get("episodes") or []
    shown = "; ".join(f"descent: wobble from {e['speed_start_m_s']:.2f} m/s (accelerating) to "
                      f"{fmt(e.get('speed_end_m_s'), 2)} m/s (braking), peak {e['peak_g']:.2f} g" for e in eps[:1])
    if h.get("onset_limit_m_s") is not None:
        shown += (f"; slow ramps: onset -> {h['onset_limit_m_s']:.3f} m/s, loop width -> "
                  f"{fmt(h.get('width_limit_m_s'), 3)} m/s as a -> 0")
    peak = max((e["peak_g"] for e in eps), default=None)
    return (shown or "not computed", "partly",
            "the wobble appears while accelerating above v_NSwo and stops below it while slowing, as on the road; "
            f"its lateral acceleration peaks at {fmt(peak, 2)} g, not 5-10 g")


def _full_only(key, shown, verdict, reason):
    def row(r):
        if key not in r:
            return "computed with --full only", verdict, reason + " (the tests' result; not computed in this run)"
        return shown(r[key]), verdict, reason
    return row


def _two_parameter(d):
    return (f"{len(d.get('hopf_curves', []))} Hopf and {len(d.get('cycle_curves', []))} cycle curves over 5-25 m/s and "
            f"3500-6000 N m/rad, {len(d.get('hh_points', []))} double-Hopf point(s)")


def _frequency_map(d):
    return "linear and FFT weave and wobble frequencies on a 10-20 m/s x 3500-6000 N m/rad grid"


def _damping(d):
    mins = [m["c_delta_Nms_rad"] for m in (d.get("minimum_damping") or {}).get("minimum_c_delta", [])]
    return (f"curves for c_delta = {words(f'{c:g}' for c in d.get('c_deltas_Nms_rad', []))} N m s/rad; minimum "
            f"damper {fmt(min(mins, default=None), 3)}-{fmt(max(mins, default=None), 3)} N m s/rad over k_beta")


FIGURES = (
    ("4", "tyre characteristics: Fy/Fz and Mz/Fz against slip and camber, linear (Table 1) and saturating "
          "(Table 2: A1 = 0.7, A2 = 0.62, A3 = 0.04 m, A4 = -0.009 m)",
     lambda r: ("the same curves from the same equations (6-12) and coefficients", "reproduced",
                "the paper's equations with its Table 1 and 2 coefficients"),
     ("tests/tyres/test_tyre_tables.py::test_tables_are_the_paper_values",
      "tests/tyres/test_tyre_plot.py::test_figure4_layout_and_data")),
    ("5", f"13.5 m/s: stable weave cycle, {PAPER['weave_hz_13_5']:g} Hz, roll rate leads yaw rate by 90 deg", _fig5,
     (CAL + "test_regimes_at_the_paper_speeds", CAL + "test_weave_at_13_5_has_roll_rate_leading_and_larger",
      CAL + "test_weave_cycle_frequency_at_13_5 (strict xfail)")),
    ("6", f"14.1 m/s: torus, weave {PAPER['weave_hz_14_1']:g} Hz + wobble {PAPER['wobble_hz_14_1']:g} Hz", _fig6,
     (CAL + "test_regimes_at_the_paper_speeds (14.1: strict xfail)", CAL + "test_14_1_settles_on_the_weave_cycle",
      CAL + "test_torus_inside_the_neimark_sacker_window")),
    ("7", f"15 m/s: wobble cycle, {PAPER['wobble_hz_15']:g} Hz, roll and yaw rate in antiphase (180 deg), "
          "yaw rate larger", _fig7,
     (CAL + "test_regimes_at_the_paper_speeds", CAL + "test_wobble_at_15_has_yaw_rate_larger_than_roll_rate",
      CAL + "test_wobble_at_15_roll_and_yaw_rate_in_antiphase (strict xfail)",
      CAL + "test_lateral_acceleration_during_wobble_5_to_10_g (strict xfail)",
      "tests/analysis/test_sensor_points.py::test_some_head_tube_point_reads_5_to_10_g_during_wobble (strict xfail)",
      "tests/scenarios/test_sensor_channels.py::test_head_tube_against_the_motion")),
    ("8", f"one-parameter diagram at k_beta = 4784.2 N m/rad: H wobble {PAPER['H_wobble_m_s']:g}, H weave "
          f"{PAPER['H_weave_m_s']:g}, NS wobble {PAPER['NS_wobble_m_s']:g}, NS weave {PAPER['NS_weave_m_s']:g}, "
          f"LPC weave {PAPER['LPC_weave_m_s']:g} m/s", _fig8,
     (CAL + "test_wobble_hopf_speed_and_frequency", CAL + "test_neimark_sacker_of_the_wobble_cycle",
      CAL + "test_fold_of_the_weave_cycle", CAL + "test_order_of_special_points_as_in_the_paper")),
    ("9", "road test, 12-17 m/s: wobble appears near v_NSwo = 14.23 m/s while accelerating and disappears below it "
          "while decelerating; 5-10 g at the head tube, about 7.5 Hz", _fig9,
     (RIDES + "test_braking_on_the_descent_stops_the_wobble",
      RIDES + "test_slow_ramp_onset_agrees_with_the_continuation_ns",
      RIDES + "test_racing_loop_width_shrinks_as_the_acceleration_decreases")),
    ("10", "(v, k_beta) diagram: weave Hopf curve nearly vertical, wobble Hopf curve strongly dependent on k_beta, "
           "a double-Hopf point HH with two NS curves, six regions",
     _full_only("two_parameter", _two_parameter, "reproduced",
                "qualitative shape: weave Hopf curve spans < 0.1 m/s, wobble Hopf curve > 2 m/s, a double-Hopf point"),
     ("tests/analysis/bifurcation/test_bif_two_parameter.py::test_curves_and_hh",
      "tests/analysis/test_report.py::test_full_report_adds_figures_10_to_14 (slow)")),
    ("11-12", "weave frequency rises with speed, nearly independent of k_beta; wobble frequency rises with k_beta, "
              "weakly dependent on speed",
     _full_only("frequency_map", _frequency_map, "partly",
                "the weave trends and the rise of the wobble frequency with k_beta, from the linear eigenvalues; "
                "but the wobble frequency also rises 17 % from 10 to 20 m/s, as much as over the k_beta window"),
     ("tests/analysis/sweep/test_sweep_studies.py::test_sweep_frequency_map_tiny",
      "tests/analysis/test_paper_trends.py::test_weave_frequency_rises_with_speed_not_with_k_beta",
      "tests/analysis/test_paper_trends.py::test_wobble_frequency_rises_with_k_beta",
      "tests/analysis/test_paper_trends.py::test_wobble_frequency_depends_weakly_on_speed (strict xfail)")),
    ("13-14", "a steering damper c_delta barely moves the weave curves and shrinks the wobble regions strongly; "
              "Figure 14: the minimum c_delta that prevents wobble falls as k_beta rises",
     _full_only("damping", _damping, "reproduced", "the minimum damper falls monotonically with k_beta"),
     ("tests/analysis/bifurcation/test_bif_damping.py::test_minimum_damping_decreases_with_stiffness",
      "tests/analysis/bifurcation/test_bif_damping.py::test_minimum_damping_is_the_top_of_the_wobble_hopf_curve")),
)


def figure_rows(results: dict) -> list[list[str]]:
    rows = [HEADER]
    for fig, paper, ours, tests in FIGURES:
        shown, verdict, reason = ours(results)
        rows.append([fig, paper, shown, verdict, reason, "; ".join(tests)])
    return rows


def section_figures_table(ctx: Context) -> Section:
    rows = figure_rows(ctx.results)
    ctx.results["figures_table"] = [dict(zip(HEADER, row)) for row in rows[1:]]
    counts = {v: sum(row[3] == v for row in rows[1:]) for v in ("reproduced", "partly", "not")}
    return Section("Figure by figure (paper Figures 4-14)",
                   f"{counts['reproduced']} reproduced, {counts['partly']} partly, {counts['not']} not. Each verdict "
                   "names the tests that check it (docs/figures.md holds this table from a --full run).", rows)
