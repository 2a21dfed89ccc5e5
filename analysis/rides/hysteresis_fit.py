"""The a -> 0 trend of the hysteresis loops (`conclude`): power-law limits of the onset,
disappearance and width, the verdict (dynamic delay, residual loop, no trend) and whether the loop
vanishes in the quasi-static limit. The reasoning is in the `analysis.rides.hysteresis` module doc."""
from __future__ import annotations

import math

import numpy as np
from bikes.status import COMPLETED

SLOW_END_EXPONENT = 0.2  # local d ln(width) / d ln(a) at the slow end separating "still shrinking" from "saturated"
# a loop width extrapolated to a = 0 below this counts as vanished (the speeds are read to ~0.02 m/s)
VANISH_TOL_M_S = 0.05


def power_law_limit(a, y, exponents=np.arange(0.25, 2.0001, 0.01)):
    """Fit y = y0 + C a^p (p on a grid in [0.25, 2], y0 and C by least squares at each p) and return
    {"y0", "C", "p", "rms", "n"}: the a -> 0 limit y0 of a quantity that approaches it as a power
    of the acceleration. Needs >= 3 points (None otherwise); with exactly 3 the fit interpolates."""
    a = np.asarray(a, float)
    y = np.asarray(y, float)
    if a.size < 3 or np.unique(a).size < 3:
        return None
    best = None
    for p in exponents:
        A = np.c_[np.ones(a.size), a ** p]
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        rms = float(np.sqrt(np.mean((A @ coef - y) ** 2)))
        if best is None or rms < best[0] - 1e-12:
            best = (rms, float(p), float(coef[0]), float(coef[1]))
    rms, p, y0, c = best
    # the exponent is poorly fixed by a few noisy points: y0 over all exponents fitting nearly as well
    near = []
    for q in exponents:
        A = np.c_[np.ones(a.size), a ** q]
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        if float(np.sqrt(np.mean((A @ coef - y) ** 2))) <= max(1.5 * rms, rms + 0.005):
            near.append(float(coef[0]))
    return {"y0": y0, "C": c, "p": p, "rms": rms, "n": int(a.size), "y0_range": [min(near), max(near)],
            "a_min": float(a.min()), "a_max": float(a.max()),
            "note": "y0_range: limits of all exponents whose rms <= max(1.5 rms, rms + 0.005 m/s)"}


def _limits(runs, closed) -> dict:
    """The a -> 0 limits (`power_law_limit`) of onset, disappearance and width, over the ramps
    that have that crossing."""
    on_runs = sorted((r for r in runs if r.onset_phase == "approach"), key=lambda r: r.acceleration_m_s2)
    off_runs = sorted((r for r in runs if r.disappearance_phase == "return"), key=lambda r: r.acceleration_m_s2)
    return {
        "onset": power_law_limit([r.acceleration_m_s2 for r in on_runs], [r.onset_speed_m_s for r in on_runs]),
        "disappearance": power_law_limit([r.acceleration_m_s2 for r in off_runs],
                                         [r.disappearance_speed_m_s for r in off_runs]),
        "width": power_law_limit([r.acceleration_m_s2 for r in closed], [r.width_m_s for r in closed]),
    }


def _quasi_static_text(quasi_static) -> tuple[str, bool | None]:
    """(sentence, same state from both sides at every speed) of the constant-speed check."""
    if not quasi_static:
        return "", None
    same = all(q["same_state"] for q in quasi_static)
    speeds = ", ".join(f"{q['speed_m_s']:.2f}" for q in quasi_static)
    text = (f" Constant-speed runs ({quasi_static[0]['duration_s']:g} s) at {speeds} m/s started on either side of "
            "the loop " + ("end in the same state at every speed: no coexisting attractors, nothing to hold a "
                           "loop open at a = 0." if same else
                           "end in different states at " + ", ".join(f"{q['speed_m_s']:.2f}" for q in quasi_static
                                                                      if not q["same_state"])
                           + " m/s: coexisting attractors (bistability) there."))
    q_on = next((q.get("quasi_static_onset_m_s") for q in quasi_static if q.get("quasi_static_onset_m_s")), None)
    if q_on is not None:
        text += f" Their level crosses the criterion at {q_on:.3f} m/s (quasi-static onset)."
    return text, same


