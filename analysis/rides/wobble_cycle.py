"""The wobble limit cycle as a reference amplitude for the relative onset criterion
(`wobble_cycle_reference`): continued in speed from the wobble Hopf point of straight running
(reduced model). The multibody's own reference, from constant-speed rides on its cycle:
`analysis.rides.wobble_cycle_rides`."""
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
    part of the branch that is monotone in speed from the Hopf point (held constant outside it).

    `start_states`: one state of each tabulated orbit (phase 0, the reduced model's 12 states, rows
    in `bikes.reduced.STATE_NAMES` order), where the multibody's rides on its own cycle start.
    `source` says how the table was obtained; a reference measured by rides
    (`wobble_cycle_rides.cycle_reference_from_rides`) also carries each speed's growth rate of a
    weave perturbation on the cycle (`weave_growth_per_s`, its sign changes at the NS point) and
    what the rides cost (`cost`)."""

    hopf_speed_m_s: float
    speeds_m_s: np.ndarray
    amplitude_g: np.ndarray
    frequency_hz: np.ndarray
    stable: np.ndarray
    ns_speeds_m_s: list
    lpc_speeds_m_s: list
    start_states: np.ndarray | None = None
    source: str = "continuation of the reduced model's wobble cycle from its Hopf point"
    weave_growth_per_s: np.ndarray | None = None
    ns_brackets_m_s: list | None = None  # rides: the grid speeds either side of each NS speed
    cost: dict | None = None

    @property
    def ns_speed_m_s(self) -> float | None:
        """The NS point of the wobble cycle nearest the Hopf point (v_NSwo of the paper), or None."""
        return self.ns_speeds_m_s[0] if self.ns_speeds_m_s else None

    def amplitude_at(self, speed_m_s):
        return np.interp(np.asarray(speed_m_s, float), self.speeds_m_s, self.amplitude_g)

    def to_dict(self) -> dict:
        d = {"hopf_speed_m_s": self.hopf_speed_m_s, "ns_speed_m_s": self.ns_speed_m_s,
             "ns_speeds_m_s": list(self.ns_speeds_m_s), "lpc_speeds_m_s": list(self.lpc_speeds_m_s),
             "speeds_m_s": self.speeds_m_s.tolist(), "amplitude_g": self.amplitude_g.tolist(),
             "frequency_hz": self.frequency_hz.tolist(), "stable": self.stable.tolist(), "source": self.source,
             "note": ("fundamental of the lateral acceleration on the continued wobble cycle"
                      if self.weave_growth_per_s is None else
                      "median wobble-band envelope of the lateral acceleration of constant-speed rides on the cycle")}
        if self.weave_growth_per_s is not None:
            d.update(weave_growth_per_s=self.weave_growth_per_s.tolist(), ns_brackets_m_s=self.ns_brackets_m_s,
                     cost=self.cost)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "WobbleCycleReference":
        """The inverse of `to_dict` (the start states are not stored)."""
        arr = lambda key: None if d.get(key) is None else np.asarray(d[key], float)  # noqa: E731
        return cls(hopf_speed_m_s=d["hopf_speed_m_s"], speeds_m_s=arr("speeds_m_s"), amplitude_g=arr("amplitude_g"),
                   frequency_hz=arr("frequency_hz"), stable=np.asarray(d["stable"], bool),
                   ns_speeds_m_s=list(d["ns_speeds_m_s"]), lpc_speeds_m_s=list(d["lpc_speeds_m_s"]),
                   source=d["source"], weave_growth_per_s=arr("weave_growth_per_s"),
                   ns_brackets_m_s=d.get("ns_brackets_m_s"), cost=d.get("cost"))

    def start_state(self, speed_m_s: float) -> dict:
        """{reduced state name: value} on the tabulated orbit nearest `speed_m_s`."""
        from bikes.reduced_states import STATE_NAMES

        if self.start_states is None:
            raise ValueError("this wobble-cycle reference carries no orbit states")
        k = int(np.argmin(np.abs(self.speeds_m_s - speed_m_s)))
        return {name: float(x) for name, x in zip(STATE_NAMES, self.start_states[k])}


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
    v, amp, freq, x0 = [], [], [], []
    for k in range(len(branch)):
        c = branch.cycle(k)
        states = c.evaluate(tau)
        la = model.outputs(tau * c.period, states, np.full(n, c.parameter))["lateral_acceleration_g"]
        x0.append(states[:, 0])
        v.append(float(c.parameter))
        amp.append(2.0 * abs(np.fft.rfft(la)[1]) / n)
        freq.append(1.0 / float(c.period))
    v, amp, freq, x0 = np.array(v), np.array(amp), np.array(freq), np.array(x0)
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
                                frequency_hz=pick(freq), stable=pick(stable), ns_speeds_m_s=ns, lpc_speeds_m_s=lpc,
                                start_states=pick(x0))
