"""Figures (matplotlib, headless). Each function writes a PNG and returns its path. Legends sit
outside the axes (`legend_outside`), so that they never cover the data."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

# Colours of the modes (eigenvalue plot) and the line styles of the models (time simulations).
MODE_COLOURS = {"weave": "C0", "wobble": "C3", "capsize": "C2"}
MODEL_STYLES = ({"ls": "-", "lw": 1.1}, {"ls": "--", "lw": 1.1}, {"ls": ":", "lw": 1.3})


def new_figure(rows: int, cols: int, size, sharex: bool = False):
    """A headless matplotlib Figure (no pyplot state) and its (rows, cols) axes array."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, constrained_layout=True)
    return fig, fig.subplots(rows, cols, squeeze=False, sharex=sharex)


def save_png(fig, path, dpi: int = 110) -> Path:
    """Write a figure as PNG atomically (`bikes.atomic_files.write_png`)."""
    from bikes.atomic_files import write_png

    return write_png(fig, path, dpi=dpi)


def legend_outside(ax, fontsize: int = 8, below: bool = False, ncol: int = 1) -> None:
    """The legend of `ax` to the right of its axes (`below`: under them), off the data."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    if below:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=fontsize, ncol=ncol)
    else:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=fontsize, borderaxespad=0.0)


# ---------------------------------------------------------------------------------------------
# Eigenvalues of straight running

def _modes_by_label(speeds, modes_per_speed) -> dict:
    out: dict = {}
    for v, ms in zip(speeds, modes_per_speed):
        for m in ms:
            out.setdefault(m.label if m.label in MODE_COLOURS else "other", []).append(
                (v, m.eigenvalue.real, m.frequency_hz))
    return {k: _gaps_as_nan(*(np.array(x) for x in zip(*pts))) for k, pts in out.items()}


def _gaps_as_nan(v, re, f):
    """Break a mode's line where it is missing from the speed grid (e.g. capsize between 2 and 5 m/s)."""
    if v.size < 3 or np.unique(v).size != v.size:
        return v, re, f
    step = np.median(np.diff(v))
    cut = np.nonzero(np.diff(v) > 1.5 * step)[0] + 1
    return tuple(np.insert(x.astype(float), cut, np.nan) for x in (v, re, f))


def _mode_style(key: str, v, label: bool = True) -> dict:
    """Named modes as lines with dots where there is one per speed (always, for the shipped bikes)."""
    finite = v[np.isfinite(v)]
    line = key in MODE_COLOURS and np.unique(finite).size == finite.size
    return dict(color=MODE_COLOURS.get(key, "0.7"), ms=3 if key in MODE_COLOURS else 1.5, ls="-" if line else "none",
                lw=1.0, marker="o", label=(key if key in MODE_COLOURS else "other modes (castor, twist, tyre lag)")
                if label else None)


