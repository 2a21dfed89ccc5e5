"""Spectra of steady oscillations: dominant frequencies without their harmonics, and amplitudes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks


@dataclass(frozen=True)
class Spectrum:
    """One-sided amplitude spectrum of a signal (amplitude in the signal's unit)."""

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    peaks_hz: tuple[float, ...]  # dominant frequencies, strongest first, harmonics removed
    peak_amplitudes: tuple[float, ...]


def amplitude_spectrum(t_s: np.ndarray, signal: np.ndarray, min_relative_peak: float = 0.05,
                       max_peaks: int = 4, harmonic_tolerance: float = 0.03) -> Spectrum:
    """FFT with a Hann window (amplitude-corrected) and peak refinement by parabolic interpolation.

    A peak within `harmonic_tolerance` (relative) of an integer multiple (2..8) of a stronger one is a
    harmonic of it and is not reported as a separate mode; nor are peaks below `min_relative_peak`
    of the strongest, nor combination tones f1 +- k f2 of two reported peaks."""
    t_s = np.asarray(t_s, float)
    x = np.asarray(signal, float)
    if t_s.size < 16:
        raise ValueError(f"a spectrum needs at least 16 samples, got {t_s.size}")
    dt = float(np.median(np.diff(t_s)))
    x = x - x.mean()
    window = np.hanning(x.size)
    X = np.fft.rfft(x * window)
    amp = 2.0 * np.abs(X) / window.sum()
    f = np.fft.rfftfreq(x.size, dt)
    if amp.max() <= 0:
        return Spectrum(f, amp, (), ())
    idx, _ = find_peaks(amp, height=min_relative_peak * amp.max())
    idx = idx[np.argsort(amp[idx])[::-1]]
    peaks, heights = [], []
    for i in idx:
        fi = _refine(f, amp, i)
        if fi <= 0:
            continue
        if _explained(fi, peaks, harmonic_tolerance, f[1]):
            continue
        peaks.append(fi)
        heights.append(_amplitude_at(t_s, x, window, fi))
        if len(peaks) >= max_peaks:
            break
    return Spectrum(f, amp, tuple(peaks), tuple(heights))


def _refine(f: np.ndarray, amp: np.ndarray, i: int) -> float:
    """Parabolic interpolation of a spectral peak on log amplitude (Hann: close to exact)."""
    if i <= 0 or i >= amp.size - 1:
        return float(f[i])
    a, b, c = np.log(amp[i - 1: i + 2] + 1e-300)
    denom = a - 2 * b + c
    shift = 0.0 if denom == 0 else 0.5 * (a - c) / denom
    return float(f[i] + shift * (f[1] - f[0]))


def _amplitude_at(t_s: np.ndarray, x: np.ndarray, window: np.ndarray, f_hz: float) -> float:
    """Amplitude of the component at f_hz by a windowed projection (no bin scalloping loss)."""
    z = np.sum(x * window * np.exp(-2j * np.pi * f_hz * (t_s - t_s[0])))
    return float(2.0 * abs(z) / window.sum())


def _explained(fi: float, peaks: list[float], tol: float, df: float) -> bool:
    """True when fi is a harmonic of, or a combination tone of, stronger peaks."""
    slack = max(tol * fi, 2 * df)
    for p in peaks:
        for k in range(2, 9):
            if abs(fi - k * p) <= slack:
                return True
        if abs(fi - p) <= 2 * df:  # side lobe of the same peak
            return True
    for a in peaks:
        for b in peaks:
            if a > b:
                for k in (1, 2):
                    if abs(fi - (a - k * b)) <= slack or abs(fi - (a + k * b)) <= slack:
                        return True
    return False


def peak_to_peak_amplitude(signal: np.ndarray) -> float:
    """Half the peak-to-peak range: the amplitude of a steady oscillation, in the signal's unit."""
    x = np.asarray(signal, float)
    return 0.5 * float(x.max() - x.min()) if x.size else 0.0


def band_mask(spectrum: Spectrum, low_hz: float, high_hz: float, exclude_hz=()) -> np.ndarray:
    """Spectral lines in [low_hz, high_hz], leaving out the Hann main lobe (+-2 lines) around each
    frequency of `exclude_hz` (e.g. the harmonics of a stronger oscillation)."""
    f = spectrum.frequency_hz
    sel = (f >= low_hz) & (f <= high_hz)
    if len(f) > 1:
        df = f[1] - f[0]
        for fx in exclude_hz:
            sel &= np.abs(f - fx) > 2 * df
    return sel


def band_amplitude(spectrum: Spectrum, low_hz: float, high_hz: float, exclude_hz=()) -> float:
    """Largest spectral amplitude in [low_hz, high_hz] (outside the lobes of `exclude_hz`)."""
    sel = band_mask(spectrum, low_hz, high_hz, exclude_hz)
    return float(spectrum.amplitude[sel].max()) if sel.any() else 0.0


def harmonics_hz(f0_hz: float, low_hz: float, high_hz: float) -> tuple[float, ...]:
    """The integer multiples (2, 3, ...) of f0_hz in [low_hz, high_hz]."""
    if not f0_hz or f0_hz <= 0:
        return ()
    return tuple(k * f0_hz for k in range(max(2, int(np.ceil(low_hz / f0_hz))), int(high_hz / f0_hz) + 1))


WOBBLE_BAND_HZ = (4.0, 15.0)  # above weave (~1 Hz), below the tyre-lag and structural modes


def band_envelope(t_s, signal, band_hz=WOBBLE_BAND_HZ, order: int = 4, remove_mean: bool = True):
    """(band-passed signal, Hilbert envelope) of `signal` sampled at `t_s` (uniform): Butterworth of
    `order`, zero phase (`sosfiltfilt`), envelope the modulus of the analytic signal. The signal's
    mean is removed first unless `remove_mean` is False."""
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
    y = sosfiltfilt(sos, x - x.mean() if remove_mean else x)
    return y, np.abs(hilbert(y))
