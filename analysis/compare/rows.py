"""One compared quantity (`Row`): reduced, multibody, their difference, tolerance and verdict."""
from __future__ import annotations

from dataclasses import dataclass


from analysis.compare.common import DIFFERS, HOLDS, NA, is_number
from analysis.json_data import to_json_data as jsonable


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
        if is_number(self.reduced) and is_number(self.multibody):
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
            return pct(self.relative), f"{100 * self.tolerance:g} %"
        if self.kind == "absolute":
            return ("-" if self.difference is None else f"{self.difference:+.4g} {self.unit}",
                    f"{self.tolerance:g} {self.unit}")
        return "-", "same"

    def to_dict(self) -> dict:
        return {"quantity": self.quantity, "speed_m_s": self.speed_m_s, "unit": self.unit,
                "reduced": jsonable(self.reduced), "multibody": jsonable(self.multibody),
                "difference": self.difference, "relative_difference": self.relative,
                "tolerance": self.tolerance, "tolerance_kind": self.kind, "verdict": self.verdict,
                "reason": self.reason}



def judge(reduced, multibody, tolerance, kind="relative") -> str:
    if not (is_number(reduced) and is_number(multibody)):
        return NA
    d = float(multibody) - float(reduced)
    if kind == "relative":
        return HOLDS if abs(d) <= tolerance * abs(float(reduced)) else DIFFERS
    return HOLDS if abs(d) <= tolerance else DIFFERS


def fmt(x, digits=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if is_number(x):
        return f"{float(x):.{digits}g}"
    return str(x)


def pct(x) -> str:
    return "-" if x is None else f"{100 * x:+.2f} %"
