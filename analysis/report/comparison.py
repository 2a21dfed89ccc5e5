"""The cross-model comparison against the paper: every published number, paper vs reduced ODE vs
multibody, with a verdict for each model (read from what the earlier sections recorded)."""
from __future__ import annotations

from analysis.report.context import FREQ_TOL, PAPER, SPEEDS, Context, Section, abs_or_none, diff, fmt, verdict

NOT_COMPUTED = "not computed"
NO_CONTINUATION = "not computed (no continuation of the multibody model)"


class _Recorded:
    """The numbers earlier sections put in `results`, looked up by what the table needs."""

    def __init__(self, results: dict, quick: bool):
        self.hopf = results.get("hopf", [])
        self.points = results.get("special_points", {})
        self.sims = results.get("simulations", {})
        self.mb_hopf = results.get("multibody_hopf")
        self.onset = (results.get("ramp_onset") or {}).get("onset_speed_m_s")
        self.hysteresis_fit = (results.get("hysteresis") or {}).get("fit") or {}
        self.quick = quick
        self.ran_multibody = any(k.startswith("multibody_") for k in self.sims)

    def hopf_speed(self, mode, stable):
        c = [h["speed_m_s"] for h in self.hopf if h["mode"] == mode and h["stable_above"] == stable]
        return c[0] if c else None

    def sim(self, kind, v, key):
        s = self.sims.get(f"{kind}_{v}")
        return None if s is None else s.get(key)

    def amp(self, kind, v, key):
        s = self.sims.get(f"{kind}_{v}")
        return None if s is None else s["amplitudes"].get(key)

    def mb_sim(self, v, key, f=lambda x: x):
        return nc(f(self.sim("multibody", v, key)), self.ran_multibody)

    def mb_hopf_speed(self, mode):
        if self.mb_hopf is None:
            return NOT_COMPUTED
        rec = self.mb_hopf.get(mode)
        return None if rec is None else rec["speed_m_s"]


def nc(x, ran):
    """None from a model that was not run this time is 'not computed', not 'none'."""
    return NOT_COMPUTED if x is None and not ran else x


def _numeric_rows(r: _Recorded) -> list[tuple]:
    """(quantity, paper, reduced, multibody, tolerance) of every published number."""
    onset, lat = r.onset, PAPER["lateral_acceleration_g"]
    freq = [("weave frequency at 13.5 m/s [Hz]", "weave_hz_13_5", 13.5, "weave_frequency_hz"),
            ("wobble frequency at 14.1 m/s [Hz]", "wobble_hz_14_1", 14.1, "wobble_frequency_hz"),
            ("weave frequency at 14.1 m/s [Hz]", "weave_hz_14_1", 14.1, "weave_frequency_hz"),
            ("wobble frequency at 15 m/s [Hz]", "wobble_hz_15", 15.0, "wobble_frequency_hz")]
    return [
        ("Hopf wobble speed [m/s]", PAPER["H_wobble_m_s"], r.hopf_speed("wobble", False), r.mb_hopf_speed("wobble"),
         0.05),
        ("Hopf weave speed [m/s]", PAPER["H_weave_m_s"], r.hopf_speed("weave", True), r.mb_hopf_speed("weave"), 0.05),
        ("NS wobble cycle [m/s]", PAPER["NS_wobble_m_s"], r.points.get("NS_wobble"), NO_CONTINUATION, 0.1),
        ("NS weave cycle [m/s]", PAPER["NS_weave_m_s"], r.points.get("NS_weave"), NO_CONTINUATION, 0.1),
        ("LPC weave cycle [m/s]", PAPER["LPC_weave_m_s"], r.points.get("LPC_weave"), NO_CONTINUATION, 0.1),
        ("wobble onset on a 0.1 m/s^2 ramp from 13 m/s [m/s] (paper: near NS wobble on the road)",
         PAPER["NS_wobble_m_s"], None if onset is None else onset.get("reduced"),
         nc(None if onset is None else onset.get("multibody"), onset is not None), 0.2),
        ("wobble onset, quasi-static limit of slow ramps (a -> 0) [m/s] (paper: near NS wobble)",
         PAPER["NS_wobble_m_s"], nc(r.hysteresis_fit.get("onset_limit_m_s"), not r.quick),
         "not computed (reduced only)", 0.1),
        *((name, PAPER[key], r.sim("reduced", v, field), r.mb_sim(v, field), FREQ_TOL * PAPER[key])
          for name, key, v, field in freq),
        ("roll vs yaw rate phase at 13.5 m/s [deg]", PAPER["phase_roll_vs_yaw_rate_deg"][13.5],
         r.sim("reduced", 13.5, "phase_roll_vs_yaw_rate_deg"),
         r.mb_sim(13.5, "phase_roll_vs_yaw_rate_deg"), 20.0),
        ("roll vs yaw rate phase at 15 m/s, absolute [deg]", PAPER["phase_roll_vs_yaw_rate_deg"][15.0],
         abs_or_none(r.sim("reduced", 15.0, "phase_roll_vs_yaw_rate_deg")),
         r.mb_sim(15.0, "phase_roll_vs_yaw_rate_deg", abs_or_none), 20.0),
        (f"lateral acceleration at 15 m/s [g] (paper {lat[0]:g}-{lat[1]:g})", (lat[0] + lat[1]) / 2,
         r.amp("reduced", 15.0, "lateral_acceleration_g"),
         nc(r.amp("multibody", 15.0, "lateral_acceleration_g"), r.ran_multibody), (lat[1] - lat[0]) / 2),
    ]


