"""Cross-check of the Exudyn multibody bicycle against the reduced-order model (Tomiati et al. 2018).

Both models start from the same physical state: all twelve states of the reduced model are given to
both (yaw rate, lateral velocity and the four tyre states zero unless kicked), because their default
starting states differ (`bikes.multibody.model`). Three comparisons:

1. Small amplitude (`compare_linear`): the reduced model's weave and wobble eigenvalues at each
   speed (exact, from its Jacobian) against the multibody's, identified from one small-kick run
   (`LINEAR_KICK`; front slip ~1e-4 rad, the tyres are linear): once every other mode has decayed
   (`decay_time_s`, five decades), the motion lies in the weave + wobble subspace and the one-step
   map x_{k+1} = Phi x_k of roll, steer and their rates (4x4, least squares) gives both pairs. The
   same fit of the reduced model's own run checks the procedure (measured: within 0.11 %). (The
   twelve-state map fitted to twelve single-state kicks, as in `bikes.multibody.identify`, scatters
   by -0.35 ... +2.2 % on the multibody's wobble growth rate at 13.5 m/s with the Newton tolerance,
   kick and load model even with its first 5 samples dropped, its fit residual 7e-6 against 1e-7 ...
   4e-6 for the reduced model; the subspace fit varies by < 0.3 %.)
2. Regimes and limit cycles (`compare_cycles`): both models from the paper-like kick
   `PERTURBATION` at constant speed for `cycle_duration_s` (settled, checked against a reduced run twice
   as long); `analysis.regimes.classify` of the last 40 %
   gives the regime, the weave/wobble frequencies and the half peak-to-peak amplitudes of steer,
   twist, roll rate and yaw rate.
3. Wobble onset on a slow ramp (`compare_onset`): the same kick at the start of a `LinearRamp`;
   the onset is the speed at which the wobble-band (4-15 Hz) steer envelope, after its minimum (the
   kick's transient), first exceeds `ONSET_THRESHOLD_DEG`.

Every compared number becomes a `Row` with the difference, the issue's tolerance (2 % on rates and
frequencies, 10 % on amplitudes, 0.2 m/s on the onset speed) and a verdict. Where they differ, the
isolation runs measure why (`VARIANTS`): the multibody with ``normal_load="static"`` (no load
variation: the reduced model's loads) and with rigid contact (``"constraint"``); every tyre
characteristic's saturation scaled by 0.3 and 0.1 at unchanged slopes (``f(a) -> s f(a/s)``).
The reduced model is exactly self-similar under the saturation scaling (its mechanics is linear, so
its motions scale by s and the normalised numbers do not change), while an amplitude-dependent effect
of the multibody (geometric nonlinearity, load variation) shrinks with s; amplitudes of scaled runs
are reported normalised (divided by the factor). The ramp adds the static-load
multibody, the reduced model with the multibody's mid-ramp normal loads (the load transfer of the
acceleration) and all three from a 10x smaller kick. For the small-amplitude check the isolation
runs are the static-load multibody and a 4x smaller kick. docs/cross-check.md has the numbers.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from analysis.regimes import DIVERGING, RegimeThresholds, classify
from analysis.spectrum import peak_to_peak_amplitude
from analysis.stability import REDUCED_ANGLES, WEAVE, WOBBLE, modes
from bikes.speed import LinearRamp

DEFAULT_SPEEDS_M_S = (13.5, 14.1, 15.0)
TOLERANCES = {"rate": 0.02, "frequency": 0.02, "amplitude": 0.10, "onset_m_s": 0.2}
STATES = ("lateral_velocity_m_s", "yaw_rate_rad_s", "roll_rate_rad_s", "steer_rate_rad_s", "beta_rate_rad_s",
          "roll_rad", "steer_rad", "beta_rad", "slip_rear_rad", "slip_front_rad", "camber_rear_rad",
          "camber_front_rad")
# Small-amplitude run: steer- and roll-rate kick (front slip ~1e-4 rad: the tanh tyre is linear to
# ~1e-6; 4x larger kicks move the multibody's identified wobble growth rate by ~+0.2 %).
LINEAR_KICK = {"steer_rate_rad_s": 1.25e-2, "roll_rate_rad_s": 2.5e-3}
SLOW_STATES = ("roll_rad", "steer_rad", "roll_rate_rad_s", "steer_rate_rad_s")
PERTURBATION = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}  # the models' default kick
AMPLITUDES = ("steer_deg", "beta_deg", "roll_rate_deg_s", "yaw_rate_deg_s")
# to 16 m/s: on a ramp ending at 15 m/s the multibody's 0.5 deg onset came only in the hold (a bound)
DEFAULT_RAMP = LinearRamp(13.0, 16.0, 0.1)
RAMP_HOLD_S = 5.0
ONSET_THRESHOLD_DEG = 0.5
ONSET_BAND_HZ = (4.0, 15.0)
WEAVE_BAND_HZ = (0.3, 2.5)
# Isolation runs of the cycles: label -> multibody settings (normal_load: None = the compared one;
# factor: tyre saturation scaling, `saturation_scaled`; options: passed to `simulate`).
VARIANTS = {
    "rigid contact": {"normal_load": "constraint"},
    "static loads": {"normal_load": "static"},
    "saturation x0.3": {"factor": 0.3},
    "saturation x0.1": {"factor": 0.1},
}
# Constant-speed run length per speed (s), long enough for the reduced model to settle from the kick
# (checked in every comparison: a run of twice the length must give the same regime and amplitudes
# within 2 %). At 14.1 m/s, 0.02 m/s below the reduced model's NS_weave, the wobble on the weave cycle
# decays slowly: steer amplitude 2.64 deg (240 s), 2.38 (480 s), 2.376 (960 s).
CYCLE_DURATIONS_S = {13.5: 120.0, 14.1: 480.0, 15.0: 120.0}
DEFAULT_CYCLE_DURATION_S = 240.0
SETTLED_TOLERANCE = 0.02
ONSET_SMALL_KICK = 0.1  # the ramp again from a 10x smaller kick (threshold 10x smaller): weave stays small
HOLDS, DIFFERS, NA = "holds", "differs", "n/a"
DEFAULT_NORMAL_LOAD = "compliant"  # the multibody's radial tyre springs (bikes.multibody.model)


def common_initial(kick: dict) -> dict:
    """All twelve states, zero except `kick`: the same physical state for both models."""
    unknown = set(kick) - set(STATES)
    if unknown:
        raise ValueError(f"unknown states {sorted(unknown)}; states: {list(STATES)}")
    return {name: float(kick.get(name, 0.0)) for name in STATES}


def saturation_scaled(bike, factor: float):
    """The bike with every tyre characteristic's saturation scaled by `factor` at unchanged slopes:
    fy, mz(alpha, gamma) -> factor * fy, mz(alpha/factor, gamma/factor) (paper tyre: A1..A4 x factor,
    A6 / factor). factor = 1 returns the bike itself."""
    factor = float(factor)
    if factor == 1.0:
        return bike
    if not (math.isfinite(factor) and factor > 0):
        raise ValueError(f"saturation factor must be a finite number > 0, got {factor!r}")
    if bike.tyres.model != "paper":
        raise ValueError(f"saturation scaling needs the paper's tyre model, bike {bike.name!r} has "
                         f"{bike.tyres.model!r}")
    c = bike.tyres.coefficients
    over = {f"tyres.coefficients.{k}": c[k] * factor for k in ("A1", "A2", "A3_m", "A4_m")}
    over["tyres.coefficients.A6"] = c["A6"] / factor
    return bike.with_overrides(over)


# ---- rows ---------------------------------------------------------------------------------------
@dataclass
class Row:
    """One compared quantity: reduced, multibody, difference (multibody - reduced), verdict."""

    quantity: str
    speed_m_s: float | None
    unit: str
    reduced: object
    multibody: object
    tolerance: float | None = None
    kind: str = "relative"  # "relative" (to |reduced|), "absolute" or "equal" (regimes)
    verdict: str = NA
    reason: str = ""

    @property
    def difference(self) -> float | None:
        if _is_number(self.reduced) and _is_number(self.multibody):
            return float(self.multibody) - float(self.reduced)
        return None

    @property
    def relative(self) -> float | None:
        d = self.difference
        if d is None or self.reduced == 0:
            return None
        return d / abs(float(self.reduced))

    def difference_and_tolerance(self) -> tuple[str, str]:
        """The difference and the tolerance as table text, in the row's kind (%, unit, or 'same')."""
        if self.kind == "relative":
            return _pct(self.relative), f"{100 * self.tolerance:g} %"
        if self.kind == "absolute":
            return ("-" if self.difference is None else f"{self.difference:+.4g} {self.unit}",
                    f"{self.tolerance:g} {self.unit}")
        return "-", "same"

    def to_dict(self) -> dict:
        return {"quantity": self.quantity, "speed_m_s": self.speed_m_s, "unit": self.unit,
                "reduced": _jsonable(self.reduced), "multibody": _jsonable(self.multibody),
                "difference": self.difference, "relative_difference": self.relative,
                "tolerance": self.tolerance, "tolerance_kind": self.kind, "verdict": self.verdict,
                "reason": self.reason}


