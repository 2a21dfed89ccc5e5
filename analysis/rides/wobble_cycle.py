"""The wobble limit cycle as a reference amplitude for the relative onset criterion
(`wobble_cycle_reference`): continued in speed from the wobble Hopf point of straight running."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