def plot_eigenvalues(speeds, modes_per_speed, path, title: str = "", hopf=(), special_speeds=None) -> Path:
    """Straight-running eigenvalues against speed, each mode in its colour (labels of
    `analysis.stability.label_mode`: weave, wobble, capsize; the others grey): (a) real parts,
    (b) frequencies, (c) the real parts zoomed on the window of the Hopf points (circles; `hopf`:
    (mode, speed m/s, frequency Hz) triples) and the model's own special speeds of the cycles
    (vertical lines; `special_speeds`: {name: speed m/s})."""
    fig, ax = new_figure(1, 3, (16, 5.6))
    re_ax, f_ax, z_ax = ax[0, 0], ax[0, 1], ax[0, 2]
    by_label = _modes_by_label(speeds, modes_per_speed)
    for key, (v, re, f) in sorted(by_label.items(), key=lambda kv: kv[0] == "other"):
        re_ax.plot(v, re, **_mode_style(key, v))
        z_ax.plot(v, re, **_mode_style(key, v, label=False))
        osc = ~(f <= 0)  # keeps the NaN gaps
        f_ax.plot(v[osc], f[osc], **_mode_style(key, v[osc], label=False))
    marks = [v for _, v, _ in hopf] + list((special_speeds or {}).values())
    lo, hi = (min(marks) - 0.6, max(marks) + 0.6) if marks else (speeds[0], speeds[-1])
    re_ax.axvspan(lo, hi, color="0.9", zorder=0, label="zoomed in (c)")
    for mode, v, f in hopf:
        style = dict(ms=11, mfc="none", mec=MODE_COLOURS.get(mode, "k"), mew=2.0, ls="none", marker="o")
        z_ax.plot([v], [0.0], label=f"Hopf {mode} {v:.3f} m/s ({f:.2f} Hz)", **style)
        f_ax.plot([v], [f], **style)
        re_ax.plot([v], [0.0], **style)
    for k, (name, v) in enumerate(sorted((special_speeds or {}).items(), key=lambda kv: kv[1])):
        z_ax.axvline(v, color="0.25", lw=1.0, ls=("--", "-.", ":")[k % 3],
                     label=f"{name.replace('_', ' ')} {v:.3f} m/s")
    for a in (re_ax, z_ax):
        a.axhline(0, color="k", lw=0.6)
    re_ax.set(xlabel="speed [m/s]", ylabel="Re(lambda) [1/s]  (> 0: unstable)", ylim=(-12, 4),
              title="(a) " + (title or "straight running"))
    f_ax.set(xlabel="speed [m/s]", ylabel="frequency [Hz]", ylim=(0, 12),
             title="(b) frequencies (the twist pair, ~35 Hz, off scale)")
    z_ax.set(xlabel="speed [m/s]", ylabel="Re(lambda) [1/s]", xlim=(lo, hi), ylim=(-0.6, 0.6),
             title="(c) zoom: Hopf points and the cycles' special speeds")
    legend_outside(re_ax, below=True, ncol=2)
    legend_outside(z_ax, below=True, ncol=1)
    return save_png(fig, path)


# ---------------------------------------------------------------------------------------------
# Time simulations (paper Figures 5-7)

def _settled_window(t, x, window_s: float):
    """(t0, mask) of the last `window_s` seconds of a run, starting at an upward zero crossing of x
    (so that runs of two models overlay in phase)."""
    start = t[-1] - window_s
    i0 = np.searchsorted(t, start - window_s)  # look for the crossing in the window before the last one
    xm = x - np.mean(x[i0:])
    up = np.nonzero((xm[i0:-1] < 0) & (xm[i0 + 1:] >= 0))[0] + i0
    up = up[t[up] <= start]
    t0 = float(t[up[-1]]) if up.size else float(start)
    return t0, (t >= t0) & (t <= t0 + window_s)