def _is_number(x) -> bool:
    return isinstance(x, (int, float, np.floating)) and not isinstance(x, bool) and math.isfinite(float(x))


def _jsonable(x):
    if isinstance(x, complex):
        return {"re": x.real, "im": x.imag}
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _judge(reduced, multibody, tolerance, kind="relative") -> str:
    if not (_is_number(reduced) and _is_number(multibody)):
        return NA
    d = float(multibody) - float(reduced)
    if kind == "relative":
        return HOLDS if abs(d) <= tolerance * abs(float(reduced)) else DIFFERS
    return HOLDS if abs(d) <= tolerance else DIFFERS


def _fmt(x, digits=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if _is_number(x):
        return f"{float(x):.{digits}g}"
    return str(x)


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:+.2f} %"


# ---- 1. small amplitude ---------------------------------------------------------------------------
def identify_weave_wobble(model, speed_m_s: float, t_from_s: float, kick_scale: float = 1.0,
                          duration_s: float = 8.0, sample_s: float = 0.005, newton_tolerance: float = 1e-10,
                          **options) -> np.ndarray:
    """The weave and wobble eigenvalues of `model` at `speed_m_s` (Im > 0, 2 values) from one run
    after the kick `LINEAR_KICK` x `kick_scale`: the one-step map x_{k+1} = Phi x_k of
    `SLOW_STATES` fitted from `t_from_s` on (when every other mode has decayed, the motion lies in
    the four-dimensional weave + wobble subspace, so the 4x4 map is exact for a linear system);
    eigenvalues log(eig(Phi)) / sample_s. Raises RuntimeError if the run does not complete."""
    from bikes.multibody.identify import eigenvalues_from_runs

    kw = dict(options, newton_tolerance=newton_tolerance) if hasattr(model, "contact") else {}
    res = model.simulate(speed_m_s, duration_s, initial=common_initial({k: x * kick_scale for k, x in LINEAR_KICK.items()}),
                         output_step_s=sample_s, **kw)
    if not res.success:
        raise RuntimeError(f"small-amplitude run at {speed_m_s} m/s: {res.summary()}")
    sel = res.t_s >= t_from_s
    if sel.sum() < 50:
        raise ValueError(f"t_from_s = {t_from_s} s leaves {sel.sum()} samples of a {duration_s} s run")
    lam = eigenvalues_from_runs([np.array([res.outputs[n][sel] for n in SLOW_STATES])], sample_s)
    return lam[lam.imag > 0]


