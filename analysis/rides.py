"""Rides: wobble onset analysis of a ride (paper Figure 9 analogue) and the hysteresis study.

Onset analysis (`detect_wobble`). The lateral acceleration is band-passed around the wobble
frequency (4th-order Butterworth, zero-phase `sosfiltfilt`, default 4-15 Hz: above weave, ~1 Hz,
and below the tyre-lag and structural modes) and its amplitude envelope taken as the modulus of
the analytic signal (`scipy.signal.hilbert`). A wobble episode is a stretch where the envelope
exceeds `threshold_g` for at least `min_duration_s` (gaps shorter than that are bridged, so a
single beat of a quasi-periodic torus does not split an episode; shorter bursts, e.g. the response
to one road kick, are ignored). Crossings within one period of the band's lower edge from either
end of the record are edge effects of the filter and the Hilbert transform: an episode starting
there counts as on from before the record, one ending there as still on at its end. Crossing times are interpolated linearly between samples; speeds
are read from the speed trace at those times. The dominant frequency is the peak of the Hann-
windowed spectrum of the band-passed signal over the episode (parabolic refinement).

Hysteresis study (`hysteresis_study`). For each acceleration a, a ramp from a speed where straight
running is stable through the wobble onset to a speed where the bicycle wobbles, a hold there, and
a ramp back at the same rate (`scenarios.profiles.there_and_back`), with random road kicks
(`scenarios.ride.Kicks`) so that the stable state sits at a noise floor rather than at an
arbitrarily small amplitude. The onset speed (envelope crossing the threshold upwards on the
approach) and the disappearance speed (crossing downwards on the return) give the loop width
(positive when the wobble region is entered later than it is left, as in the paper's Figure 9).

Why the loop should shrink with a if it is a delay. Near a Hopf point the wobble amplitude obeys,
to first order, A' = sigma(v) A with sigma ~ s (v - v_H) on the unstable side. Ramping at a from
v_H, A grows as exp(s a t^2 / 2) from the noise floor A0, so it reaches the threshold A_th after
a speed excess  dv = sqrt(2 a ln(A_th / A0) / s)  -> 0 as a -> 0 (the loop width scales like
sqrt(a)). A bistable (subcritical) onset instead keeps a finite loop at a -> 0. The study fits
width = w0 + C sqrt(a) and a log-log exponent, and concludes from the numbers (see
`HysteresisResult.conclusion`). On a supercritical Hopf the cycle amplitude is c sqrt(|v - v_H|),
so a threshold A_th itself is reached only at |v - v_H| = (A_th / c)^2: a static offset shared by
onset and disappearance that does not widen the loop but shifts both speeds from v_H.

Wobble born in a Neimark-Sacker bifurcation (the paper's racing bicycle, docs/hysteresis.md).
There the wobble amplitude grows on a torus from v_NSwe to v_NSwo, and an absolute threshold has
no fixed meaning. The study then uses a relative criterion (`onset_fraction`): wobble is on while
the envelope >= f x the amplitude of the wobble limit cycle at the current speed
(`wobble_cycle_reference`, continued from the wobble Hopf point), i.e. the ride is within
(1 - f) of the wobble cycle, and the cycle's NS point v_NSwo is the reference speed. Beyond the
ramps, `quasi_static_check` runs constant speeds across the slowest loop from both of its sides:
a loop that stays open at a -> 0 needs two attractors at one speed. The a -> 0 limits of onset,
disappearance and width come from `power_law_limit`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from analysis.plots import new_figure, save_png

from scenarios.profiles import there_and_back
from scenarios.ride import Kicks, simulate_ride
from scenarios.scenario import (DEFAULT_BAND_HZ, DEFAULT_MIN_DURATION_S, DEFAULT_THRESHOLD_G, AnalysisOptions,
                                Scenario, load_scenario)
from scenarios.sensors import ImuSignals, imu_signals

# The hysteresis study's defaults: a low threshold (see the module doc: on a supercritical Hopf the
# threshold shifts both speeds by (A_th / c)^2) above the floor of the default kicks (~0.01 g).
STUDY_THRESHOLD_G = 0.2
STUDY_KICKS = Kicks(std=0.01, interval_s=0.25, state="steer_rate_rad_s", seed=1)
DEFAULT_ACCELERATIONS_M_S2 = (0.05, 0.1, 0.2, 0.5, 1.0)


# ======================================================================================
# Onset analysis
# ======================================================================================

def band_envelope(t_s, signal, band_hz=DEFAULT_BAND_HZ, order: int = 4):
    """(band-passed signal, Hilbert envelope) of `signal` sampled at `t_s` (uniform)."""
    from scipy.signal import butter, hilbert, sosfiltfilt

    t = np.asarray(t_s, float)
    x = np.asarray(signal, float)
    if t.size < 32 or x.shape != t.shape:
        raise ValueError(f"onset analysis needs >= 32 samples of a signal shaped like t_s, got {x.shape} and {t.shape}")
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    lo, hi = band_hz
    if not (0 < lo < hi < 0.5 * fs):
        raise ValueError(f"band_hz must satisfy 0 < low < high < Nyquist = {0.5 * fs:g} Hz, got {tuple(band_hz)}")
    sos = butter(order, [lo, hi], btype="bandpass", fs=fs, output="sos")
    y = sosfiltfilt(sos, x - x.mean())
    return y, np.abs(hilbert(y))


@dataclass(frozen=True)
class WobbleEpisode:
    """A stretch of wobble: envelope above the threshold from t_start_s to t_end_s (None: still on
    when the record ends; `started_before_record` when already on at its start)."""

    t_start_s: float
    t_end_s: float | None
    speed_start_m_s: float
    speed_end_m_s: float | None
    peak_g: float
    frequency_hz: float | None
    started_before_record: bool = False

    @property
    def duration_s(self) -> float | None:
        return None if self.t_end_s is None else self.t_end_s - self.t_start_s

    def to_dict(self) -> dict:
        return {k: (None if v is None else (float(v) if isinstance(v, (float, np.floating)) else v))
                for k, v in dataclasses.asdict(self).items()} | {"duration_s": self.duration_s}


@dataclass
class OnsetAnalysis:
    """Wobble episodes of a ride, with the envelope they come from."""

    t_s: np.ndarray
    speed_m_s: np.ndarray | None
    band_passed_g: np.ndarray
    envelope_g: np.ndarray
    band_hz: tuple[float, float]
    threshold_g: float
    min_duration_s: float
    episodes: list[WobbleEpisode]
    fraction: float | None = None  # relative criterion: envelope >= fraction * reference_g
    reference_g: np.ndarray | None = None

    @property
    def wobbles(self) -> bool:
        return bool(self.episodes)

    @property
    def onset(self) -> WobbleEpisode | None:
        """The first episode that starts inside the record (None if none)."""
        return next((e for e in self.episodes if not e.started_before_record), None)

    @property
    def onset_time_s(self) -> float | None:
        return None if self.onset is None else self.onset.t_start_s

    @property
    def onset_speed_m_s(self) -> float | None:
        return None if self.onset is None else self.onset.speed_start_m_s

    @property
    def stop(self) -> WobbleEpisode | None:
        """The last episode that ends inside the record."""
        return next((e for e in reversed(self.episodes) if e.t_end_s is not None), None)

    @property
    def stop_time_s(self) -> float | None:
        return None if self.stop is None else self.stop.t_end_s

    @property
    def stop_speed_m_s(self) -> float | None:
        return None if self.stop is None else self.stop.speed_end_m_s

    @property
    def dominant_frequency_hz(self) -> float | None:
        """Frequency of the longest episode (or of the whole band if there is none)."""
        if self.episodes:
            longest = max(self.episodes, key=lambda e: (e.t_end_s if e.t_end_s is not None else self.t_s[-1]) - e.t_start_s)
            return longest.frequency_hz
        return _peak_frequency(self.t_s, self.band_passed_g, self.band_hz)

    @property
    def peak_g(self) -> float:
        return float(self.envelope_g.max()) if self.envelope_g.size else 0.0

    def to_dict(self) -> dict:
        return {"band_hz": list(self.band_hz), "threshold_g": None if self.fraction is not None else self.threshold_g,
                "fraction_of_reference": self.fraction, "min_duration_s": self.min_duration_s,
                "wobbles": self.wobbles, "onset_time_s": self.onset_time_s, "onset_speed_m_s": self.onset_speed_m_s,
                "stop_time_s": self.stop_time_s, "stop_speed_m_s": self.stop_speed_m_s,
                "dominant_frequency_hz": self.dominant_frequency_hz, "peak_envelope_g": self.peak_g,
                "episodes": [e.to_dict() for e in self.episodes]}


def _peak_frequency(t, y, band) -> float | None:
    if y.size < 32:
        return None
    dt = float(np.median(np.diff(t)))
    n = int(2 ** math.ceil(math.log2(max(y.size, 1) * 4)))  # zero padding: a finer grid for the peak search
    w = np.hanning(y.size)
    spec = np.abs(np.fft.rfft((y - y.mean()) * w, n))
    f = np.fft.rfftfreq(n, dt)
    sel = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if sel.size < 3 or spec[sel].max() <= 0:
        return None
    i = sel[int(np.argmax(spec[sel]))]
    if 0 < i < f.size - 1:
        a, b, c = np.log(spec[i - 1:i + 2] + 1e-300)
        den = a - 2 * b + c
        shift = 0.5 * (a - c) / den if den != 0 else 0.0
        return float(f[i] + shift * (f[1] - f[0]))
    return float(f[i])


def _crossing(t, e, i, thr):
    """Time where e crosses thr between samples i-1 and i (linear interpolation)."""
    if i <= 0:
        return float(t[0])
    e0, e1 = e[i - 1], e[i]
    if e1 == e0:
        return float(t[i])
    return float(t[i - 1] + (thr - e0) / (e1 - e0) * (t[i] - t[i - 1]))


def detect_wobble(t_s, lateral_acceleration_g, speed_m_s=None, threshold_g: float = DEFAULT_THRESHOLD_G,
                  band_hz=DEFAULT_BAND_HZ, min_duration_s: float = DEFAULT_MIN_DURATION_S, *,
                  reference_g=None, fraction: float | None = None) -> OnsetAnalysis:
    """Wobble episodes of a lateral-acceleration record (see the module doc). `speed_m_s` (same
    grid) gives the speeds at which episodes start and stop.

    Relative criterion: with `reference_g` (an amplitude per sample, shaped like `t_s`, e.g. the
    wobble cycle's lateral-acceleration amplitude at the current speed, `WobbleCycleReference`)
    and `fraction` in (0, 1], wobble is on while envelope >= fraction * reference_g (`threshold_g`
    is then ignored; the analysis records the fraction)."""
    opts = AnalysisOptions(threshold_g=threshold_g, band_hz=tuple(band_hz), min_duration_s=min_duration_s,
                           reference_speeds_m_s={})
    t = np.asarray(t_s, float)
    y, env = band_envelope(t, lateral_acceleration_g, opts.band_hz)
    v = None if speed_m_s is None else np.asarray(speed_m_s, float)
    if v is not None and v.shape != t.shape:
        raise ValueError(f"speed_m_s must be shaped like t_s {t.shape}, got {v.shape}")
    thr = opts.threshold_g
    level = env
    ref = None
    if (reference_g is None) != (fraction is None):
        raise ValueError("detect_wobble: give both reference_g and fraction (relative criterion) or neither")
    if reference_g is not None:
        if not (isinstance(fraction, (int, float)) and math.isfinite(fraction) and 0 < fraction <= 1):
            raise ValueError(f"fraction must lie in (0, 1], got {fraction!r}")
        ref = np.broadcast_to(np.asarray(reference_g, float), t.shape)
        if not np.all(np.isfinite(ref)) or ref.min() <= 0:
            raise ValueError("reference_g must be finite amplitudes > 0 g")
        level = env / ref
        thr = float(fraction)
    above = level > thr
    # runs of `above`
    d = np.diff(np.concatenate([[0], above.astype(np.int8), [0]]))
    starts = list(np.flatnonzero(d == 1))
    ends = list(np.flatnonzero(d == -1))  # first index below after the run
    runs = [[s, e] for s, e in zip(starts, ends)]
    merged: list[list[int]] = []
    for s, e in runs:  # bridge short gaps
        if merged and t[min(s, t.size - 1)] - t[merged[-1][1] - 1] < opts.min_duration_s:
            merged[-1][1] = e
        else:
            merged.append([s, e])
    episodes = []
    edge = 1.0 / opts.band_hz[0]  # filter and Hilbert edge effects: one period of the lowest band frequency
    for s, e in merged:
        t_on = _crossing(t, level, s, thr)
        t_off = None if e >= t.size else _crossing(t, level, e, thr)
        if t_off is not None and t_off > t[-1] - edge:
            t_off = None
        early = bool(s == 0 or t_on < t[0] + edge)
        if (t_off if t_off is not None else t[-1]) - t_on < opts.min_duration_s:
            continue
        seg = slice(s, e)
        freq = _peak_frequency(t[seg], y[seg], opts.band_hz)
        episodes.append(WobbleEpisode(
            t_start_s=t_on, t_end_s=t_off,
            speed_start_m_s=None if v is None else float(np.interp(t_on, t, v)),
            speed_end_m_s=None if (v is None or t_off is None) else float(np.interp(t_off, t, v)),
            peak_g=float(env[seg].max()), frequency_hz=freq, started_before_record=early))
    return OnsetAnalysis(t_s=t, speed_m_s=v, band_passed_g=y, envelope_g=env, band_hz=opts.band_hz,
                         threshold_g=opts.threshold_g if ref is None else math.nan,
                         min_duration_s=opts.min_duration_s, episodes=episodes,
                         fraction=None if ref is None else thr, reference_g=None if ref is None else np.array(ref))


def spectrogram(t_s, signal, window_s: float = 2.0, overlap: float = 0.9, max_hz: float | None = None):
    """(frequency_hz, time_s, amplitude) of `signal`: Hann windows of `window_s`, `overlap` fraction;
    amplitude spectrum (`scaling="spectrum"`, square-rooted: a sine of amplitude A reads ~A/sqrt(2))."""
    from scipy.signal import spectrogram as _spectrogram

    t = np.asarray(t_s, float)
    x = np.asarray(signal, float)
    dt = float(np.median(np.diff(t)))
    nper = max(16, min(x.size, int(round(window_s / dt))))
    f, tt, S = _spectrogram(x - x.mean(), fs=1.0 / dt, window="hann", nperseg=nper,
                            noverlap=int(overlap * nper), scaling="spectrum", mode="psd")
    amp = np.sqrt(S)
    if max_hz is not None:
        keep = f <= max_hz
        f, amp = f[keep], amp[keep]
    return f, tt + t[0], amp


# ======================================================================================
# A ride
# ======================================================================================

@dataclass
class RideResult:
    """A simulated scenario: the simulation, what the IMU measured, and the wobble onset analysis."""

    scenario: Scenario
    model_kind: str
    simulation: Any  # bikes.result.SimulationResult
    signals: ImuSignals
    onset: OnsetAnalysis
    reference_speeds_m_s: dict

    def summary(self) -> str:
        o = self.onset
        head = f"{self.scenario.name} ({self.model_kind}): {self.simulation.summary()}"
        if not o.wobbles:
            return head + f"; no wobble above {o.threshold_g:g} g (peak envelope {o.peak_g:.3g} g)"
        parts = [head]
        for e in o.episodes:
            start = "before the record" if e.started_before_record else f"t = {e.t_start_s:.2f} s at {e.speed_start_m_s:.2f} m/s"
            end = "still on at the end" if e.t_end_s is None else f"t = {e.t_end_s:.2f} s at {e.speed_end_m_s:.2f} m/s"
            freq = "" if e.frequency_hz is None else f", {e.frequency_hz:.2f} Hz"
            parts.append(f"  wobble from {start} to {end}; peak {e.peak_g:.2f} g{freq}")
        return "\n".join(parts)

    def to_dict(self) -> dict:
        sim = self.simulation
        return {"scenario": self.scenario.name, "origin": self.scenario.origin, "model": sim.model,
                "model_kind": self.model_kind, "status": sim.status, "message": sim.message,
                "fall_time_s": sim.fall_time_s, "duration_s": float(sim.t_s[-1]) if sim.t_s.size else 0.0,
                "speed_range_m_s": [float(np.min(sim.speed_m_s)), float(np.max(sim.speed_m_s))],
                "sensor": self.signals.position, "signals": self.signals.to_dict(),
                "onset": self.onset.to_dict(), "reference_speeds_m_s": dict(self.reference_speeds_m_s),
                "max_abs_lateral_acceleration_g": float(np.max(np.abs(self.signals.lateral_acceleration_g)))}


def run_scenario(scenario, model_kind: str = "reduced", reference_speeds_m_s: dict | None = None,
                 threshold_g: float | None = None) -> RideResult:
    """Simulate `scenario` (a Scenario, a shipped name or a TOML path) with the model `model_kind`
    ("reduced" or "multibody"), measure it with the scenario's IMU, and find the wobble episodes.
    `reference_speeds_m_s` (label -> m/s, e.g. v_NS from the continuation engine) overrides the
    scenario's (default: the paper's v_NSwo = 14.23, v_NSwe = 14.11 m/s, labelled as the paper's)."""
    sc = load_scenario(scenario)
    bike = sc.load_bike()
    model = sc.make_model(model_kind, bike)
    res = simulate_ride(model, sc.profile, sc.duration_s, initial=sc.initial, kicks=sc.disturbance,
                        output_step_s=sc.output_step_s)
    # The model is built with the IMU point, so the shift below is zero; it matters only for a
    # model that cannot take a sensor (then its own sensor, or the bike's default, is shifted).
    model_sensor = getattr(model, "sensor", None) or getattr(getattr(model, "mech", None), "sensor", None)
    target = sc.sensor_for(bike)
    options = dataclasses.replace(sc.sensor, x_m=target.x_m, z_m=target.z_m)
    signals = imu_signals(res, options, model_sensor=model_sensor, bike=bike)
    if model_sensor is not None and (model_sensor.x_m, model_sensor.z_m) == (target.x_m, target.z_m):
        signals.position = res.sensor or signals.position
    ana = sc.analysis
    refs = dict(ana.reference_speeds_m_s if reference_speeds_m_s is None else reference_speeds_m_s)
    if res.t_s.size < 32:
        raise ValueError(f"scenario {sc.name!r}: the simulation ended after {res.t_s.size} samples "
                         f"({res.summary()}); nothing to analyse")
    onset = detect_wobble(signals.t_s, signals.lateral_acceleration_g, signals.speed_m_s,
                          threshold_g=ana.threshold_g if threshold_g is None else threshold_g,
                          band_hz=ana.band_hz, min_duration_s=ana.min_duration_s)
    return RideResult(scenario=sc, model_kind=model_kind, simulation=res, signals=signals, onset=onset,
                      reference_speeds_m_s=refs)


# ---- figures -----------------------------------------------------------------------------------

def plot_ride(ride: RideResult, path, title: str = "", max_hz: float = 20.0) -> Path:
    """Figure 9 analogue: (a) lateral acceleration with its wobble-band envelope and threshold,
    (b) spectrogram, (c) forward speed with the reference speeds (v_NS) as horizontal lines."""
    fig, ax = new_figure(3, 1, (9, 9), sharex=True)
    s, o = ride.signals, ride.onset
    a0, a1, a2 = ax[0, 0], ax[1, 0], ax[2, 0]
    a0.plot(s.t_s, s.lateral_acceleration_g, lw=0.5, color="0.3", label="lateral acceleration")
    a0.plot(o.t_s, o.envelope_g, lw=1.2, color="C3", label=f"envelope {o.band_hz[0]:g}-{o.band_hz[1]:g} Hz")
    a0.axhline(o.threshold_g, ls=":", color="C3", lw=1, label=f"threshold {o.threshold_g:g} g")
    for e in o.episodes:
        a0.axvspan(e.t_start_s, e.t_end_s if e.t_end_s is not None else s.t_s[-1], color="C3", alpha=0.08)
    a0.set(ylabel="lateral acc. [g]", title=title or f"{ride.scenario.name} ({ride.simulation.model}): "
           f"{'wobble' if o.wobbles else 'no wobble'}")
    a0.legend(loc="upper left", fontsize=8)
    if s.t_s.size > 64:
        f, tt, amp = spectrogram(s.t_s, s.lateral_acceleration_g, window_s=min(2.0, 0.25 * (s.t_s[-1] - s.t_s[0])),
                                 max_hz=max_hz)
        mesh = a1.pcolormesh(tt, f, 20 * np.log10(amp + 1e-6), shading="auto", cmap="magma")
        fig.colorbar(mesh, ax=a1, label="dB re 1 g")
    a1.set(ylabel="frequency [Hz]", ylim=(0, max_hz))
    a2.plot(s.t_s, s.speed_m_s, color="k", lw=1.2, label="speed")
    for k, (label, v) in enumerate(sorted(ride.reference_speeds_m_s.items(), key=lambda kv: -kv[1])):
        a2.axhline(v, ls="--", lw=1, color=f"C{k}", label=f"{label} = {v:g} m/s")
    for e in o.episodes:
        if not e.started_before_record:
            a2.plot([e.t_start_s], [e.speed_start_m_s], "v", color="C3")
        if e.t_end_s is not None:
            a2.plot([e.t_end_s], [e.speed_end_m_s], "^", color="C2")
    a2.set(xlabel="t [s]", ylabel="speed [m/s]")
    a2.legend(loc="best", fontsize=8)
    return save_png(fig, path)


# ======================================================================================
# Hysteresis study
# ======================================================================================

@dataclass
class WobbleCycleReference:
    """The wobble limit cycle of the reduced model, continued in speed from the wobble Hopf point of
    straight running (`analysis.continuation`, the settings of `analysis.calibration.nonlinear_points`).

    Per orbit: speed, the amplitude of the fundamental (first Fourier coefficient over one period) of
    the lateral acceleration at the model's IMU point, which is what the wobble-band envelope of a
    ride sitting on the cycle reads (the odd harmonics, 3 f ~ 23 Hz, are outside the band), its
    frequency and stability; the located NS and LPC points. `amplitude_at(v)` interpolates along the
    part of the branch that is monotone in speed from the Hopf point (held constant outside it)."""

    hopf_speed_m_s: float
    speeds_m_s: np.ndarray
    amplitude_g: np.ndarray
    frequency_hz: np.ndarray
    stable: np.ndarray
    ns_speeds_m_s: list
    lpc_speeds_m_s: list

    @property
    def ns_speed_m_s(self) -> float | None:
        """The NS point of the wobble cycle nearest the Hopf point (v_NSwo of the paper), or None."""
        return self.ns_speeds_m_s[0] if self.ns_speeds_m_s else None

    def amplitude_at(self, speed_m_s):
        return np.interp(np.asarray(speed_m_s, float), self.speeds_m_s, self.amplitude_g)

    def to_dict(self) -> dict:
        return {"hopf_speed_m_s": self.hopf_speed_m_s, "ns_speed_m_s": self.ns_speed_m_s,
                "ns_speeds_m_s": list(self.ns_speeds_m_s), "lpc_speeds_m_s": list(self.lpc_speeds_m_s),
                "speeds_m_s": self.speeds_m_s.tolist(), "amplitude_g": self.amplitude_g.tolist(),
                "frequency_hz": self.frequency_hz.tolist(), "stable": self.stable.tolist(),
                "note": "fundamental of the lateral acceleration on the continued wobble cycle"}


def wobble_cycle_reference(model, speeds=(2.0, 30.0), scan_step: float = 0.25) -> WobbleCycleReference:
    """Continue the wobble cycle of `model` (a `bikes.reduced.ReducedBicycle`) from the lowest wobble
    Hopf point of straight running in `speeds` and tabulate its lateral-acceleration amplitude."""
    from analysis.continuation import continue_cycles
    from analysis.stability import WOBBLE, labelled_hopf_points

    lo, hi = float(speeds[0]), float(speeds[1])
    hopf = next((h for h, mode in labelled_hopf_points(model, np.arange(lo, hi + 1e-9, scan_step))
                 if mode == WOBBLE), None)
    if hopf is None:
        raise ValueError(f"no wobble Hopf point of straight running in {lo:g}-{hi:g} m/s: no wobble cycle to refer to")
    branch = continue_cycles(model, hopf, bounds=(lo, hi), ntst=60, adapt_mesh=3, h_max=0.3, max_steps=250,
                             progress=False)
    n = 256
    tau = np.arange(n) / n
    v, amp, freq = [], [], []
    for k in range(len(branch)):
        c = branch.cycle(k)
        la = model.outputs(tau * c.period, c.evaluate(tau), np.full(n, c.parameter))["lateral_acceleration_g"]
        v.append(float(c.parameter))
        amp.append(2.0 * abs(np.fft.rfft(la)[1]) / n)
        freq.append(1.0 / float(c.period))
    v, amp, freq = np.array(v), np.array(amp), np.array(freq)
    stable = np.asarray(branch.stable, bool)
    # the part monotone in speed from the Hopf point (a fold of the cycle would make v multivalued)
    dv = np.diff(v)
    sign = np.sign(dv[np.flatnonzero(dv != 0)[0]]) if np.any(dv != 0) else 1.0
    bad = np.flatnonzero(sign * dv <= 0)
    end = bad[0] + 1 if bad.size else v.size
    keep = slice(0, end)
    order = np.argsort(v[keep])
    pick = lambda x: x[keep][order]  # noqa: E731
    ns = [float(sp.parameter) for sp in branch.special_points if sp.type == "NS" and sp.located]
    lpc = [float(sp.parameter) for sp in branch.special_points if sp.type == "LPC" and sp.located]
    return WobbleCycleReference(hopf_speed_m_s=float(hopf.parameter), speeds_m_s=pick(v), amplitude_g=pick(amp),
                                frequency_hz=pick(freq), stable=pick(stable), ns_speeds_m_s=ns, lpc_speeds_m_s=lpc)


@dataclass
class SweepRun:
    """One ramp there and back at `acceleration_m_s2`. Phases: approach | hold | return | end
    (the final hold at the start speed); a disappearance phase "fell" or "failed" when the ride
    did not complete, "never" when the wobble was still on at the end of the record.

    `width_m_s` only for a closed loop (onset on the approach, disappearance on the return);
    otherwise `width_lower_bound_m_s` when the wobble appeared during the hold (onset taken as
    the turn speed) and/or outlived the return ramp (disappearance taken as the end speed)."""

    acceleration_m_s2: float
    status: str
    onset_speed_m_s: float | None
    onset_time_s: float | None
    onset_phase: str | None
    disappearance_speed_m_s: float | None
    disappearance_time_s: float | None
    disappearance_phase: str | None
    width_m_s: float | None
    peak_g: float
    frequency_hz: float | None
    noise_floor_g: float | None
    predicted_onset_delay_m_s: float | None
    trace: dict = field(default_factory=dict, repr=False)  # decimated speed / envelope, for the plot
    width_lower_bound_m_s: float | None = None

    @property
    def closed(self) -> bool:
        return self.width_m_s is not None

    def to_dict(self) -> dict:
        d = {k: v for k, v in dataclasses.asdict(self).items() if k != "trace"}
        d["closed"] = self.closed
        return {k: (float(v) if isinstance(v, (np.floating,)) else v) for k, v in d.items()}


@dataclass
class HysteresisResult:
    bike: str
    overrides: dict
    direction: str  # "up": wobble above the onset speed; "down": wobble below it
    start_m_s: float
    turn_m_s: float
    hold_s: float
    threshold_g: float  # absolute criterion (nan with the relative one)
    band_hz: tuple[float, float]
    kicks: dict | None
    model: str
    hopf_speed_m_s: float | None
    hopf_frequency_hz: float | None
    growth_slope_per_m_s: float | None  # |d Re(lambda_wobble)/dv| at the Hopf point, 1/s per m/s
    runs: list[SweepRun]
    fit: dict
    shrinks: bool | None
    verdict: str  # "dynamic delay" | "residual loop" | "no trend" | "undetermined"
    conclusion: str
    onset_fraction: float | None = None  # relative criterion: envelope vs fraction x wobble-cycle amplitude
    reference: WobbleCycleReference | None = None
    quasi_static: list = field(default_factory=list)  # constant-speed runs from both sides (see quasi_static_check)
    loop_vanishes: bool | None = None  # the paper's open question: does the loop vanish as a -> 0?
    settle_s: float = 5.0
    hold_end_s: float = 3.0

    @property
    def reference_speed_m_s(self) -> float | None:
        """v_NSwo of the continuation (relative criterion), else the wobble Hopf speed."""
        if self.reference is not None and self.reference.ns_speed_m_s is not None:
            return self.reference.ns_speed_m_s
        return self.hopf_speed_m_s

    @property
    def criterion(self) -> str:
        if self.onset_fraction is not None:
            return f"wobble-band envelope >= {self.onset_fraction:g} x the wobble cycle's lateral-acceleration amplitude"
        return f"wobble-band envelope >= {self.threshold_g:g} g"

    def to_dict(self) -> dict:
        return {"bike": self.bike, "overrides": dict(self.overrides), "direction": self.direction,
                "start_m_s": self.start_m_s, "turn_m_s": self.turn_m_s, "hold_s": self.hold_s,
                "settle_s": self.settle_s, "hold_end_s": self.hold_end_s,
                "threshold_g": None if self.onset_fraction is not None else self.threshold_g,
                "onset_fraction": self.onset_fraction, "criterion": self.criterion,
                "band_hz": list(self.band_hz), "kicks": self.kicks,
                "model": self.model, "hopf_speed_m_s": self.hopf_speed_m_s, "hopf_frequency_hz": self.hopf_frequency_hz,
                "growth_slope_per_m_s": self.growth_slope_per_m_s,
                "ns_wobble_m_s": None if self.reference is None else self.reference.ns_speed_m_s,
                "reference_speed_m_s": self.reference_speed_m_s,
                "wobble_cycle": None if self.reference is None else self.reference.to_dict(),
                "runs": [r.to_dict() for r in self.runs], "fit": self.fit, "quasi_static": self.quasi_static,
                "shrinks": self.shrinks, "loop_vanishes": self.loop_vanishes, "verdict": self.verdict,
                "conclusion": self.conclusion}

    def table(self) -> str:
        def f(x, fmt="{:.3f}"):
            return "-" if x is None else fmt.format(x)

        head = (f"{'a [m/s^2]':>10} {'status':>9} {'onset [m/s]':>12} {'(phase)':>9} {'gone [m/s]':>11} {'(phase)':>9} "
                f"{'width [m/s]':>12} {'width >=':>9} {'pred. delay':>12} {'peak [g]':>9} {'f [Hz]':>7}")
        lines = [head, "-" * len(head)]
        for r in self.runs:
            lines.append(f"{r.acceleration_m_s2:>10.3g} {r.status:>9} {f(r.onset_speed_m_s):>12} {r.onset_phase or '-':>9} "
                         f"{f(r.disappearance_speed_m_s):>11} {r.disappearance_phase or '-':>9} {f(r.width_m_s):>12} "
                         f"{f(r.width_lower_bound_m_s):>9} {f(r.predicted_onset_delay_m_s):>12} {r.peak_g:>9.2f} "
                         f"{f(r.frequency_hz, '{:.2f}'):>7}")
        return "\n".join(lines)

    def quasi_static_table(self) -> str:
        if not self.quasi_static:
            return ""
        unit = "x cycle" if self.onset_fraction is not None else "g"
        head = f"{'v [m/s]':>8} {'from below [' + unit + ']':>20} {'from above [' + unit + ']':>20} {'same state':>11}"
        lines = [head, "-" * len(head)]
        for q in self.quasi_static:
            lines.append(f"{q['speed_m_s']:>8.3f} {q['level_from_below']:>20.3f} {q['level_from_above']:>20.3f} "
                         f"{str(q['same_state']):>11}")
        return "\n".join(lines)


def _wobble_hopf(model, lo: float, hi: float):
    """(speed, frequency, stable_above, slope) of the lowest wobble Hopf point in [lo, hi], or None."""
    from analysis.stability import REDUCED_ANGLES, WOBBLE, hopf_points

    speeds = np.arange(max(lo, 0.5), hi + 1e-9, 0.1)
    pts = [p for p in hopf_points(model.straight_running_jacobian, speeds, REDUCED_ANGLES) if p.mode == WOBBLE]
    if not pts:
        return None
    p = pts[0]
    lam0 = complex(0.0, 2 * math.pi * p.frequency_hz)

    def re_at(v):
        w = model.eigenvalues(v)
        return w[np.argmin(np.abs(w - lam0))].real

    h = 0.02
    slope = abs(re_at(p.speed_m_s + h) - re_at(p.speed_m_s - h)) / (2 * h)
    return p.speed_m_s, p.frequency_hz, p.stable_above, slope


def _phase(t, knots):
    t_turn, t_hold_end, t_back = knots
    if t < t_turn:
        return "approach"
    if t < t_hold_end:
        return "hold"
    if t <= t_back:
        return "return"
    return "end"


def _analyse_sweep_run(res, a, start, turn, hold_s, settle_s, threshold_g, band, min_duration_s, hopf_speed, slope,
                       reference=None, fraction=None):
    t, v = res.t_s, res.speed_m_s
    t_turn = settle_s + abs(turn - start) / a
    knots = (t_turn, t_turn + hold_s, t_turn + hold_s + abs(turn - start) / a)
    trace = {}
    if t.size < 64:
        return SweepRun(a, res.status, None, None, None, None, None, None, None, 0.0, None, None, None, trace)
    ref = None if reference is None else reference.amplitude_at(v)
    ana = detect_wobble(t, res.lateral_acceleration_g, v, threshold_g, band, min_duration_s,
                        reference_g=ref, fraction=None if ref is None else fraction)
    level = ana.envelope_g if ref is None else ana.envelope_g / ref
    step = max(1, int(round(0.05 / float(np.median(np.diff(t))))))
    trace = {"speed_m_s": v[::step].tolist(), "envelope_g": ana.envelope_g[::step].tolist(),
             "level": level[::step].tolist(), "t_s": t[::step].tolist()}
    onset = ana.onset
    on_v = on_t = on_ph = off_v = off_t = off_ph = width = bound = None
    up = turn > start
    if onset is not None:
        on_t, on_v, on_ph = onset.t_start_s, onset.speed_start_m_s, _phase(onset.t_start_s, knots)
        after = [e for e in ana.episodes if e.t_start_s >= onset.t_start_s]
        last = after[-1]
        if res.status != "completed":
            off_ph = res.status  # fell / failed: the loop is not closed
        elif last.t_end_s is not None:
            off_t, off_v, off_ph = last.t_end_s, last.speed_end_m_s, _phase(last.t_end_s, knots)
        else:
            off_ph = "never"
        if on_ph == "approach" and off_ph == "return":  # "end": still on after the ramp, loop not closed
            width = (on_v - off_v) if up else (off_v - on_v)
        else:
            on_eff = on_v if on_ph == "approach" else (turn if on_ph == "hold" else None)
            off_eff = off_v if off_ph == "return" else (start if off_ph in ("end", "never") else None)
            if on_eff is not None and off_eff is not None:
                bound = (on_eff - off_eff) if up else (off_eff - on_eff)
    # noise floor: median level on the approach while the ramp has not reached the Hopf speed (or,
    # if the ramp does not cross it, over the second half of the settling hold)
    crossing_t = (settle_s + abs(hopf_speed - start) / a) if hopf_speed is not None and min(start, turn) < hopf_speed < max(start, turn) else None
    t_floor_end = crossing_t if crossing_t is not None else settle_s
    sel = (t > 0.5 * settle_s) & (t < t_floor_end)
    floor = float(np.median(ana.envelope_g[sel])) if sel.sum() > 16 else None
    pred = None
    if ref is None and crossing_t is not None and slope and floor and floor < threshold_g:
        pred = math.sqrt(2 * a * math.log(threshold_g / floor) / slope)
    return SweepRun(acceleration_m_s2=a, status=res.status, onset_speed_m_s=on_v, onset_time_s=on_t, onset_phase=on_ph,
                    disappearance_speed_m_s=off_v, disappearance_time_s=off_t, disappearance_phase=off_ph,
                    width_m_s=width, peak_g=ana.peak_g, frequency_hz=ana.dominant_frequency_hz,
                    noise_floor_g=floor, predicted_onset_delay_m_s=pred, trace=trace, width_lower_bound_m_s=bound)


SLOW_END_EXPONENT = 0.2  # local d ln(width) / d ln(a) at the slow end separating "still shrinking" from "saturated"
VANISH_TOL_M_S = 0.05  # a loop width extrapolated to a = 0 below this counts as vanished (the speeds are read to ~0.02 m/s)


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


def _conclude(runs: list[SweepRun], reference_speed: float | None = None, quasi_static: list | None = None):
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
    ok = sorted((r for r in runs if r.width_m_s is not None), key=lambda r: r.acceleration_m_s2)
    skipped = [r.acceleration_m_s2 for r in runs if r.width_m_s is None]
    fell = [f"{r.acceleration_m_s2:g}" for r in runs if r.status != "completed"]
    note = (f" Accelerations without a full loop (onset not on the approach ramp, no disappearance on the "
            f"return ramp, or the ride did not complete): {[f'{a:g}' for a in skipped]}." if skipped else "")
    if fell:
        note += f" Rides that did not complete (fell/failed) at a = {fell} m/s^2."
    on_runs = sorted((r for r in runs if r.onset_phase == "approach"), key=lambda r: r.acceleration_m_s2)
    off_runs = sorted((r for r in runs if r.disappearance_phase == "return"), key=lambda r: r.acceleration_m_s2)
    limits = {
        "onset": power_law_limit([r.acceleration_m_s2 for r in on_runs], [r.onset_speed_m_s for r in on_runs]),
        "disappearance": power_law_limit([r.acceleration_m_s2 for r in off_runs],
                                         [r.disappearance_speed_m_s for r in off_runs]),
        "width": power_law_limit([r.acceleration_m_s2 for r in ok], [r.width_m_s for r in ok]),
    }
    qs_text, qs_same = "", None
    if quasi_static:
        qs_same = all(q["same_state"] for q in quasi_static)
        speeds = ", ".join(f"{q['speed_m_s']:.2f}" for q in quasi_static)
        qs_text = (f" Constant-speed runs ({quasi_static[0]['duration_s']:g} s) at {speeds} m/s started on either side of "
                   "the loop " + ("end in the same state at every speed: no coexisting attractors, nothing to hold a "
                                  "loop open at a = 0." if qs_same else
                                  "end in different states at " + ", ".join(f"{q['speed_m_s']:.2f}" for q in quasi_static
                                                                             if not q["same_state"])
                                  + " m/s: coexisting attractors (bistability) there."))
        q_on = next((q.get("quasi_static_onset_m_s") for q in quasi_static if q.get("quasi_static_onset_m_s")), None)
        if q_on is not None:
            qs_text += f" Their level crosses the criterion at {q_on:.3f} m/s (quasi-static onset)."
    lim_text = ""
    for key, lim in limits.items():
        if lim is not None:
            lim_text += (f" {key} -> {lim['y0']:.3f} m/s as a -> 0 (~ a^{lim['p']:.2f}, {lim['n']} ramps; "
                         f"{lim['y0_range'][0]:.3f}..{lim['y0_range'][1]:.3f} for exponents fitting nearly as well)")
            lim_text += ";" if key != "width" else "."
    if reference_speed is not None and limits["onset"] is not None:
        lim_text += f" Onset limit - reference speed {reference_speed:.3f} m/s = {limits['onset']['y0'] - reference_speed:+.3f} m/s."
    base = {"limits": limits, "reference_speed_m_s": reference_speed,
            "onset_limit_m_s": None if limits["onset"] is None else limits["onset"]["y0"],
            "disappearance_limit_m_s": None if limits["disappearance"] is None else limits["disappearance"]["y0"],
            "width_limit_m_s": None if limits["width"] is None else limits["width"]["y0"]}
    if len(ok) < 2:
        return (base, None, "undetermined",
                f"Fewer than two complete loops: the trend cannot be computed.{note}{lim_text}{qs_text}",
                None if qs_same is None or qs_same else False)
    a = np.array([r.acceleration_m_s2 for r in ok])
    w = np.array([r.width_m_s for r in ok])
    tol_step = 0.02  # m/s: widths are read off a noisy envelope; a smaller decrease is not a trend
    monotone = bool(np.all(np.diff(w) >= -tol_step))
    shrinks = bool(w[0] < w[-1] - tol_step and np.corrcoef(np.log(a), w)[0, 1] > 0.8)
    pos = w > 0
    exponent = prefactor = None
    if pos.sum() >= 2:
        exponent, log_c = (float(x) for x in np.polyfit(np.log(a[pos]), np.log(w[pos]), 1))
        prefactor = math.exp(log_c)
    n_slow = 3 if len(ok) >= 4 else 2
    slow_a, slow_w = a[:n_slow], w[:n_slow]
    slow_exponent = (float(np.polyfit(np.log(slow_a), np.log(slow_w), 1)[0]) if np.all(slow_w > 0) else None)
    A = np.c_[np.ones(n_slow), np.sqrt(slow_a)]
    (w0, c), *_ = np.linalg.lstsq(A, slow_w, rcond=None)
    fit = {**base, "loglog_exponent": exponent, "loglog_prefactor_m_s": prefactor, "slow_end_exponent": slow_exponent,
           "slow_end_accelerations_m_s2": slow_a.tolist(),
           "w0_sqrt_fit_m_s": float(w0), "C_sqrt_fit": float(c), "monotone": monotone,
           "accelerations_m_s2": a.tolist(), "widths_m_s": w.tolist(),
           "note": "width ~ a^p fitted in log-log (all loops, and the slowest ones); w0 + C sqrt(a) fitted on "
                   "the slowest loops; limits: y0 + C a^p (p free) on all ramps with that crossing"}
    w_lim = base["width_limit_m_s"]
    w_lim_text = (f"{w_lim:.3f} m/s (power law, {limits['width']['n']} loops)" if w_lim is not None
                  else f"{float(w0):.3f} m/s (w0 + C sqrt(a) through the slowest {n_slow}; too few loops for a power law)")
    span = f"from {w[-1]:.3f} m/s at a = {a[-1]:g} to {w[0]:.3f} m/s at a = {a[0]:g} m/s^2"
    expo = "" if exponent is None else f"; width ~ a^{exponent:.2f} overall"
    slow = "" if slow_exponent is None else f", a^{slow_exponent:.2f} over the slowest {n_slow}"
    if shrinks and slow_exponent is not None and slow_exponent >= SLOW_END_EXPONENT:
        verdict = "dynamic delay"
        text = (f"The loop shrinks as the acceleration decreases ({span}{expo}{slow}) and is still shrinking "
                f"at the slowest ramps (exponent >= {SLOW_END_EXPONENT:g}; width extrapolated to a = 0: "
                f"{w_lim_text}): the hysteresis is a dynamic delay of the passage through the onset "
                "speed, not bistability.")
    elif shrinks:
        verdict = "residual loop"
        text = (f"The loop shrinks with the acceleration ({span}{expo}{slow}) but flattens out at the slowest "
                f"ramps (width extrapolated to a = 0: {w_lim_text}): a residual loop, as coexisting attractors "
                "(bistability) would give.")
    else:
        verdict = "no trend"
        text = (f"The loop width does not decrease with the acceleration ({span}): no evidence that it is a "
                "delay; check the threshold against the noise floor or use more accelerations.")
    # A loop that stays open at a -> 0 needs two attractors at the same speed. The constant-speed check
    # tests that directly across the slowest loop; without it, the extrapolated width decides.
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
        text += (" Quasi-static limit: not determined (needs >= 3 closed loops for the extrapolation of the width, "
                 "or the constant-speed check).")
    else:
        text += f" Quasi-static limit: the loop {'vanishes' if vanishes else 'does not vanish'} as a -> 0 ({why})."
    return fit, shrinks, verdict, text + lim_text + qs_text + note, vanishes


def quasi_static_check(model, speeds_m_s, state_below: dict, state_above: dict, kicks: Kicks | None,
                       duration_s: float = 400.0, band_hz=DEFAULT_BAND_HZ, reference: WobbleCycleReference | None = None,
                       criterion: float | None = None, tolerance: float | None = None) -> list[dict]:
    """Constant-speed rides at each speed from two states: `state_below` (taken where the bicycle does
    not wobble, e.g. the end of the settling hold) and `state_above` (taken while it wobbles, e.g.
    the end of the hold at the turn speed). Each reports the median wobble level over the last
    quarter (envelope in g, or envelope / wobble-cycle amplitude with `reference`). Both starts
    ending at the same level (within `tolerance`: 0.1 of the cycle amplitude, or half the criterion
    in g) means one attractor there: no bistability to keep a hysteresis loop open at a = 0.
    With `criterion` (the study's fraction or threshold), the speed where the from-below level
    crosses it (linear interpolation) is recorded as `quasi_static_onset_m_s` on the first row."""
    tol = tolerance if tolerance is not None else (0.1 if reference is not None else 0.5 * (criterion or 0.2))
    rows = []
    for v in [float(x) for x in speeds_m_s]:
        levels = []
        for state in (state_below, state_above):
            res = simulate_ride(model, v, duration_s, initial=state, kicks=kicks)
            if res.status != "completed" or res.t_s.size < 64:
                levels.append(math.nan)
                continue
            _, env = band_envelope(res.t_s, res.lateral_acceleration_g, band_hz)
            late = (res.t_s > 0.75 * duration_s) & (res.t_s < duration_s - 1.0 / band_hz[0])
            lev = float(np.median(env[late]))
            if reference is not None:
                lev /= float(reference.amplitude_at(v))
            levels.append(lev)
        same = bool(np.all(np.isfinite(levels)) and abs(levels[0] - levels[1]) <= tol)
        rows.append({"speed_m_s": v, "level_from_below": levels[0], "level_from_above": levels[1], "same_state": same,
                     "duration_s": duration_s, "tolerance": tol})
    if criterion is not None and len(rows) >= 2:
        vs = np.array([r["speed_m_s"] for r in rows])
        lv = np.array([r["level_from_below"] for r in rows])
        order = np.argsort(vs)
        vs, lv = vs[order], lv[order]
        cross = np.flatnonzero((lv[:-1] < criterion) & (lv[1:] >= criterion))
        if cross.size:
            k = cross[0]
            rows[0]["quasi_static_onset_m_s"] = float(vs[k] + (criterion - lv[k]) / (lv[k + 1] - lv[k]) * (vs[k + 1] - vs[k]))
    return rows


def _state_at(res, t: float) -> dict:
    k = int(np.clip(np.searchsorted(res.t_s, t), 0, res.t_s.size - 1))
    return {name: float(x) for name, x in zip(res.state_names, res.states[:, k])}


def hysteresis_study(scenario=None, *, bike=None, overrides: dict | None = None,
                     accelerations_m_s2: Sequence[float] | None = None, start_m_s: float | None = None,
                     turn_m_s: float | None = None, hold_s: float | None = None, threshold_g: float | None = None,
                     band_hz=None, kicks: Kicks | None = None, model_kind: str = "reduced",
                     min_duration_s: float = DEFAULT_MIN_DURATION_S, settle_s: float | None = None,
                     progress: bool = True, hopf: bool = True, onset_fraction: float | None = None,
                     initial: dict | None = None, hold_end_s: float | None = None,
                     quasi_static_speeds_m_s: Sequence[float] | None = None,
                     quasi_static_duration_s: float | None = None) -> HysteresisResult:
    """Onset and disappearance speed of the wobble against the ramp acceleration (module doc).

    Either `scenario` (a sweep scenario: its bike, there-and-back speeds (t_start_s = settling
    hold, hold_end_s), [simulation] initial, kicks, threshold, band and [sweep] accelerations,
    onset_fraction, quasi_static_duration_s; keywords override them) or `bike` (name or path, with
    `overrides`). Without start/turn speeds, they come from the wobble Hopf point v_H of straight
    running (reduced model): start 1.5 m/s on its stable side, turn 4 m/s on its unstable side.
    Kicks default to `STUDY_KICKS`, the threshold to `STUDY_THRESHOLD_G`. Each ride starts from
    `initial` (default: exact straight running) and holds the start speed for `settle_s` (default
    5 s) so that the kicks build the noise floor before the ramp (a large initial perturbation
    would still be decaying when a fast ramp crosses the onset speed, and would fake an early
    onset; a bicycle whose straight running is unstable at the start speed needs the settle to
    reach its attractor there, e.g. the weave cycle).

    Criterion: absolute (`threshold_g`), or with `onset_fraction` f relative to the wobble cycle
    (`wobble_cycle_reference`, continued from the wobble Hopf point): wobble is on while the
    envelope is >= f x the cycle's lateral-acceleration amplitude at the current speed, i.e. the
    ride is on (near) the wobble cycle. Its NS point (v_NSwo) is then the reference speed.

    `quasi_static_duration_s` > 0 (default: 0 without a scenario value) adds `quasi_static_check`
    at `quasi_static_speeds_m_s` (default: 7 speeds spanning the slowest closed loop), from states
    of the slowest ride (end of the settling hold, end of the hold at the turn speed)."""
    from tqdm import tqdm

    from bikes import load_bike
    from bikes.reduced import ReducedBicycle

    sc = None if scenario is None else load_scenario(scenario)
    if sc is None and bike is None:
        raise ValueError("hysteresis_study needs a scenario or a bike")
    if sc is not None:
        spec = sc.speed_spec
        if spec.get("kind") not in ("there_and_back", "up_down", "down_up"):
            raise ValueError(f"scenario {sc.name!r}: a hysteresis sweep needs a there_and_back / up_down / down_up speed, "
                             f"got {spec.get('kind')!r}")
        bike = sc.bike if bike is None else bike
        overrides = {**dict(sc.bike_overrides), **dict(overrides or {})}
        start_m_s = spec["start_m_s"] if start_m_s is None else start_m_s
        turn_m_s = spec["turn_m_s"] if turn_m_s is None else turn_m_s
        hold_s = spec.get("hold_s", 0.0) if hold_s is None else hold_s
        settle_s = spec.get("t_start_s") if settle_s is None else settle_s
        hold_end_s = spec.get("hold_end_s") if hold_end_s is None else hold_end_s
        initial = (dict(sc.initial) if sc.initial is not None else None) if initial is None else initial
        kicks = sc.disturbance if kicks is None else kicks
        if onset_fraction is None and threshold_g is None:
            onset_fraction = sc.sweep_onset_fraction
        threshold_g = sc.analysis.threshold_g if threshold_g is None else threshold_g
        band_hz = sc.analysis.band_hz if band_hz is None else band_hz
        if accelerations_m_s2 is None and sc.sweep_accelerations_m_s2:
            accelerations_m_s2 = sc.sweep_accelerations_m_s2
        if quasi_static_duration_s is None:
            quasi_static_duration_s = sc.sweep_quasi_static_duration_s
    overrides = dict(overrides or {})
    bike_obj = load_bike(bike, overrides or None)
    accs = [float(a) for a in (DEFAULT_ACCELERATIONS_M_S2 if accelerations_m_s2 is None else accelerations_m_s2)]
    if not accs:
        raise ValueError("accelerations_m_s2 must hold at least one acceleration in (0, 10] m/s^2")
    for a in accs:
        if not (math.isfinite(a) and 0 < a <= 10):
            raise ValueError(f"accelerations_m_s2: each must lie in (0, 10] m/s^2, got {a!r}")
    threshold_g = STUDY_THRESHOLD_G if threshold_g is None else float(threshold_g)
    if onset_fraction is not None and not (isinstance(onset_fraction, (int, float)) and math.isfinite(onset_fraction)
                                           and 0 < onset_fraction <= 1):
        raise ValueError(f"onset_fraction must lie in (0, 1], got {onset_fraction!r}")
    band = tuple(DEFAULT_BAND_HZ if band_hz is None else band_hz)
    kicks = STUDY_KICKS if kicks is None else kicks
    if kicks.std <= 0:
        raise ValueError("kicks.std must be > 0 for the hysteresis study: the rides start from exact straight "
                         "running, which without a disturbance never leaves it")
    hold_s = 5.0 if hold_s is None else float(hold_s)
    settle_s = 5.0 if settle_s is None else float(settle_s)
    hold_end_s = 3.0 if hold_end_s is None else float(hold_end_s)
    if not (math.isfinite(settle_s) and settle_s > 0):
        raise ValueError(f"settle_s must be a finite time > 0 s, got {settle_s!r}")
    if not (math.isfinite(hold_end_s) and 0 <= hold_end_s <= 1e4):
        raise ValueError(f"hold_end_s must lie in [0, 1e4] s, got {hold_end_s!r}")
    quasi_static_duration_s = 0.0 if quasi_static_duration_s is None else float(quasi_static_duration_s)
    if not (math.isfinite(quasi_static_duration_s) and 0 <= quasi_static_duration_s <= 1e4):
        raise ValueError(f"quasi_static_duration_s must lie in [0, 1e4] s, got {quasi_static_duration_s!r}")

    reduced = ReducedBicycle(bike_obj)
    hopf_info = None
    if hopf:
        lo = min(x for x in (start_m_s, turn_m_s, 2.0) if x is not None)
        hi = max(x for x in (start_m_s, turn_m_s, 30.0) if x is not None)
        if start_m_s is not None and turn_m_s is not None:
            lo, hi = min(start_m_s, turn_m_s), max(start_m_s, turn_m_s)
        hopf_info = _wobble_hopf(reduced, lo, hi)
    if start_m_s is None or turn_m_s is None:
        if hopf_info is None:
            raise ValueError(f"bike {bike_obj.name!r} has no wobble Hopf point of straight running in 2-30 m/s: "
                             "give the start and turn speeds (--speeds START,TURN)")
        vh, _, stable_above, _ = hopf_info
        sign = 1.0 if stable_above else -1.0  # stable side
        start_m_s = vh + 1.5 * sign if start_m_s is None else start_m_s
        turn_m_s = vh - 4.0 * sign if turn_m_s is None else turn_m_s
    start_m_s, turn_m_s = float(start_m_s), float(turn_m_s)
    there_and_back(start_m_s, turn_m_s, 1.0, hold_s)  # validates the speeds
    vh = hopf_info[0] if hopf_info else None
    slope = hopf_info[3] if hopf_info else None
    reference = None
    if onset_fraction is not None:
        reference = wobble_cycle_reference(reduced, (2.0, max(start_m_s, turn_m_s) + 1.0))
        if vh is None:
            vh = reference.hopf_speed_m_s
            hopf_info = (vh, float(reference.frequency_hz[0]), None, None)

    if model_kind == "reduced":
        model = reduced
    elif model_kind == "multibody":
        from bikes.multibody import MultibodyBicycle

        model = MultibodyBicycle(bike_obj, contact="tyre")
    else:
        raise ValueError(f"model_kind must be 'reduced' or 'multibody', got {model_kind!r}")
    runs, rides = [], []
    for a in tqdm(accs, desc="hysteresis", unit="ramp", disable=not progress):
        prof = there_and_back(start_m_s, turn_m_s, a, hold_s, t_start_s=settle_s, hold_end_s=hold_end_s)
        res = simulate_ride(model, prof, prof.duration_s, initial=dict(initial or {}), kicks=kicks)
        runs.append(_analyse_sweep_run(res, a, start_m_s, turn_m_s, hold_s, settle_s, threshold_g, band,
                                       min_duration_s, vh, slope, reference, onset_fraction))
        rides.append(res)
    quasi = []
    if quasi_static_duration_s > 0:
        k = int(np.argmin(accs))
        res, run = rides[k], runs[k]
        t_turn = settle_s + abs(turn_m_s - start_m_s) / accs[k]
        if res.status == "completed" and res.states is not None:
            speeds = quasi_static_speeds_m_s
            if speeds is None and run.width_m_s is not None:
                lo_v, hi_v = sorted((run.onset_speed_m_s, run.disappearance_speed_m_s))
                speeds = np.linspace(lo_v, hi_v, 7)
            if speeds is not None:
                quasi = quasi_static_check(model, speeds, _state_at(res, settle_s), _state_at(res, t_turn + hold_s),
                                           kicks, quasi_static_duration_s, band, reference,
                                           onset_fraction if reference is not None else threshold_g)
    ref_speed = reference.ns_speed_m_s if reference is not None and reference.ns_speed_m_s is not None else vh
    fit, shrinks, verdict, text, vanishes = _conclude(runs, ref_speed, quasi)
    return HysteresisResult(
        bike=bike_obj.name, overrides=overrides, direction="up" if turn_m_s > start_m_s else "down",
        start_m_s=start_m_s, turn_m_s=turn_m_s, hold_s=hold_s,
        threshold_g=math.nan if onset_fraction is not None else threshold_g, band_hz=band,
        kicks=None if kicks is None else kicks.to_dict(), model=getattr(model, "name", model_kind),
        hopf_speed_m_s=vh, hopf_frequency_hz=None if hopf_info is None else float(hopf_info[1]),
        growth_slope_per_m_s=None if slope is None else float(slope), runs=runs, fit=fit, shrinks=shrinks,
        verdict=verdict, conclusion=text, onset_fraction=onset_fraction, reference=reference, quasi_static=quasi,
        loop_vanishes=vanishes, settle_s=settle_s, hold_end_s=hold_end_s)


def plot_hysteresis(result: HysteresisResult, path, title: str = "") -> Path:
    """(left) wobble level (envelope, or envelope / wobble-cycle amplitude) against speed for every
    ramp: the loops, with the constant-speed (quasi-static) levels; (right) onset and disappearance
    speeds and loop width against the acceleration, with their a -> 0 limits."""
    fig, ax = new_figure(1, 2, (13, 4.8))
    a0, a1 = ax[0, 0], ax[0, 1]
    rel = result.onset_fraction is not None
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    la = np.log([r.acceleration_m_s2 for r in result.runs])
    span = float(la.max() - la.min()) or 1.0
    for k, r in enumerate(result.runs):
        if r.trace:
            a0.plot(r.trace["speed_m_s"], r.trace["level"] if rel and "level" in r.trace else r.trace["envelope_g"],
                    lw=0.8, color=cmap(0.9 * (la[k] - la.min()) / span), label=f"a = {r.acceleration_m_s2:g} m/s^2")
    crit = result.onset_fraction if rel else result.threshold_g
    a0.axhline(crit, ls=":", color="k", lw=1, label=(f"criterion {crit:g} x cycle" if rel else f"threshold {crit:g} g"))
    if result.quasi_static:
        vq = [q["speed_m_s"] for q in result.quasi_static]
        a0.plot(vq, [q["level_from_below"] for q in result.quasi_static], "ko", ms=4, label="constant speed, from below")
        a0.plot(vq, [q["level_from_above"] for q in result.quasi_static], "kx", ms=5, label="constant speed, from above")
    ref = result.reference_speed_m_s
    if ref is not None:
        lab = "v_NSwo (continuation)" if rel and result.reference.ns_speed_m_s is not None else "wobble Hopf"
        a0.axvline(ref, ls="--", color="0.4", lw=1, label=f"{lab} {ref:.3f} m/s")
    a0.set(xlabel="speed [m/s]", ylabel="envelope / wobble-cycle amplitude" if rel else "wobble-band envelope [g]",
           yscale="linear" if rel else "log", title=title or f"{result.bike}: wobble along the ramps")
    if rel:
        a0.set_ylim(0, 1.3)
    a0.legend(fontsize=7, loc="best")
    acc = np.array([r.acceleration_m_s2 for r in result.runs])
    on = np.array([np.nan if r.onset_phase != "approach" else r.onset_speed_m_s for r in result.runs], float)
    off = np.array([np.nan if r.disappearance_phase != "return" else r.disappearance_speed_m_s for r in result.runs], float)
    a1.semilogx(acc, on, "v-", color="C3", label="onset (accelerating)")
    a1.semilogx(acc, off, "^-", color="C2", label="disappearance (decelerating)")
    lims = result.fit.get("limits", {}) if result.fit else {}
    aa = np.geomspace(acc.min() / 10, acc.max(), 100)

    def fit_grid(lim):
        return np.geomspace(lim.get("a_min", acc.min()) / 10, lim.get("a_max", acc.max()), 100)

    for key, color in (("onset", "C3"), ("disappearance", "C2")):
        lim = lims.get(key)
        if lim:
            g = fit_grid(lim)
            a1.semilogx(g, lim["y0"] + lim["C"] * g ** lim["p"], "-", color=color, lw=0.7, alpha=0.6,
                        label=f"{key} -> {lim['y0']:.3f} m/s (a -> 0)")
    shown = np.concatenate([on[np.isfinite(on)], off[np.isfinite(off)]] + ([[ref]] if ref is not None else []))
    if shown.size:
        a1.set_ylim(shown.min() - 0.15, shown.max() + 0.15)
    if ref is not None:
        a1.axhline(ref, ls="--", color="0.4", lw=1, label=f"reference {ref:.3f} m/s")
    a1.set(xlabel="acceleration [m/s^2]", ylabel="speed [m/s]",
           title=f"verdict: {result.verdict}" + ("" if result.loop_vanishes is None else
                                                  f"; loop vanishes at a -> 0: {result.loop_vanishes}"))
    a1.legend(fontsize=7, loc="upper left")
    tw = a1.twinx()
    width = np.array([np.nan if r.width_m_s is None else r.width_m_s for r in result.runs], float)
    tw.semilogx(acc, width, "o:", color="C0", label="loop width")
    bound = np.array([np.nan if r.width_lower_bound_m_s is None else r.width_lower_bound_m_s for r in result.runs], float)
    if np.any(np.isfinite(bound)):
        tw.semilogx(acc, bound, "o", mfc="none", color="C0", label="width >= (loop not closed)")
    lim = lims.get("width")
    if lim:
        g = fit_grid(lim)
        tw.semilogx(g, lim["y0"] + lim["C"] * g ** lim["p"], "-", color="C0", lw=0.8, alpha=0.6,
                    label=f"width -> {lim['y0']:.3f} m/s (~a^{lim['p']:.2f})")
    elif result.fit.get("loglog_exponent") is not None:
        p = result.fit["loglog_exponent"]
        tw.semilogx(aa, result.fit["loglog_prefactor_m_s"] * aa ** p, "-", color="C0", lw=0.8, alpha=0.6,
                    label=f"fit ~ a^{p:.2f}")
    tw.set_ylabel("loop width [m/s]", color="C0")
    tw.legend(fontsize=7, loc="lower right")
    return save_png(fig, path)


# ======================================================================================
# The shipped sweep of a bike
# ======================================================================================

DEFAULT_SWEEP_BIKE = "racing-hands-on"


def default_sweep_scenario(bike: str | None) -> str | None:
    """Name of the shipped sweep scenario (scenarios/data/sweep-*.toml) for the bike named `bike`
    (None for a path or a bike without one)."""
    from scenarios import available_scenarios

    for name in available_scenarios():
        if name.startswith("sweep-"):
            try:
                sc = load_scenario(name)
            except Exception:  # a user's broken file on SHIMMY_SCENARIO_PATH does not block the default
                continue
            if sc.bike == bike and sc.sweep_accelerations_m_s2:
                return name
    return None
