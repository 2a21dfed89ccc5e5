"""Regime of a simulated ride: stable straight running, weave, wobble, weave + wobble, diverging."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from analysis.spectrum import amplitude_spectrum, band_amplitude, band_mask, harmonics_hz, peak_to_peak_amplitude
from bikes.status import COMPLETED, FELL

STABLE, WEAVE, WOBBLE, BOTH, DIVERGING = "stable", "weave", "wobble", "weave+wobble", "diverging"


@dataclass(frozen=True)
class RegimeThresholds:
    """What counts as an oscillation; defaults sized for a racing bicycle at 10-25 m/s.

    weave band and wobble band split at `split_hz` (weave ~1 Hz, wobble ~7-8 Hz, Tomiati 2018).
    An oscillation is present when its spectral amplitude exceeds the floor: roll rate (weave) or
    steer angle (wobble). `growth_ratio`: steady window second half / first half amplitude above
    which the motion still grows (diverging). `decay_ratio`: second half / first half amplitude of
    one band (weave band of the roll rate, wobble band of the steer angle) below which that band's
    oscillation is still decaying: a transient, not part of the attractor, so not present. A torus
    whose envelope beats passes as long as each half spans a few beats (the reduced model's torus
    at 14.13-14.23 m/s: wobble envelope within +-1 % of its mean over 900-1500 s); an envelope
    modulation slower than the half window (0.2 x the run) cannot be told from a decay: run longer."""

    split_hz: float = 3.0
    max_hz: float = 20.0
    min_weave_hz: float = 0.1
    weave_floor_rad_s: float = math.radians(0.2)
    wobble_floor_rad: float = math.radians(0.02)
    growth_ratio: float = 1.5
    decay_ratio: float = 1.0 / 1.5
    steady_fraction: float = 0.4


@dataclass(frozen=True)
class Regime:
    """Classification of the steady part of a run, with its dominant frequencies and amplitudes."""

    regime: str
    frequencies_hz: tuple[float, ...]
    weave_frequency_hz: float | None
    wobble_frequency_hz: float | None
    amplitudes: dict = field(default_factory=dict)  # steer_deg, beta_deg, roll_rate_deg_s, ...
    phase_roll_vs_yaw_rate_deg: float | None = None
    message: str = ""
    decaying: tuple[str, ...] = ()  # bands above their floor but still decaying: dropped as transients


def steady_amplitudes(result, t_from_s: float) -> dict:
    """Half peak-to-peak amplitudes over the steady window, in degrees, deg/s and g."""
    sel = result.t_s >= t_from_s
    out = {
        "steer_deg": math.degrees(peak_to_peak_amplitude(result.steer_rad[sel])),
        "beta_deg": math.degrees(peak_to_peak_amplitude(result.beta_rad[sel])),
        "roll_rate_deg_s": math.degrees(peak_to_peak_amplitude(result.roll_rate_rad_s[sel])),
        "yaw_rate_deg_s": math.degrees(peak_to_peak_amplitude(result.yaw_rate_rad_s[sel])),
        "lateral_acceleration_g": peak_to_peak_amplitude(result.lateral_acceleration_g[sel]),
    }
    head = result.outputs.get("head_tube_lateral_acceleration_g")
    if head is not None:  # the second accelerometer (twist body), where the model has it
        out["head_tube_lateral_acceleration_g"] = peak_to_peak_amplitude(np.asarray(head)[sel])
    return out


def phase_lead_deg(t_s: np.ndarray, leading: np.ndarray, lagging: np.ndarray, frequency_hz: float) -> float:
    """Phase by which `leading` leads `lagging` at `frequency_hz` (deg, in (-180, 180])."""
    w = 2 * math.pi * frequency_hz
    basis = np.exp(-1j * w * t_s)
    a = np.sum((leading - leading.mean()) * basis)
    b = np.sum((lagging - lagging.mean()) * basis)
    return float(math.degrees(np.angle(a / b)))


def classify(result, thresholds: RegimeThresholds | None = None) -> Regime:
    """The regime a `SimulationResult` settled in, from its last `steady_fraction` (40 %) of time:
    "stable", "weave", "wobble", "weave+wobble" or "diverging" (a fall, a failed run or a still
    growing oscillation), with the weave and wobble frequencies (Hz, from the roll-rate and steer
    spectra), the steady amplitudes (deg, deg/s, g) and the roll-rate vs yaw-rate phase (deg).
    A band still decaying is dropped as a transient, and `message` says so."""
    th = thresholds or RegimeThresholds()
    if result.status == FELL:
        return Regime(DIVERGING, (), None, None, message=result.message)
    if result.status != COMPLETED:
        return Regime(DIVERGING, (), None, None, message=f"solver failed: {result.message}")
    t = result.t_s
    t_from = t[-1] - th.steady_fraction * (t[-1] - t[0])
    sel = t >= t_from
    ts = t[sel]
    roll_rate, steer = result.roll_rate_rad_s[sel], result.steer_rad[sel]
    amps = steady_amplitudes(result, t_from)
    half = ts.size // 2
    first = peak_to_peak_amplitude(steer[:half]) + peak_to_peak_amplitude(roll_rate[:half])
    second = peak_to_peak_amplitude(steer[half:]) + peak_to_peak_amplitude(roll_rate[half:])
    spec_roll = amplitude_spectrum(ts, roll_rate)
    spec_steer = amplitude_spectrum(ts, steer)
    weave_amp = band_amplitude(spec_roll, th.min_weave_hz, th.split_hz)
    weave = weave_amp > th.weave_floor_rad_s
    # a large weave cycle puts its harmonics into the steer spectrum's wobble band (measured: the
    # multibody's 13.5 m/s weave cycle, 0.95 Hz, with its 7th harmonic at 6.65 Hz): not a wobble
    f_weave = _strongest_in(spec_roll, th.min_weave_hz, th.split_hz) if weave else None
    weave_harmonics = harmonics_hz(f_weave, th.split_hz, th.max_hz) if weave else ()
    wobble_amp = band_amplitude(spec_steer, th.split_hz, th.max_hz, weave_harmonics)
    wobble = wobble_amp > th.wobble_floor_rad
    # a band still decaying in the steady window is a transient (e.g. the wobble dying out onto the
    # weave cycle just below NS_weave): drop it, and say so
    notes, decaying = [], []
    # (each half has half the frequency resolution: the weave harmonics are not left out there)
    for name, present, x, low, high, unit in (
            ("weave", weave, roll_rate, th.min_weave_hz, th.split_hz, "deg/s roll rate"),
            ("wobble", wobble, steer, th.split_hz, th.max_hz, "deg steer")):
        if not present:
            continue
        a1, a2 = halves_band_amplitude(ts, x, low, high)
        if a1 > 0 and a2 / a1 < th.decay_ratio:
            decaying.append(name)
            notes.append(f"{name} decaying ({math.degrees(a1):.3g} -> {math.degrees(a2):.3g} {unit} "
                         f"over the steady window's halves): transient")
    weave = weave and "weave" not in decaying
    wobble = wobble and "wobble" not in decaying
    peaks = sorted(set(round(p, 4) for p in spec_roll.peaks_hz[:2] + spec_steer.peaks_hz[:2]
                       if th.min_weave_hz <= p <= th.max_hz))
    f_weave = f_weave if weave else None
    f_wobble = _strongest_in(spec_steer, th.split_hz, th.max_hz, weave_harmonics) if wobble else None
    freqs = tuple(f for f in (f_weave, f_wobble) if f is not None) or tuple(peaks)
    if (weave or wobble) and first > 0 and second / first > th.growth_ratio:
        return Regime(DIVERGING, freqs, f_weave, f_wobble, amps, decaying=tuple(decaying),
                      message="; ".join(["oscillation still growing", *notes]))
    regime = BOTH if weave and wobble else WEAVE if weave else WOBBLE if wobble else STABLE
    dominant = f_wobble if regime == WOBBLE else f_weave if regime in (WEAVE, BOTH) else None
    phase = (phase_lead_deg(ts, roll_rate, result.yaw_rate_rad_s[sel], dominant)
             if dominant is not None else None)
    return Regime(regime, freqs, f_weave, f_wobble, amps, phase, message="; ".join(notes),
                  decaying=tuple(decaying))


def halves_band_amplitude(t_s: np.ndarray, x: np.ndarray, low_hz: float, high_hz: float) -> tuple[float, float]:
    """Spectral amplitude in [low_hz, high_hz] of the first and of the second half of a signal."""
    half = t_s.size // 2
    if half < 16:
        return 0.0, 0.0
    return tuple(band_amplitude(amplitude_spectrum(t_s[s], x[s]), low_hz, high_hz)
                 for s in (slice(0, half), slice(half, None)))


def _strongest_in(spec, low: float, high: float, exclude_hz=()) -> float | None:
    """Strongest reported peak in [low, high] away from `exclude_hz`; else the largest spectral line
    there (a weak mode)."""
    allowed = band_mask(spec, low, high, exclude_hz)
    for p in spec.peaks_hz:
        if low <= p <= high and allowed[np.argmin(np.abs(spec.frequency_hz - p))]:
            return p
    sel = np.flatnonzero(allowed)
    return float(spec.frequency_hz[sel[np.argmax(spec.amplitude[sel])]]) if sel.size else None