def reduced_modes(reduced, speed_m_s: float) -> dict:
    """{weave, wobble: complex eigenvalue (Im > 0)} of the reduced model's straight running; the
    wobble is the least damped wobble-labelled pair (the others: frame-twist modes)."""
    ms = modes(reduced.straight_running_jacobian(speed_m_s), REDUCED_ANGLES)
    out = {}
    for label in (WEAVE, WOBBLE):
        cand = [m for m in ms if m.label == label]
        if cand:
            out[label] = max(cand, key=lambda m: m.eigenvalue.real).eigenvalue
    return out


def decay_time_s(reduced, speed_m_s: float, decades: float = 5.0) -> float:
    """Time after which every mode but the weave and the wobble has decayed by `decades` powers of
    ten (from the reduced model's eigenvalues), at least 1 s."""
    keep = reduced_modes(reduced, speed_m_s).values()
    lam = np.linalg.eigvals(reduced.straight_running_jacobian(speed_m_s))
    others = [z for z in lam if min(abs(z - k) for k in list(keep) + [np.conj(k) for k in keep]) > 1e-9]
    slowest = min(-z.real for z in others)
    if slowest <= 0:
        raise ValueError(f"at {speed_m_s} m/s a mode other than weave and wobble is not decaying "
                         f"(Re = {-slowest:.4g} 1/s): the small-amplitude fit needs them to decay")
    return max(1.0, decades * math.log(10) / slowest)


def growth_slope(reduced, speed_m_s: float, mode: str, dv_m_s: float = 0.05) -> float:
    """d Re(lambda)/dv of the reduced model's `mode` at `speed_m_s` (central difference), 1/s per m/s."""
    return (reduced_modes(reduced, speed_m_s + dv_m_s)[mode].real
            - reduced_modes(reduced, speed_m_s - dv_m_s)[mode].real) / (2 * dv_m_s)


def _nearest(eigenvalues: np.ndarray, target: complex) -> complex:
    upper = eigenvalues[eigenvalues.imag > 0]
    return complex(upper[np.argmin(np.abs(upper - target))])


def compare_linear(bike, speeds=DEFAULT_SPEEDS_M_S, normal_load: str = DEFAULT_NORMAL_LOAD, isolate: bool = True,
                   duration_s: float = 8.0, progress: Callable[[str], None] | None = None):
    """Small-amplitude weave and wobble of both models at each speed (list of dicts, one per speed and
    mode): the reduced model's exact eigenvalue, the same fit applied to its own run (a check of the
    procedure), the multibody's; with `isolate` also the static-load multibody and a 4x smaller kick."""
    from bikes.multibody import MultibodyBicycle
    from bikes.reduced import ReducedBicycle

    reduced = ReducedBicycle(bike)
    mb = MultibodyBicycle(bike, contact="tyre", normal_load=normal_load)
    variants = {}
    if isolate:
        variants["static loads"] = (MultibodyBicycle(bike, contact="tyre", normal_load="static"), 1.0)
        variants["kick x0.25"] = (mb, 0.25)
    out = []
    for v in speeds:
        v = float(v)
        exact = reduced_modes(reduced, v)
        t_from = decay_time_s(reduced, v)
        _say(progress, f"small amplitude, {v} m/s: multibody ({normal_load} loads)")
        t0 = time.perf_counter()
        lam_mb = identify_weave_wobble(mb, v, t_from, duration_s=duration_s)
        wall = time.perf_counter() - t0
        lam_red = identify_weave_wobble(reduced, v, t_from, duration_s=duration_s)
        lam_var = {}
        for label, (model, scale) in variants.items():
            _say(progress, f"small amplitude, {v} m/s: multibody ({label})")
            lam_var[label] = identify_weave_wobble(model, v, t_from, kick_scale=scale, duration_s=duration_s)
        for label, lam in exact.items():
            slope = growth_slope(reduced, v, label)
            m = _nearest(lam_mb, lam)
            out.append({
                "speed_m_s": v, "mode": label, "reduced_exact": lam, "reduced_identified": _nearest(lam_red, lam),
                "multibody": m, "multibody_variants": {k: _nearest(x, lam) for k, x in lam_var.items()},
                "fit_from_s": t_from, "run_s": duration_s,
                "dRe_dv_reduced_1_s_per_m_s": slope,
                "equivalent_speed_shift_m_s": (m.real - lam.real) / slope if slope else None,
                "multibody_wall_time_s": wall,
            })
    return out


def identified_hopf_speed(model, reduced, mode: str, start_m_s: float, iterations: int = 2,
                          progress: Callable[[str], None] | None = None) -> dict:
    """Hopf speed of `mode` ("weave"/"wobble") of `model`'s straight running from its identified
    eigenvalues (`identify_weave_wobble`): a secant iteration on the identified real part from
    `start_m_s`, the first step with the reduced model's slope dRe/dv (a multibody has no Jacobian).
    Returns speed_m_s, frequency_hz, the last step (m/s) and the speeds tried with their real parts."""
    slope = growth_slope(reduced, start_m_s, mode)
    tried, v, step = [], float(start_m_s), math.nan
    for _ in range(max(1, iterations)):
        _say(progress, f"{mode} Hopf: identifying at {v:.4f} m/s")
        z = _nearest(identify_weave_wobble(model, v, decay_time_s(reduced, v)), reduced_modes(reduced, v)[mode])
        tried.append({"speed_m_s": v, "real_1_s": z.real, "frequency_hz": z.imag / (2 * math.pi)})
        if len(tried) >= 2 and tried[-1]["real_1_s"] != tried[-2]["real_1_s"]:
            slope = (tried[-1]["real_1_s"] - tried[-2]["real_1_s"]) / (tried[-1]["speed_m_s"] - tried[-2]["speed_m_s"])
        step = -z.real / slope
        v += step
    return {"speed_m_s": v, "frequency_hz": tried[-1]["frequency_hz"], "last_step_m_s": abs(step), "tried": tried}