HEADER = ["quantity", "paper", "reduced ODE", "reduced - paper", "multibody", "multibody - paper", "tolerance",
          "verdict: reduced", "verdict: multibody"]


def comparison_table(results: dict, quick: bool) -> tuple[list[list[str]], list[dict]]:
    """(table rows with header, JSON records) of the comparison."""
    r = _Recorded(results, quick)
    rows, table = [HEADER], []
    for name, paper, red, multi, tol in _numeric_rows(r):
        rows.append([name, fmt(paper, 2), fmt(red, 4), diff(red, paper), fmt(multi, 4), diff(multi, paper),
                     f"±{tol:g}", verdict(red, paper, tol), verdict(multi, paper, tol)])
        table.append({"quantity": name, "paper": paper, "reduced": red, "multibody": multi, "tolerance": tol,
                      "verdict": verdict(red, paper, tol), "verdict_multibody": verdict(multi, paper, tol)})
    for v in SPEEDS:
        paper = PAPER["regime"][v]
        red, multi = r.sim("reduced", v, "regime"), nc(r.sim("multibody", v, "regime"), r.ran_multibody)
        verdict_mb = multi if multi == NOT_COMPUTED else "agrees" if multi == paper else "differs"
        rows.append([f"regime at {v} m/s", paper, str(red), "-", str(multi), "-", "same",
                     "agrees" if red == paper else "differs", verdict_mb])
        table.append({"quantity": f"regime at {v} m/s", "paper": paper, "reduced": red, "multibody": multi,
                      "verdict": "agrees" if red == paper else "differs", "verdict_multibody": verdict_mb})
    return rows, table


def section_comparison(ctx: Context) -> Section:
    """Every published number: paper vs reduced ODE vs multibody, with a verdict for each model."""
    rows, table = comparison_table(ctx.results, ctx.quick)
    ctx.results["comparison"] = table
    n_ok = sum(1 for t in table if t["verdict"] == "agrees")
    n_mb = sum(1 for t in table if t["verdict_multibody"] == "agrees")
    n_mb_run = sum(1 for t in table if not str(t["verdict_multibody"]).startswith("not computed"))
    return Section("Cross-model comparison against the paper", f"{n_ok} of {len(table)} published numbers agree "
                   f"with the reduced ODE and {n_mb} of the {n_mb_run} computed with the multibody model agree "
                   "with it, within the stated tolerance. Numbers in the model columns are computed by this run; "
                   "'none' means the model has no such point, 'not computed' that this run did not compute it. "
                   "Where the two models differ from each other, the reasons measured by `shimmy compare` are in "
                   "docs/cross-check.md (geometric nonlinearity on the large weave cycles, load transfer on a "
                   "ramp).", rows)
