"""The report's answer, built from the numbers the sections recorded: every published number, paper
vs reduced ODE vs multibody, split into the targets the calibration FITTED (agreement there is by
construction; bikes/data/<bike>.calibration.json says which) and the PREDICTIONS the fit never saw,
each with a verdict; then what is not reproduced, the leave-one-out record, the figure table and,
shown first, the summary."""
from __future__ import annotations

from analysis.report.context import FREQ_TOL, PAPER, SPEEDS, Context, Section, abs_or_none, diff, fmt, verdict, words
from analysis.report.figure_table import section_figures_table
from analysis.report.holdout import section_holdout

NOT_COMPUTED = "not computed"
NO_CONTINUATION = "not computed (no continuation of the multibody model)"
SPEED_TOL_M_S = 0.05  # the calibration's tolerance on the special speeds (issue 18.4)


class _Recorded:
    """The numbers earlier sections put in `results`, looked up by what the tables need."""

    def __init__(self, results: dict):
        self.r = results
        self.points = results.get("special_points") or {}
        self.sims = results.get("simulations") or {}
        self.mb_hopf = results.get("multibody_hopf")
        self.onset = (results.get("ramp_onset") or {}).get("onset_speed_m_s")
        self.hysteresis_fit = (results.get("hysteresis") or {}).get("fit") or {}
        self.ran_multibody = any(k.startswith("multibody_") for k in self.sims)

    def hopf(self, mode, stable, key="speed_m_s"):
        c = [h[key] for h in self.r.get("hopf", []) if h["mode"] == mode and h["stable_above"] == stable]
        return c[0] if c else None

    def sim(self, kind, v, key, f=lambda x: x):
        s = self.sims.get(f"{kind}_{v}")
        if s is None:
            return None if kind == "reduced" else (
                f"{NOT_COMPUTED} (--full)" if self.ran_multibody else f"{NOT_COMPUTED} (no multibody runs)")
        value = s["amplitudes"].get(key) if key.endswith("lateral_acceleration_g") else s.get(key)
        return f(value)

    def mb_hopf_value(self, mode, key="speed_m_s"):
        if self.mb_hopf is None:
            return NOT_COMPUTED
        rec = self.mb_hopf.get(mode)
        return None if rec is None else rec[key]


def _fitted_rows(r: _Recorded) -> dict:
    """{calibration target: (quantity, paper, reduced, multibody, tolerance)}: the numbers the fit used."""
    return {
        "H_wobble_m_s": ("wobble Hopf speed [m/s]", PAPER["H_wobble_m_s"], r.hopf("wobble", False),
                         r.mb_hopf_value("wobble"), SPEED_TOL_M_S),
        "H_weave_m_s": ("weave Hopf speed [m/s]", PAPER["H_weave_m_s"], r.hopf("weave", True),
                        r.mb_hopf_value("weave"), SPEED_TOL_M_S),
        "wobble_frequency_hz": ("wobble frequency at the wobble Hopf point [Hz] (paper: Figure 6)",
                                PAPER["wobble_hz_14_1"], r.hopf("wobble", False, "frequency_hz"),
                                r.mb_hopf_value("wobble", "frequency_hz"), FREQ_TOL * PAPER["wobble_hz_14_1"]),
        "weave_frequency_13_5_hz": ("linear weave frequency at 13.5 m/s [Hz] (paper: Figure 5)", PAPER["weave_hz_13_5"],
                                    r.r.get("linear_weave_13_5_hz"), "not computed (no linearisation of the multibody)",
                                    FREQ_TOL * PAPER["weave_hz_13_5"]),
        "NS_wobble_m_s": ("NS of the wobble cycle [m/s]", PAPER["NS_wobble_m_s"], r.points.get("NS_wobble"),
                          NO_CONTINUATION, SPEED_TOL_M_S),
        "NS_weave_m_s": ("NS of the weave cycle [m/s]", PAPER["NS_weave_m_s"], r.points.get("NS_weave"),
                         NO_CONTINUATION, SPEED_TOL_M_S),
        "LPC_weave_m_s": ("fold (LPC) of the weave cycle [m/s]", PAPER["LPC_weave_m_s"], r.points.get("LPC_weave"),
                          NO_CONTINUATION, SPEED_TOL_M_S),
    }