def multibody_hopf_speeds(bike, reduced_hopf_m_s: dict, normal_load: str = DEFAULT_NORMAL_LOAD, iterations: int = 2,
                          progress: Callable[[str], None] | None = None) -> dict:
    """{mode: record} of the multibody bicycle's Hopf speeds (`identified_hopf_speed` from the reduced
    model's Hopf speed `reduced_hopf_m_s[mode]`). Each record also holds the same procedure applied
    to the reduced model's own runs ("reduced_identified"), whose distance from the exact Hopf speed
    measures the identification error."""
    from bikes.multibody import MultibodyBicycle
    from bikes.reduced import ReducedBicycle

    reduced = ReducedBicycle(bike)
    mb = MultibodyBicycle(bike, contact="tyre", normal_load=normal_load)
    out = {}
    for mode, v0 in reduced_hopf_m_s.items():
        if v0 is None:
            continue
        rec = identified_hopf_speed(mb, reduced, mode, float(v0), iterations, progress)
        check = identified_hopf_speed(reduced, reduced, mode, float(v0), iterations, progress)
        rec.update(reduced_speed_m_s=float(v0), reduced_identified_speed_m_s=check["speed_m_s"],
                   normal_load=normal_load)
        out[mode] = rec
    return out


def _linear_rows(linear: list[dict]) -> list[Row]:
    rows = []
    for rec in linear:
        v, mode = rec["speed_m_s"], rec["mode"]
        red, mb = rec["reduced_exact"], rec["multibody"]
        for what, unit, f in (("growth rate", "1/s", lambda z: z.real),
                              ("frequency", "Hz", lambda z: z.imag / (2 * math.pi))):
            r = Row(f"small-amplitude {mode} {what}", v, unit, f(red), f(mb), TOLERANCES["rate"])
            r.verdict = _judge(r.reduced, r.multibody, r.tolerance)
            ident = f(rec["reduced_identified"])
            parts = [f"same fit of the reduced model's own run: {_pct((ident - f(red)) / abs(f(red)))}"]
            for k, z in rec["multibody_variants"].items():
                parts.append(f"multibody with {k}: {_pct((f(z) - f(red)) / abs(f(red)))}")
            if what == "growth rate" and rec["equivalent_speed_shift_m_s"] is not None:
                parts.append(f"equivalent speed shift {rec['equivalent_speed_shift_m_s']:+.4f} m/s")
            r.reason = "; ".join(parts)
            rows.append(r)
    return rows


# ---- 2. regimes and limit cycles -----------------------------------------------------------------
def _envelope(t: np.ndarray, x: np.ndarray, band_hz) -> np.ndarray:
    from scipy.signal import butter, hilbert, sosfiltfilt

    fs = 1.0 / float(np.median(np.diff(t)))
    sos = butter(4, list(band_hz), btype="band", fs=fs, output="sos")
    return np.abs(hilbert(sosfiltfilt(sos, x)))


def weave_envelope_growth(result, t_from_s: float = 10.0, t_to_s: float = 35.0) -> float | None:
    """Growth rate (1/s) of the weave-band roll-rate envelope between `t_from_s` and `t_to_s` (cut 3 s
    before the end of a shorter run): how fast the weave grows on top of the wobble cycle."""
    t = result.t_s
    if t.size < 200:
        return None
    t_to = min(t_to_s, t[-1] - 3.0)
    if t_to - t_from_s < 5.0:
        return None
    env = _envelope(t, result.roll_rate_rad_s, WEAVE_BAND_HZ)
    sel = (t >= t_from_s) & (t <= t_to) & (env > 0)
    return float(np.polyfit(t[sel], np.log(env[sel]), 1)[0])