def plot_simulation(runs, path, title: str = "", growth_window_s: float | None = None,
                    window_s: float | None = None, frequencies_hz=()) -> Path:
    """Paper-style Figures 5-7 for one speed, every model on the same axes (`runs`: a
    SimulationResult, or {model label: SimulationResult}; solid, dashed, dotted in that order):
    (top) steer angle from the kick over the first `growth_window_s` s: the growth;
    (middle) zoom on the settled cycle, the last `window_s` s (default 3 periods of the lowest of
    `frequencies_hz`, else 3 s), each run shifted to an upward zero crossing of its steer angle:
    roll and yaw rate, steer and twist, the lateral specific force at both accelerometers (rear-frame
    IMU and head tube, each named with its body and position); (bottom) amplitude spectra of the last 40 %."""
    if not isinstance(runs, dict):
        runs = {"": runs}
    fig, ax = new_figure(5, 1, (11, 15.5))
    growth, rates, angles, accel, spectra = ax[0, 0], ax[1, 0], ax[2, 0], ax[3, 0], ax[4, 0]
    f_low = min([f for f in frequencies_hz if f > 0], default=None)
    window_s = window_s or (3.0 / f_low if f_low else 3.0)
    shifts = []
    for k, (label, res) in enumerate(runs.items()):
        style, name = MODEL_STYLES[k % len(MODEL_STYLES)], (label + ": ") if label else ""
        t = res.t_s
        if t.size < 16:
            growth.text(0.02, 0.9 - 0.1 * k, f"{name}{res.summary()}", transform=growth.transAxes, fontsize=8)
            continue
        early = t <= (growth_window_s or t[-1])
        for attr, colour, what in (("steer_rad", "C0", "steer delta"), ("beta_rad", "C4", "twist beta")):
            growth.plot(t[early], _envelope(t[early], np.degrees(getattr(res, attr)[early]), 1.0 / (f_low or 1.0)),
                        color=colour, label=f"{name}{what}", **style)
        t0, sel = _settled_window(t, res.steer_rad, window_s)
        shifts.append(f"{label.split(' (')[0] or 'run'}: {t0:.2f} s")
        tt = t[sel] - t0
        rates.plot(tt, np.degrees(res.roll_rate_rad_s[sel]), color="C1", label=f"{name}roll rate", **style)
        rates.plot(tt, np.degrees(res.yaw_rate_rad_s[sel]), color="C2", label=f"{name}yaw rate", **style)
        angles.plot(tt, np.degrees(res.steer_rad[sel]), color="C0", label=f"{name}steer delta", **style)
        angles.plot(tt, np.degrees(res.beta_rad[sel]), color="C4", label=f"{name}twist beta", **style)
        _accelerometers(accel, res, sel, tt, name, style)
        _spectra(spectra, res, name, style)
    if title:
        fig.suptitle(title)
    growth.set(xlabel="t [s] (kick at t = 0)", ylabel="amplitude [deg]", yscale="log",
               title="(a) growth from the kick: envelopes (largest |value| over one period)")
    rates.set(xlabel="t - t0 [s]", ylabel="[deg/s]",
              title=f"(b) the settled cycle, the last {window_s:.2f} s: roll and yaw rate\n"
              "t0 = an upward zero crossing of the steer angle (" + "; ".join(shifts) + ")")
    angles.set(xlabel="t - t0 [s]", ylabel="[deg]", title="(c) the settled cycle: steer and twist")
    accel.set(xlabel="t - t0 [s]", ylabel="[g]", title="(d) the settled cycle: lateral specific force at the "
              "accelerometers (body, x, height above the road)")
    spectra.set(xlim=(0, 15), xlabel="frequency [Hz]", ylabel="amplitude", yscale="log",
                title="(e) amplitude spectra of the last 40 % of each run")
    for a in (growth, rates, angles, accel, spectra):
        legend_outside(a)
    return save_png(fig, path)


ACCELEROMETER_COLOURS = {"imu": "C3", "head_tube": "C9"}


def channel_label(channel: dict) -> str:
    """'rear-frame IMU (rear frame, x = 0.763 m, height 0.843 m)': a channel of `SimulationResult.sensors`."""
    return (f"{channel['name']} ({channel['body']}, x = {channel['x_m']:.3f} m, "
            f"height {channel['height_m']:.3f} m)")


def _accelerometers(a, res, sel, tt, name: str, style: dict) -> None:
    """Both accelerometer channels of a run over the settled window, each named with its body and point."""
    channels = getattr(res, "sensors", None) or {"imu": {"name": "IMU", "output": "lateral_acceleration_g"}}
    for key, ch in channels.items():
        y = res.outputs.get(ch["output"])
        if y is None:
            continue
        label = channel_label(ch) if "body" in ch else ch["name"]
        a.plot(tt, np.asarray(y)[sel], color=ACCELEROMETER_COLOURS.get(key, "k"), label=f"{name}{label}", **style)


def _envelope(t, x, period_s: float):
    """The running maximum of |x| over one period (centred): the amplitude envelope of an oscillation."""
    from scipy.ndimage import maximum_filter1d

    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    return maximum_filter1d(np.abs(x), size=max(1, int(round(period_s / dt))), mode="nearest")


def _spectra(a, res, name: str, style: dict) -> None:
    from analysis.spectrum import amplitude_spectrum

    t = res.t_s
    steady = t >= t[0] + 0.6 * (t[-1] - t[0])
    for attr, label, colour in (("roll_rate_rad_s", "roll rate [deg/s]", "C1"), ("steer_rad", "steer [deg]", "C0")):
        spec = amplitude_spectrum(t[steady], getattr(res, attr)[steady] * 180 / math.pi)
        a.plot(spec.frequency_hz, spec.amplitude + 1e-12, color=colour, label=f"{name}{label}", **style)