def _limits_text(limits: dict, reference_speed: float | None) -> str:
    text = ""
    for key, lim in limits.items():
        if lim is not None:
            text += (f" {key} -> {lim['y0']:.3f} m/s as a -> 0 (~ a^{lim['p']:.2f}, {lim['n']} ramps; "
                     f"{lim['y0_range'][0]:.3f}..{lim['y0_range'][1]:.3f} for exponents fitting nearly as well)")
            text += ";" if key != "width" else "."
    if reference_speed is not None and limits["onset"] is not None:
        text += (f" Onset limit - reference speed {reference_speed:.3f} m/s = "
                 f"{limits['onset']['y0'] - reference_speed:+.3f} m/s.")
    return text


def _skipped_note(runs) -> str:
    skipped = [r.acceleration_m_s2 for r in runs if r.width_m_s is None]
    fell = [f"{r.acceleration_m_s2:g}" + ("" if getattr(r, "fall_time_s", None) is None else
                                          f" (fell at t = {r.fall_time_s:.2f} s)")
            for r in runs if r.status != COMPLETED]
    note = (f" Accelerations without a full loop (onset not on the approach ramp, no disappearance on the "
            f"return ramp, or the ride did not complete): {[f'{a:g}' for a in skipped]}." if skipped else "")
    if fell:
        note += f" Rides that did not complete (fell/failed) at a = {', '.join(fell)} m/s^2."
    return note


def _width_fit(closed, base: dict) -> tuple[dict, bool, int]:
    """(fit, shrinks, n_slow): power laws of the loop width, log-log over all closed loops and over
    the `n_slow` slowest, and w0 + C sqrt(a) through the slowest; `shrinks`: the width decreases
    with the acceleration (beyond the reading noise)."""
    a = np.array([r.acceleration_m_s2 for r in closed])
    w = np.array([r.width_m_s for r in closed])
    tol_step = 0.02  # m/s: widths are read off a noisy envelope; a smaller decrease is not a trend
    pos = w > 0
    exponent = prefactor = None
    if pos.sum() >= 2:
        exponent, log_c = (float(x) for x in np.polyfit(np.log(a[pos]), np.log(w[pos]), 1))
        prefactor = math.exp(log_c)
    n_slow = 3 if len(closed) >= 4 else 2
    slow_a, slow_w = a[:n_slow], w[:n_slow]
    slow_exponent = (float(np.polyfit(np.log(slow_a), np.log(slow_w), 1)[0]) if np.all(slow_w > 0) else None)
    A = np.c_[np.ones(n_slow), np.sqrt(slow_a)]
    (w0, c), *_ = np.linalg.lstsq(A, slow_w, rcond=None)
    fit = {**base, "loglog_exponent": exponent, "loglog_prefactor_m_s": prefactor, "slow_end_exponent": slow_exponent,
            "slow_end_accelerations_m_s2": slow_a.tolist(),
            "w0_sqrt_fit_m_s": float(w0), "C_sqrt_fit": float(c), "monotone": bool(np.all(np.diff(w) >= -tol_step)),
            "accelerations_m_s2": a.tolist(), "widths_m_s": w.tolist(),
            "note": "width ~ a^p fitted in log-log (all loops, and the slowest ones); w0 + C sqrt(a) fitted on "
                    "the slowest loops; limits: y0 + C a^p (p free) on all ramps with that crossing"}
    return fit, bool(w[0] < w[-1] - tol_step and np.corrcoef(np.log(a), w)[0, 1] > 0.8), n_slow


def _verdict(fit: dict, shrinks: bool, n_slow: int, limits: dict) -> tuple[str, str]:
    """(verdict, sentence) from the width fit (see `conclude`)."""
    a, w = fit["accelerations_m_s2"], fit["widths_m_s"]
    exponent, slow_exponent = fit["loglog_exponent"], fit["slow_end_exponent"]
    w_lim = fit["width_limit_m_s"]
    w_lim_text = (f"{w_lim:.3f} m/s (power law, {limits['width']['n']} loops)" if w_lim is not None
                  else f"{fit['w0_sqrt_fit_m_s']:.3f} m/s (w0 + C sqrt(a) through the slowest {n_slow}; too few "
                       "loops for a power law)")
    span = f"from {w[-1]:.3f} m/s at a = {a[-1]:g} to {w[0]:.3f} m/s at a = {a[0]:g} m/s^2"
    expo = "" if exponent is None else f"; width ~ a^{exponent:.2f} overall"
    slow = "" if slow_exponent is None else f", a^{slow_exponent:.2f} over the slowest {n_slow}"
    if shrinks and slow_exponent is not None and slow_exponent >= SLOW_END_EXPONENT:
        return "dynamic delay", (
            f"The loop shrinks as the acceleration decreases ({span}{expo}{slow}) and is still shrinking "
            f"at the slowest ramps (exponent >= {SLOW_END_EXPONENT:g}; width extrapolated to a = 0: "
            f"{w_lim_text}): the hysteresis is a dynamic delay of the passage through the onset "
            "speed, not bistability.")
    if shrinks:
        return "residual loop", (
            f"The loop shrinks with the acceleration ({span}{expo}{slow}) but flattens out at the slowest "
            f"ramps (width extrapolated to a = 0: {w_lim_text}): a residual loop, as coexisting attractors "
            "(bistability) would give.")
    return "no trend", (f"The loop width does not decrease with the acceleration ({span}): no evidence that it is a "
                        "delay; check the threshold against the noise floor or use more accelerations.")