def run_record(model, speed, duration_s: float, initial: dict, factor: float = 1.0, **options) -> dict:
    """A simulation summarised: status, regime, frequencies, amplitudes (divided by the tyre saturation
    `factor`), weave growth on the cycle, normal-load range (multibody), wall time."""
    t0 = time.perf_counter()
    res = model.simulate(speed, duration_s, initial=initial, output_step_s=0.005, **options)
    wall = time.perf_counter() - t0
    # a run with its tyre saturation scaled by `factor` is the unscaled motion times `factor` (exactly
    # so for the reduced model): the floors that decide whether an oscillation is present scale alike
    th = RegimeThresholds()
    reg = classify(res, RegimeThresholds(weave_floor_rad_s=th.weave_floor_rad_s * factor,
                                         wobble_floor_rad=th.wobble_floor_rad * factor))
    rec = {"model": res.model, "status": res.status, "message": res.message, "fall_time_s": res.fall_time_s,
           "regime": reg.regime, "weave_frequency_hz": reg.weave_frequency_hz,
           "wobble_frequency_hz": reg.wobble_frequency_hz,
           "amplitudes": {k: v / factor for k, v in reg.amplitudes.items()},
           "weave_growth_10_35_s_1_s": weave_envelope_growth(res), "tyre_saturation_factor": factor,
           "wall_time_s": wall, "simulated_s": float(res.t_s[-1]) if res.t_s.size else 0.0}
    if res.t_s.size:
        zf = res.Fz_front_N
        rec["front_normal_load_N"] = {"min": float(zf.min()), "max": float(zf.max())}
        sel = res.t_s >= res.t_s[-1] - 0.4 * (res.t_s[-1] - res.t_s[0])
        rec["front_normal_load_p2p_steady_N"] = 2 * peak_to_peak_amplitude(zf[sel])
        rec["max_abs_roll_deg"] = math.degrees(float(np.abs(res.roll_rad).max()))
        last = res.t_s >= res.t_s[-1] - 1.0
        if res.t_s.size > 400 and last.sum() >= 64:  # the normal load's fast content before the end
            from scipy.signal import butter, sosfiltfilt

            dt = float(np.median(np.diff(res.t_s)))
            fast = sosfiltfilt(butter(4, 5.0, btype="high", fs=1.0 / dt, output="sos"), zf)[last]
            spec = np.abs(np.fft.rfft(fast * np.hanning(fast.size), 4096))
            freq = np.fft.rfftfreq(4096, dt)
            rec["front_normal_load_last_1_s"] = {"min_N": float(zf[last].min()), "max_N": float(zf[last].max()),
                                                 "peak_above_5_hz": float(freq[1 + np.argmax(spec[1:])])}
    return rec


def _variant(spec: dict, normal_load: str) -> tuple[str, float, dict]:
    return (spec.get("normal_load") or normal_load, float(spec.get("factor", 1.0)), dict(spec.get("options", {})))


def cycle_duration_s(speed_m_s: float, duration_s: float | None = None) -> float:
    """The constant-speed run length at `speed_m_s`: `duration_s` if given, else `CYCLE_DURATIONS_S`."""
    if duration_s is not None:
        return float(duration_s)
    for v, d in CYCLE_DURATIONS_S.items():
        if abs(v - speed_m_s) < 1e-9:
            return d
    return DEFAULT_CYCLE_DURATION_S


def settled_change(short: dict, long: dict) -> float | None:
    """Largest relative change of the amplitudes from `short` to `long` (two runs of one model from the
    same start), or None if the regime changed."""
    if short["regime"] != long["regime"]:
        return None
    changes = [abs(long["amplitudes"][k] / short["amplitudes"][k] - 1) for k in AMPLITUDES
               if short["amplitudes"].get(k) and long["amplitudes"].get(k) is not None]
    return max(changes, default=0.0)