def _predicted_rows(r: _Recorded) -> list[tuple]:
    """(quantity, paper, reduced, multibody, tolerance) of the numbers no fit used."""
    lat, onset = PAPER["lateral_acceleration_g"], r.onset
    freq = [("weave cycle frequency at 13.5 m/s [Hz] (the fit used the linear one)", "weave_hz_13_5", 13.5,
             "weave_frequency_hz"),
            ("wobble frequency on the torus at 14.1 m/s [Hz]", "wobble_hz_14_1", 14.1, "wobble_frequency_hz"),
            ("weave frequency on the torus at 14.1 m/s [Hz]", "weave_hz_14_1", 14.1, "weave_frequency_hz"),
            ("wobble cycle frequency at 15 m/s [Hz]", "wobble_hz_15", 15.0, "wobble_frequency_hz")]
    return [
        *((name, PAPER[key], r.sim("reduced", v, field), r.sim("multibody", v, field), FREQ_TOL * PAPER[key])
          for name, key, v, field in freq),
        ("roll vs yaw rate phase at 13.5 m/s [deg]", PAPER["phase_roll_vs_yaw_rate_deg"][13.5],
         r.sim("reduced", 13.5, "phase_roll_vs_yaw_rate_deg"), r.sim("multibody", 13.5, "phase_roll_vs_yaw_rate_deg"),
         20.0),
        ("roll vs yaw rate phase at 15 m/s, absolute [deg]", PAPER["phase_roll_vs_yaw_rate_deg"][15.0],
         r.sim("reduced", 15.0, "phase_roll_vs_yaw_rate_deg", abs_or_none),
         r.sim("multibody", 15.0, "phase_roll_vs_yaw_rate_deg", abs_or_none), 20.0),
        ("lateral acceleration at 15 m/s [g] (paper: at the head tube; ours: the rear-frame IMU)",
         tuple(lat), r.sim("reduced", 15.0, "lateral_acceleration_g"),
         r.sim("multibody", 15.0, "lateral_acceleration_g"), None),
        ("lateral acceleration at 15 m/s at the head tube [g] (ours: the IMU's point on the twist body, moving "
         "with beta)", tuple(lat), r.sim("reduced", 15.0, "head_tube_lateral_acceleration_g"),
         r.sim("multibody", 15.0, "head_tube_lateral_acceleration_g"), None),
        ("wobble onset on a 0.1 m/s^2 ramp from 13 m/s [m/s] (paper: near NS wobble on the road)",
         PAPER["NS_wobble_m_s"], NOT_COMPUTED if onset is None else onset.get("reduced"),
         NOT_COMPUTED if onset is None else onset.get("multibody"), 0.2),
        ("wobble onset of slow ramps, a -> 0 [m/s] (paper: near NS wobble; follows the fitted NS)",
         PAPER["NS_wobble_m_s"], r.hysteresis_fit.get("onset_limit_m_s") or "not computed (too few closed loops)",
         "not computed (reduced only)", 0.1),
    ]


HEADER = ["quantity", "paper", "reduced ODE", "reduced - paper", "multibody", "multibody - paper", "tolerance",
          "verdict: reduced", "verdict: multibody"]


def digits(quantity: str) -> int:
    """Decimals for a quantity by its unit: deg 1, g 2, Hz and m/s 3."""
    for unit, n in (("[deg]", 1), ("[g]", 2), ("[Hz]", 3), ("[m/s]", 3)):
        if unit in quantity:
            return n
    return 4


def _numeric(kind, name, paper, red, multi, tol) -> tuple[list[str], dict]:
    """A numeric row; `paper` a number or a (low, high) range (compared with its middle, tolerance half its width)."""
    shown = f"{paper[0]:g}-{paper[1]:g}" if isinstance(paper, tuple) else f"{paper:g}"  # as published
    if isinstance(paper, tuple):
        paper, tol = (paper[0] + paper[1]) / 2, (paper[1] - paper[0]) / 2
    n = digits(name)
    row = [name, shown, fmt(red, n), diff(red, paper), fmt(multi, n), diff(multi, paper), f"±{tol:.3g}",
           verdict(red, paper, tol), verdict(multi, paper, tol)]
    return row, {"quantity": name, "kind": kind, "paper": paper, "paper_shown": shown, "reduced": red,
                 "multibody": multi, "tolerance": tol, "verdict": row[7], "verdict_multibody": row[8]}


