"""Figures (matplotlib, headless). Each function writes a PNG and returns its path."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def new_figure(rows: int, cols: int, size, sharex: bool = False):
    """A headless matplotlib Figure (no pyplot state) and its (rows, cols) axes array."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, constrained_layout=True)
    return fig, fig.subplots(rows, cols, squeeze=False, sharex=sharex)


def save_png(fig, path, dpi: int = 110) -> Path:
    """Write a figure as PNG atomically (`bikes.atomic_files.write_png`)."""
    from bikes.atomic_files import write_png

    return write_png(fig, path, dpi=dpi)


def plot_simulation(result, path, title: str = "", t_window_s: float = 3.0) -> Path:
    """Paper-style Figures 5-7: roll and yaw rate, steer and beta over the last `t_window_s` seconds,
    and the amplitude spectra of the steady part."""
    from analysis.spectrum import amplitude_spectrum

    fig, ax = new_figure(3, 1, (8, 9))
    t = result.t_s
    if t.size < 16:
        ax[0, 0].text(0.5, 0.5, result.summary(), ha="center", transform=ax[0, 0].transAxes)
        return save_png(fig, path)
    sel = t >= t[-1] - t_window_s
    ax[0, 0].plot(t[sel], np.degrees(result.roll_rate_rad_s[sel]), label="roll rate")
    ax[0, 0].plot(t[sel], np.degrees(result.yaw_rate_rad_s[sel]), label="yaw rate")
    ax[0, 0].set(xlabel="t [s]", ylabel="[deg/s]", title=title or result.summary())
    ax[0, 0].legend(loc="upper right")
    ax[1, 0].plot(t[sel], np.degrees(result.steer_rad[sel]), label="steer delta")
    ax[1, 0].plot(t[sel], np.degrees(result.beta_rad[sel]), label="twist beta")
    ax[1, 0].set(xlabel="t [s]", ylabel="[deg]")
    ax[1, 0].legend(loc="upper right")
    steady = t >= t[0] + 0.6 * (t[-1] - t[0])
    for name, label, scale in (("roll_rate_rad_s", "roll rate [deg/s]", 180 / math.pi),
                               ("yaw_rate_rad_s", "yaw rate [deg/s]", 180 / math.pi),
                               ("steer_rad", "steer [deg]", 180 / math.pi),
                               ("beta_rad", "beta [deg]", 180 / math.pi)):
        spec = amplitude_spectrum(t[steady], getattr(result, name)[steady] * scale)
        ax[2, 0].semilogy(spec.frequency_hz, spec.amplitude + 1e-12, label=label)
    ax[2, 0].set(xlim=(0, 15), xlabel="frequency [Hz]", ylabel="amplitude")
    ax[2, 0].legend(loc="upper right", fontsize=8)
    return save_png(fig, path)


def plot_eigenvalues(speeds, eigenvalues, path, title: str = "") -> Path:
    """Real parts and frequencies of the straight-running eigenvalues against speed."""
    fig, ax = new_figure(1, 2, (10, 4))
    for v, ev in zip(speeds, eigenvalues):
        ev = np.asarray(ev)
        ax[0, 0].plot(np.full(ev.size, v), ev.real, "k.", ms=2)
        osc = ev[ev.imag > 1e-9]
        ax[0, 1].plot(np.full(osc.size, v), osc.imag / (2 * math.pi), "k.", ms=2)
    ax[0, 0].axhline(0, color="r", lw=0.8)
    ax[0, 0].set(xlabel="speed [m/s]", ylabel="Re(lambda) [1/s]", ylim=(-15, 10), title=title)
    ax[0, 1].set(xlabel="speed [m/s]", ylabel="frequency [Hz]", ylim=(0, 15))
    return save_png(fig, path)