def compare_cycles(bike, speeds=DEFAULT_SPEEDS_M_S, duration_s: float | None = None,
                   normal_load: str = DEFAULT_NORMAL_LOAD, variants: dict | None = None,
                   perturbation: dict | None = None, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Per speed: the reduced and the multibody run from the same kick, and the isolation `variants`
    (default `VARIANTS`; a variant with scaled tyre saturation has its own, scaled, reduced run). Each
    run lasts `cycle_duration_s(v, duration_s)`; the reduced model is also run twice as long, to show
    that the compared state is settled (`reduced_settled_change`, None if the regime changed)."""
    from bikes.multibody import MultibodyBicycle
    from bikes.reduced import ReducedBicycle

    variants = VARIANTS if variants is None else variants
    kick = PERTURBATION if perturbation is None else perturbation
    out = []
    for v in speeds:
        v = float(v)
        T = cycle_duration_s(v, duration_s)
        _say(progress, f"cycles, {v} m/s: {T:g} s of both models ({normal_load} loads)")
        reduced = run_record(ReducedBicycle(bike), v, T, common_initial(kick))
        longer = run_record(ReducedBicycle(bike), v, 2 * T, common_initial(kick))
        entry = {"speed_m_s": v, "duration_s": T, "reduced": reduced,
                 "reduced_settled_change": settled_change(reduced, longer),
                 "multibody": run_record(MultibodyBicycle(bike, contact="tyre", normal_load=normal_load), v,
                                         T, common_initial(kick)),
                 "variants": {}}
        scaled_reduced = {}
        for label, spec in variants.items():
            load, factor, options = _variant(spec, normal_load)
            _say(progress, f"cycles, {v} m/s: {label}")
            b = saturation_scaled(bike, factor)
            ini = common_initial({k: x * factor for k, x in kick.items()})
            if factor != 1.0 and factor not in scaled_reduced:
                scaled_reduced[factor] = run_record(ReducedBicycle(b), v, T, ini, factor=factor)
            entry["variants"][label] = {
                "normal_load": load, "tyre_saturation_factor": factor, "options": options,
                "reduced": entry["reduced"] if factor == 1.0 else scaled_reduced[factor],
                "multibody": run_record(MultibodyBicycle(b, contact="tyre", normal_load=load), v, T, ini,
                                        factor=factor, **options)}
        out.append(entry)
    return out


def _cycle_values(rec: dict) -> dict:
    """{quantity: value} of one run for the rows (None where the run has no limit cycle)."""
    cycle = rec["regime"] != DIVERGING
    vals = {"regime": rec["regime"],
            "weave frequency": rec["weave_frequency_hz"] if cycle else None,
            "wobble frequency": rec["wobble_frequency_hz"] if cycle else None}
    for k in AMPLITUDES:
        vals[k] = rec["amplitudes"].get(k) if cycle else None
    return vals


_CYCLE_UNITS = {"weave frequency": "Hz", "wobble frequency": "Hz", "steer_deg": "deg", "beta_deg": "deg",
                "roll_rate_deg_s": "deg/s", "yaw_rate_deg_s": "deg/s"}


def _run_note(rec: dict) -> str:
    if rec["status"] == "completed":
        return rec["regime"]
    when = f" at {rec['fall_time_s']:.2f} s" if rec.get("fall_time_s") is not None else ""
    message = rec["message"].split(": ", 1)[1] if rec["message"].startswith("fell at") else rec["message"]
    extra = f", max |roll| {rec['max_abs_roll_deg']:.1f} deg" if "max_abs_roll_deg" in rec else ""
    last = rec.get("front_normal_load_last_1_s")
    if last is not None and "lifts off" in message:
        extra += (f", front load over the last 1 s {last['min_N']:.0f} ... {last['max_N']:.0f} N, "
                  f"its content above 5 Hz peaks at {last['peak_above_5_hz']:.1f} Hz")
    return f"{rec['status']}{when} ({message}{extra})"


def _cycle_rows(cycles: list[dict]) -> list[Row]:
    rows = []
    for entry in cycles:
        v = entry["speed_m_s"]
        red, mb = _cycle_values(entry["reduced"]), _cycle_values(entry["multibody"])
        var = {label: (_cycle_values(x["reduced"]), _cycle_values(x["multibody"]), x["multibody"])
               for label, x in entry["variants"].items()}

        def reason(q, kind, tol):
            parts = []
            if entry["multibody"]["regime"] == DIVERGING:
                parts.append(f"multibody {_run_note(entry['multibody'])}")
            if entry["reduced"]["regime"] == DIVERGING:
                parts.append(f"reduced {_run_note(entry['reduced'])}")
            g_r, g_m = entry["reduced"]["weave_growth_10_35_s_1_s"], entry["multibody"]["weave_growth_10_35_s_1_s"]
            if q == "regime" and g_r is not None and g_m is not None:
                parts.append(f"weave envelope growth 10-35 s: reduced {g_r:.4f}, multibody {g_m:.4f} 1/s")
            for label, (vr, vm, recm) in var.items():
                if q == "regime":
                    g = recm["weave_growth_10_35_s_1_s"]
                    parts.append(f"{label}: multibody {_run_note(recm)}, reduced {vr['regime']}"
                                 + (f", multibody weave growth {g:.4f} 1/s" if g is not None else ""))
                elif vm[q] is None:
                    parts.append(f"{label}: multibody {_run_note(recm)}")
                elif _is_number(vr[q]) and _is_number(vm[q]):
                    d = vm[q] - vr[q]
                    parts.append(f"{label}: {_fmt(vm[q])} vs {_fmt(vr[q])} ({_pct(d / abs(vr[q]))}, "
                                 f"{_judge(vr[q], vm[q], tol, kind)})")
                else:
                    parts.append(f"{label}: multibody {_run_note(recm)}")
            return "; ".join(parts)

        r = Row("regime", v, "", red["regime"], mb["regime"], None, "equal")
        r.verdict = HOLDS if red["regime"] == mb["regime"] else DIFFERS
        change = entry["reduced_settled_change"]
        details = reason("regime", "equal", None)
        r.reason = (f"{entry['duration_s']:g} s runs; reduced run twice as long: "
                    + ("regime changes (not settled)" if change is None else f"amplitudes change by {100 * change:.1f} %")
                    + (f" (more than {100 * SETTLED_TOLERANCE:g} %: not settled)"
                       if change is not None and change > SETTLED_TOLERANCE else "")
                    + ("; " + details if details else ""))
        rows.append(r)
        for q, unit in _CYCLE_UNITS.items():
            tol = TOLERANCES["frequency"] if unit == "Hz" else TOLERANCES["amplitude"]
            if red[q] is None and mb[q] is None and q.endswith("frequency"):
                continue  # neither model has that component
            label = f"cycle {q}" if unit == "Hz" else f"cycle amplitude {q}"
            r = Row(label, v, unit, red[q], mb[q], tol)
            if red[q] is None:
                r.verdict = NA
                r.reason = ("no limit cycle in the reduced model: " + _run_note(entry["reduced"])
                            if red["regime"] == DIVERGING else "no such component in the reduced model")
            elif mb[q] is None:
                r.verdict = DIFFERS
                r.reason = "no limit cycle in the multibody (see the regime row)"
            else:
                r.verdict = _judge(red[q], mb[q], tol)
                r.reason = reason(q, "relative", tol) if r.verdict == DIFFERS else ""
            rows.append(r)
    return rows


# ---- 3. wobble onset on a ramp ---------------------------------------------------------------------
def wobble_onset(result, profile, threshold_deg: float = ONSET_THRESHOLD_DEG, skip_s: float = 1.0) -> dict:
    """Speed and time at which the wobble-band steer envelope, after its minimum past `skip_s` (the
    decay of the initial kick), first exceeds `threshold_deg`; None if it never does."""
    t = result.t_s
    out = {"threshold_deg": threshold_deg, "onset_speed_m_s": None, "onset_time_s": None,
           "status": result.status, "fall_time_s": result.fall_time_s, "message": result.message}
    if t.size < 400:
        return out
    env = np.degrees(_envelope(t, result.steer_rad, ONSET_BAND_HZ))
    late = np.flatnonzero(t >= skip_s)
    i_min = late[np.argmin(env[late])]
    out["minimum_envelope_deg"] = float(env[i_min])
    out["minimum_speed_m_s"] = float(profile.speed_m_s(t[i_min]))
    above = np.flatnonzero(env[i_min:] > threshold_deg)
    if above.size:
        i = i_min + above[0]
        # linear interpolation between the samples around the crossing
        i0 = max(i - 1, 0)
        f = (threshold_deg - env[i0]) / (env[i] - env[i0]) if env[i] != env[i0] else 1.0
        tc = float(t[i0] + f * (t[i] - t[i0]))
        out["onset_time_s"] = tc
        out["onset_speed_m_s"] = float(profile.speed_m_s(tc))
        end = getattr(profile, "t_start_s", 0.0) + getattr(profile, "duration_s", math.inf)
        out["after_ramp_end"] = bool(tc > end)
    return out


def reduced_with_loads(bike, normal_loads_N: tuple[float, float]):
    """The reduced model with its tyres' normal loads (rear, front) replaced (e.g. the load transfer
    of an acceleration, which the constant-speed reduced model leaves out)."""
    import dataclasses

    from bikes.reduced import ReducedBicycle

    model = ReducedBicycle(bike)
    model.matrices = dataclasses.replace(model.matrices, normal_loads_N=tuple(float(x) for x in normal_loads_N))
    return model


def compare_onset(bike, ramp: LinearRamp = DEFAULT_RAMP, normal_load: str = DEFAULT_NORMAL_LOAD, isolate: bool = True,
                  thresholds_deg=(0.25, ONSET_THRESHOLD_DEG, 1.0), perturbation: dict | None = None,
                  progress: Callable[[str], None] | None = None) -> dict:
    """Both models through `ramp` (+ `RAMP_HOLD_S` at its end) from the same kick; onset speeds at each
    threshold. With `isolate`: the static-load multibody; the reduced model with the normal loads the
    multibody has during the ramp (mean over its middle: the longitudinal load transfer of the
    acceleration); and reduced, multibody and static-load multibody from a `ONSET_SMALL_KICK` times
    smaller kick with the thresholds as much smaller (a small weave through the onset)."""
    from bikes.multibody import MultibodyBicycle
    from bikes.reduced import ReducedBicycle

    kick = PERTURBATION if perturbation is None else perturbation
    duration = ramp.t_start_s + ramp.duration_s + RAMP_HOLD_S
    out = {"ramp": {"start_m_s": ramp.start_m_s, "end_m_s": ramp.end_m_s, "rate_m_s2": ramp.rate_m_s2,
                    "hold_s": RAMP_HOLD_S}, "band_hz": list(ONSET_BAND_HZ), "runs": {}}

    def run(key, model, scale=1.0):
        _say(progress, f"ramp {ramp.start_m_s:g} -> {ramp.end_m_s:g} m/s at {ramp.rate_m_s2:g} m/s^2: {key}")
        t0 = time.perf_counter()
        res = model.simulate(ramp, duration, initial=common_initial({k: x * scale for k, x in kick.items()}),
                             output_step_s=0.005)
        mid = (res.t_s >= ramp.t_start_s + 0.25 * ramp.duration_s) & (res.t_s <= ramp.t_start_s + 0.75 * ramp.duration_s)
        out["runs"][key] = {"wall_time_s": time.perf_counter() - t0, "kick_scale": scale,
                            "onsets": [wobble_onset(res, ramp, th * scale) for th in thresholds_deg],
                            "mean_normal_loads_mid_ramp_N": ([float(res.Fz_rear_N[mid].mean()),
                                                              float(res.Fz_front_N[mid].mean())]
                                                             if mid.any() else None)}
        return out["runs"][key]

    run("reduced", ReducedBicycle(bike))
    mb = run("multibody", MultibodyBicycle(bike, contact="tyre", normal_load=normal_load))
    if isolate:
        static = MultibodyBicycle(bike, contact="tyre", normal_load="static")
        if normal_load != "static":
            run("multibody, static loads", static)
        loads = mb["mean_normal_loads_mid_ramp_N"]
        if loads is not None:
            run("reduced, multibody's ramp loads", reduced_with_loads(bike, loads))
        f = ONSET_SMALL_KICK
        run(f"reduced, kick x{f:g}", ReducedBicycle(bike), f)
        run(f"multibody, kick x{f:g}", MultibodyBicycle(bike, contact="tyre", normal_load=normal_load), f)
        if normal_load != "static":
            run(f"multibody, static loads, kick x{f:g}", static, f)
    return out


def _onset_rows(onset: dict) -> list[Row]:
    runs = onset["runs"]

    def at(key, th):
        return next((o for o in runs[key]["onsets"] if abs(o["threshold_deg"] - th) < 1e-12), None)

    red, mb = at("reduced", ONSET_THRESHOLD_DEG), at("multibody", ONSET_THRESHOLD_DEG)
    r = Row(f"wobble onset speed on the ramp (steer envelope > {ONSET_THRESHOLD_DEG:g} deg)", None, "m/s",
            red["onset_speed_m_s"], mb["onset_speed_m_s"], TOLERANCES["onset_m_s"], "absolute")
    r.verdict = _judge(r.reduced, r.multibody, r.tolerance, "absolute")
    if red["onset_speed_m_s"] is not None and mb["onset_speed_m_s"] is None:
        r.verdict = DIFFERS
    parts = []
    for key in runs:
        ons = ", ".join(f"{o['threshold_deg']:g} deg: {_fmt(o['onset_speed_m_s'])}"
                        + (f" (at {o['onset_time_s']:.1f} s, in the hold)" if o.get("after_ramp_end") else "")
                        for o in runs[key]["onsets"])
        o = runs[key]["onsets"][0]
        end = "" if o["status"] == "completed" else f"; {o['status']} at {o['fall_time_s']:.2f} s"
        loads = runs[key].get("mean_normal_loads_mid_ramp_N")
        if key.startswith("multibody") and loads is not None and "static" not in key:
            end += f"; normal loads mid-ramp {loads[0]:.1f} / {loads[1]:.1f} N (rear / front)"
        parts.append(f"{key}: {ons}{end}")
    r.reason = "; ".join(parts)
    return [r]


# ---- the whole comparison --------------------------------------------------------------------------
@dataclass
class Comparison:
    """The cross-check: per-part records, the table of rows, settings and run time."""

    bike: str
    settings: dict
    linear: list = field(default_factory=list)
    cycles: list = field(default_factory=list)
    onset: dict | None = None
    rows: list = field(default_factory=list)
    run_time_s: float = 0.0

    def row(self, quantity: str, speed_m_s: float | None = None) -> Row:
        for r in self.rows:
            if r.quantity == quantity and (speed_m_s is None or (r.speed_m_s is not None
                                                                 and abs(r.speed_m_s - speed_m_s) < 1e-9)):
                return r
        raise KeyError(f"no row {quantity!r} at {speed_m_s} m/s; rows: {sorted({r.quantity for r in self.rows})}")

    @property
    def verdicts(self) -> dict:
        out = {HOLDS: 0, DIFFERS: 0, NA: 0}
        for r in self.rows:
            out[r.verdict] += 1
        return out

    def to_dict(self) -> dict:
        return _jsonable({"bike": self.bike, "settings": self.settings, "tolerances": TOLERANCES,
                          "rows": [r.to_dict() for r in self.rows], "verdicts": self.verdicts,
                          "linear": self.linear, "cycles": self.cycles, "onset": self.onset,
                          "run_time_s": self.run_time_s})

    def table(self, reasons: bool = True) -> str:
        """Markdown table of the rows (reduced | multibody | difference | tolerance | verdict)."""
        lines = ["| quantity | v [m/s] | reduced | multibody | difference | tolerance | verdict |",
                 "|---|---|---|---|---|---|---|"]
        notes = []
        for r in self.rows:
            diff, tol = r.difference_and_tolerance()
            unit = f" [{r.unit}]" if r.unit else ""
            lines.append(f"| {r.quantity}{unit} | {_fmt(r.speed_m_s)} | {_fmt(r.reduced, 5)} | {_fmt(r.multibody, 5)} "
                         f"| {diff} | {tol} | {r.verdict} |")
            if reasons and r.reason and (r.verdict != HOLDS or r.quantity == "regime"
                                         or r.quantity.startswith("small-amplitude")):
                notes.append(f"- {r.quantity}{'' if r.speed_m_s is None else f' at {r.speed_m_s:g} m/s'}: {r.reason}")
        return "\n".join(lines + ([""] + notes if notes else []))


def compare_models(bike, speeds=DEFAULT_SPEEDS_M_S, duration_s: float | None = None,
                   normal_load: str = DEFAULT_NORMAL_LOAD,
                   ramp: LinearRamp | None = DEFAULT_RAMP, parts=("linear", "cycles", "onset"), isolate: bool = True,
                   progress: Callable[[str], None] | None = None) -> Comparison:
    """Cross-check the multibody bicycle (tyre contact, `normal_load`) against the reduced model at
    `speeds` (see the module docstring). `parts`: any of "linear", "cycles", "onset"; `isolate`: add
    the isolation runs (`VARIANTS`, static-load and smaller-kick identification). `duration_s`: each
    constant-speed run (the reduced model needs ~150 s to settle at 14.1 m/s)."""
    parts = tuple(parts)
    bad = set(parts) - {"linear", "cycles", "onset"}
    if bad:
        raise ValueError(f"unknown parts {sorted(bad)}; choose from linear, cycles, onset")
    speeds = tuple(float(v) for v in speeds)
    if not speeds or min(speeds) <= 0 or not all(math.isfinite(v) for v in speeds):
        raise ValueError(f"speeds must be finite and > 0 m/s, got {speeds}")
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s >= 10.0):
        raise ValueError(f"duration_s must be >= 10 s (a steady window for the regime), got {duration_s!r}")
    started = time.perf_counter()
    variants = VARIANTS if isolate else {}
    cmp = Comparison(bike=bike.name, settings={
        "speeds_m_s": list(speeds), "duration_s": {v: cycle_duration_s(v, duration_s) for v in speeds},
        "normal_load": normal_load, "parts": list(parts),
        "isolate": isolate, "perturbation": PERTURBATION, "linear_kick": LINEAR_KICK,
        "variants": variants,
        "ramp": None if ramp is None else {"start_m_s": ramp.start_m_s, "end_m_s": ramp.end_m_s,
                                           "rate_m_s2": ramp.rate_m_s2},
        "k_beta_Nm_rad": bike.frame_twist.stiffness_Nm_rad})
    if "linear" in parts:
        cmp.linear = compare_linear(bike, speeds, normal_load=normal_load, isolate=isolate, progress=progress)
        cmp.rows += _linear_rows(cmp.linear)
    if "cycles" in parts:
        cmp.cycles = compare_cycles(bike, speeds, duration_s, normal_load=normal_load, variants=variants,
                                    progress=progress)
        cmp.rows += _cycle_rows(cmp.cycles)
    if "onset" in parts and ramp is not None:
        cmp.onset = compare_onset(bike, ramp, normal_load=normal_load, isolate=isolate, progress=progress)
        cmp.rows += _onset_rows(cmp.onset)
    cmp.run_time_s = time.perf_counter() - started
    return cmp


def _say(progress, text):
    if progress is not None:
        progress(text)


__all__ = ["AMPLITUDES", "Comparison", "DEFAULT_RAMP", "LINEAR_KICK", "PERTURBATION", "Row", "TOLERANCES",
           "VARIANTS", "common_initial", "compare_cycles", "compare_linear", "compare_models",
           "compare_onset", "decay_time_s", "reduced_with_loads", "identify_weave_wobble", "reduced_modes", "run_record", "saturation_scaled",
           "weave_envelope_growth", "wobble_onset"]
