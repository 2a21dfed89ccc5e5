"""Wobble onset in a lateral-acceleration record (paper Figure 9 analogue).

`detect_wobble`: the lateral acceleration is band-passed around the wobble
frequency (4th-order Butterworth, zero-phase `sosfiltfilt`, default 4-15 Hz: above weave, ~1 Hz,
and below the tyre-lag and structural modes) and its amplitude envelope taken as the modulus of
the analytic signal (`scipy.signal.hilbert`). A wobble episode is a stretch where the envelope
exceeds `threshold_g` for at least `min_duration_s` (gaps shorter than that are bridged, so a
single beat of a quasi-periodic torus does not split an episode; shorter bursts, e.g. the response
to one road kick, are ignored). Crossings within one period of the band's lower edge from either
end of the record are edge effects of the filter and the Hilbert transform: an episode starting
there counts as on from before the record, one ending there as still on at its end. Crossing
times are interpolated linearly between samples; speeds are read from the speed trace at those
times. The dominant frequency is the peak of the Hann-
windowed spectrum of the band-passed signal over the episode (parabolic refinement).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from analysis.spectrum import band_envelope
from scenarios.scenario import DEFAULT_BAND_HZ, DEFAULT_MIN_DURATION_S, DEFAULT_THRESHOLD_G, AnalysisOptions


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
            end = self.t_s[-1]
            longest = max(self.episodes, key=lambda e: (e.t_end_s if e.t_end_s is not None else end) - e.t_start_s)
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


def _runs(t, above, min_gap_s: float) -> list[list[int]]:
    """[start, end) index runs of `above`, gaps shorter than `min_gap_s` bridged."""
    d = np.diff(np.concatenate([[0], above.astype(np.int8), [0]]))
    merged: list[list[int]] = []
    for s, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):  # e: first index below after the run
        if merged and t[min(s, t.size - 1)] - t[merged[-1][1] - 1] < min_gap_s:
            merged[-1][1] = e
        else:
            merged.append([s, e])
    return merged


def _episodes(t, y, env, level, thr, v, opts: AnalysisOptions) -> list[WobbleEpisode]:
    """The runs of `level` above `thr` lasting >= min_duration_s, with crossing times and speeds;
    the filter's and Hilbert transform's edge effects (one period of the lowest band frequency at
    either end) count as before / after the record."""
    episodes = []
    edge = 1.0 / opts.band_hz[0]
    for s, e in _runs(t, level > thr, opts.min_duration_s):
        t_on = _crossing(t, level, s, thr)
        t_off = None if e >= t.size else _crossing(t, level, e, thr)
        if t_off is not None and t_off > t[-1] - edge:
            t_off = None
        early = bool(s == 0 or t_on < t[0] + edge)
        if (t_off if t_off is not None else t[-1]) - t_on < opts.min_duration_s:
            continue
        seg = slice(s, e)
        episodes.append(WobbleEpisode(
            t_start_s=t_on, t_end_s=t_off,
            speed_start_m_s=None if v is None else float(np.interp(t_on, t, v)),
            speed_end_m_s=None if (v is None or t_off is None) else float(np.interp(t_off, t, v)),
            peak_g=float(env[seg].max()), frequency_hz=_peak_frequency(t[seg], y[seg], opts.band_hz),
            started_before_record=early))
    return episodes


def _relative_reference(reference_g, fraction, shape):
    """The per-sample reference amplitude of the relative criterion, checked (None without one)."""
    if (reference_g is None) != (fraction is None):
        raise ValueError("detect_wobble: give both reference_g and fraction (relative criterion) or neither")
    if reference_g is None:
        return None
    if not (isinstance(fraction, (int, float)) and math.isfinite(fraction) and 0 < fraction <= 1):
        raise ValueError(f"fraction must lie in (0, 1], got {fraction!r}")
    ref = np.broadcast_to(np.asarray(reference_g, float), shape)
    if not np.all(np.isfinite(ref)) or ref.min() <= 0:
        raise ValueError("reference_g must be finite amplitudes > 0 g")
    return ref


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
    ref = _relative_reference(reference_g, fraction, t.shape)
    level, thr = (env, opts.threshold_g) if ref is None else (env / ref, float(fraction))
    return OnsetAnalysis(t_s=t, speed_m_s=v, band_passed_g=y, envelope_g=env, band_hz=opts.band_hz,
                         threshold_g=opts.threshold_g if ref is None else math.nan,
                         min_duration_s=opts.min_duration_s, episodes=_episodes(t, y, env, level, thr, v, opts),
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