def _loop_vanishes(qs_same: bool | None, verdict: str, w_lim: float | None) -> tuple[bool | None, str]:
    """(vanishes, sentence). A loop that stays open at a -> 0 needs two attractors at the same
    speed: the constant-speed check tests that directly across the slowest loop; without it, the
    extrapolated width decides."""
    vanishes = None
    if qs_same is False:
        vanishes, why = False, "coexisting attractors found by the constant-speed runs"
    elif qs_same and verdict == "dynamic delay":
        vanishes, why = True, ("the width is still shrinking at the slowest ramps and the constant-speed runs find "
                               "one attractor at every speed across the slowest loop")
    elif w_lim is not None and verdict in ("dynamic delay", "residual loop"):
        vanishes = bool(w_lim < VANISH_TOL_M_S) and verdict == "dynamic delay"
        why = f"extrapolated width {w_lim:.3f} m/s against a tolerance of {VANISH_TOL_M_S:g} m/s"
    if vanishes is None:
        return None, (" Quasi-static limit: not determined (needs >= 3 closed loops for the extrapolation of the "
                      "width, or the constant-speed check).")
    return vanishes, f" Quasi-static limit: the loop {'vanishes' if vanishes else 'does not vanish'} as a -> 0 ({why})."


def conclude(runs, reference_speed: float | None = None, quasi_static: list | None = None):
    """(fit, shrinks, verdict, conclusion, loop_vanishes) from the widths against the acceleration.

    A delay gives width ~ a^p (p ~ 1/2 for a passage through an instability from a noise floor, ~1
    for the lag of an adiabatically followed attractor) all the way to a -> 0; bistability gives a
    width that saturates at a finite value: its local log-log slope at the slow end tends to 0.
    Verdict: "dynamic delay" when the width decreases with a and its local exponent over the
    slowest accelerations is >= SLOW_END_EXPONENT; "residual loop" when it decreases but flattens
    out below that; "no trend" when it does not decrease; "undetermined" with < 2 complete loops.
    The a -> 0 limits of the onset, disappearance and width come from `power_law_limit` (>= 3
    points). `loop_vanishes`: the width extrapolates below VANISH_TOL_M_S (verdict "dynamic delay")
    and the constant-speed check, if any, found the same state from both sides at every speed."""
    closed = sorted((r for r in runs if r.width_m_s is not None), key=lambda r: r.acceleration_m_s2)
    note = _skipped_note(runs)
    limits = _limits(runs, closed)
    qs_text, qs_same = _quasi_static_text(quasi_static)
    lim_text = _limits_text(limits, reference_speed)
    base = {"limits": limits, "reference_speed_m_s": reference_speed,
            "onset_limit_m_s": None if limits["onset"] is None else limits["onset"]["y0"],
            "disappearance_limit_m_s": None if limits["disappearance"] is None else limits["disappearance"]["y0"],
            "width_limit_m_s": None if limits["width"] is None else limits["width"]["y0"]}
    if len(closed) < 2:
        return (base, None, "undetermined",
                f"Fewer than two complete loops: the trend cannot be computed.{note}{lim_text}{qs_text}",
                None if qs_same is None or qs_same else False)
    fit, shrinks, n_slow = _width_fit(closed, base)
    verdict, text = _verdict(fit, shrinks, n_slow, limits)
    vanishes, limit_text = _loop_vanishes(qs_same, verdict, base["width_limit_m_s"])
    return fit, shrinks, verdict, text + limit_text + lim_text + qs_text + note, vanishes