def _categorical(kind, name, paper, red, multi) -> tuple[list[str], dict]:
    v_mb = multi if str(multi).startswith(NOT_COMPUTED) else "agrees" if multi == paper else "differs"
    v_red = "agrees" if red == paper else "differs"
    row = [name, paper, str(red), "-", str(multi), "-", "same", v_red, v_mb]
    return row, {"quantity": name, "kind": kind, "paper": paper, "reduced": red, "multibody": multi,
                 "verdict": v_red, "verdict_multibody": v_mb}


def comparison_records(results: dict) -> list[dict]:
    """Every comparison with the paper: dicts with quantity, kind (fitted | predicted), paper, reduced,
    multibody, tolerance, verdict, verdict_multibody and `row` (the table cells)."""
    r = _Recorded(results)
    fitted = set((results.get("calibration") or {}).get("targets", {}))
    out = []
    for target, (name, paper, red, multi, tol) in _fitted_rows(r).items():
        row, rec = _numeric("fitted" if target in fitted else "predicted", name, paper, red, multi, tol)
        out.append({**rec, "target": target, "row": row})
    for name, paper, red, multi, tol in _predicted_rows(r):
        row, rec = _numeric("predicted", name, paper, red, multi, tol)
        out.append({**rec, "row": row})
    for v in SPEEDS:
        row, rec = _categorical("predicted", f"regime at {v} m/s", PAPER["regime"][v], r.sim("reduced", v, "regime"),
                                r.sim("multibody", v, "regime"))
        out.append({**rec, "row": row})
    unstable = results.get("straight_running_unstable_5_25")
    row, rec = _categorical("predicted", "straight running over 5-25 m/s", "unstable",
                            None if unstable is None else "unstable" if unstable else "stable somewhere",
                            "not computed (no linearisation of the multibody)")
    out.append({**rec, "row": row})
    return out


def _records(ctx: Context) -> list[dict]:
    if "comparison" not in ctx.scratch:
        ctx.scratch["comparison"] = comparison_records(ctx.results)
        ctx.results["comparison"] = [{k: v for k, v in rec.items() if k != "row"} for rec in ctx.scratch["comparison"]]
    return ctx.scratch["comparison"]


def _agree_counts(recs, short: bool = False) -> str:
    n_red = sum(r["verdict"] == "agrees" for r in recs)
    mb_run = [r for r in recs if not str(r["verdict_multibody"]).startswith(NOT_COMPUTED)]
    n_mb = sum(r["verdict_multibody"] == "agrees" for r in mb_run)
    if short:
        return (f"reduced ODE {n_red} of {len(recs)} agree; multibody "
                + (f"{n_mb} of the {len(mb_run)} it computed" if mb_run else "not run in this mode"))
    return (f"{n_red} of {len(recs)} agree with the reduced ODE, " + (
        f"{n_mb} of the {len(mb_run)} computed with the multibody model agree with it" if mb_run
        else "the multibody model computed none of them in this mode"))


NOTE = ("Numbers in the model columns are computed by this run; 'none' means the model has no such point, "
        "'not computed' that this run did not compute it.")


def section_fitted(ctx: Context) -> Section | None:
    recs = [r for r in _records(ctx) if r["kind"] == "fitted"]
    if not recs:
        return None
    free = (ctx.results.get("calibration") or {}).get("free_parameters", {})
    return Section("Fitted to the paper: the calibration's targets",
                   f"{len(free)} parameters of {ctx.bike.name} were fitted to these {len(recs)} published numbers "
                   "(the bike's calibration record), so their agreement is by construction, not a test of the "
                   f"model: {_agree_counts(recs)}. The multibody column is the same parameters in the other model, "
                   f"which no fit saw. {NOTE}", [HEADER] + [r["row"] for r in recs])


def section_predicted(ctx: Context) -> Section:
    recs = [r for r in _records(ctx) if r["kind"] == "predicted"]
    return Section("Predictions: numbers the fit never saw",
                   f"Every other published number: {_agree_counts(recs)}, within the stated tolerance. These are the "
                   f"test of the model. {NOTE} Where the two models differ from each other, the reasons measured by "
                   "`shimmy compare` are in docs/cross-check.md.", [HEADER] + [r["row"] for r in recs])


