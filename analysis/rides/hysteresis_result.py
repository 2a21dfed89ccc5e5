"""What the hysteresis study returns: one `SweepRun` per ramp and the `HysteresisResult`."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from analysis.rides.wobble_cycle import WobbleCycleReference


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
            return (f"wobble-band envelope >= {self.onset_fraction:g} x the wobble cycle's "
                    "lateral-acceleration amplitude")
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
            lines.append(f"{r.acceleration_m_s2:>10.3g} {r.status:>9} {f(r.onset_speed_m_s):>12} "
                         f"{r.onset_phase or '-':>9} "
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