def _miss(rec) -> str | None:
    """The sentence of a comparison that a model computed and missed (None if none did)."""
    bad = [(label, rec[col], rec[vcol]) for label, col, vcol in (("reduced ODE", "reduced", "verdict"),
                                                                 ("multibody", "multibody", "verdict_multibody"))
           if rec[vcol] != "agrees" and not str(rec[vcol]).startswith(NOT_COMPUTED)]
    if not bad:
        return None
    name, n = rec["quantity"], digits(rec["quantity"])
    models = "; ".join(f"{label} {fmt(x, n)} ({v})" for label, x, v in bad)
    return f"{name}, {rec['kind']}: paper {rec.get('paper_shown', rec['paper'])}; {models}."


def section_not_reproduced(ctx: Context) -> Section:
    misses = [m for m in (_miss(r) for r in _records(ctx)) if m]
    return Section("Not reproduced", "Every comparison with the paper where a model computed the number and "
                   "misses it (measured reasons: docs/calibration.md, docs/cross-check.md):" if misses else
                   "Every number computed by this run agrees with the paper within its tolerance.", bullets=misses)


SUMMARY_ROWS = ("wobble Hopf speed", "wobble frequency at the wobble Hopf point", "NS of the wobble cycle",
                "wobble onset on a 0.1", "wobble cycle frequency at 15", "lateral acceleration at 15")


def _at(rec: dict, col: str) -> str:
    x = rec.get(col)
    return fmt(x, digits(rec["quantity"])) if isinstance(x, (int, float)) else "not computed"


def section_summary(ctx: Context) -> Section:
    """The top of the page: wobble onset speed and frequency, paper vs reduced vs multibody."""
    recs = _records(ctx)
    rows = [["quantity", "paper", "reduced ODE", "multibody", "fitted or predicted", "verdict (reduced / multibody)"]]
    for r in (r for r in recs if r["quantity"].startswith(SUMMARY_ROWS)):
        n = digits(r["quantity"])
        rows.append([r["quantity"], r.get("paper_shown", str(r["paper"])), fmt(r["reduced"], n), fmt(r["multibody"], n),
                     r["kind"], f"{r['verdict']} / {r['verdict_multibody']}"])
    by = {r["quantity"].split(" [")[0]: r for r in recs}
    h, f, ns = (by.get(k, {"quantity": k}) for k in ("wobble Hopf speed", "wobble frequency at the wobble Hopf point",
                                                     "NS of the wobble cycle"))
    fitted = [r for r in recs if r["kind"] == "fitted"]
    predicted = [r for r in recs if r["kind"] == "predicted"]
    missed = [r["quantity"].split(" [")[0] for r in recs if _miss(r)]
    text = (f"{ctx.bike.name} at k_beta = {ctx.bike.frame_twist.stiffness_Nm_rad:g} N m/rad. In the paper, straight "
            f"running loses its wobble stability at {fmt(h.get('paper'), 2)} m/s ({fmt(f.get('paper'), 2)} Hz) and "
            f"the wobble cycle takes over from {fmt(ns.get('paper'), 2)} m/s (NS of the wobble cycle). This run: "
            f"reduced ODE {_at(h, 'reduced')} m/s ({_at(f, 'reduced')} Hz), cycle from {_at(ns, 'reduced')} m/s; "
            + (f"multibody {_at(h, 'multibody')} m/s ({_at(f, 'multibody')} Hz). "
               if isinstance(h.get("multibody"), (int, float)) else "multibody not run in this mode. ")
            + (f"Fitted targets (agreement by construction): {_agree_counts(fitted, True)}. " if fitted else
               "This bicycle has no calibration record: nothing was fitted. ")
            + f"Predictions: {_agree_counts(predicted, True)}. Not reproduced: {words(missed)}.")
    return Section("Summary: wobble onset, paper vs reduced ODE vs multibody", text, rows)


# (key, builder) in order of computation; the page order is analysis.report.build.PAGE_ORDER
SUMMARY_SECTIONS = (("fitted", section_fitted), ("predicted", section_predicted),
                    ("not_reproduced", section_not_reproduced), ("holdout", section_holdout),
                    ("figures_table", section_figures_table), ("summary", section_summary))
