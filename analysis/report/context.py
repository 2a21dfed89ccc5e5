"""What the report's sections share: the section record, the run's context, number formatting."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from analysis.paper import report_numbers

# The paper's published numbers (Tomiati, Colombo, Magnani 2018), from analysis/data/tomiati2018_targets.json.
PAPER = report_numbers()
FREQ_TOL = 0.03  # relative tolerance on frequencies (the calibration issue's aim: within 3 %)
MEIJAARD = {"weave_m_s": 4.29238253634111, "capsize_m_s": 6.02426201538837}
SPEEDS = (13.5, 14.1, 15.0)


@dataclass
class Section:
    """One section of the report: title, text, a table (first row: header), figures (paths relative
    to the report folder)."""

    title: str
    text: str = ""
    table: list[list[str]] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)


@dataclass
class Context:
    """The run: the bike, its reduced model, the output folder, the mode, and the numbers recorded so
    far (`results`, written as results.json; later sections read what earlier ones recorded)."""

    bike: object
    model: object
    out: Path
    quick: bool
    full: bool
    results: dict

    def figure(self, name: str) -> tuple[Path, str]:
        rel = f"figures/{name}.png"
        return self.out / rel, rel


def fmt(x, digits: int = 4) -> str:
    """A table cell: 'none' for None, floats with `digits` decimals."""
    if x is None:
        return "none"
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def verdict(model, paper, tol) -> str:
    """'agrees' within `tol`, 'differs by ..', 'model has none', or the reason it was not computed."""
    if isinstance(model, str):  # "not computed ..."
        return model.split(" (")[0]
    if model is None:
        return "model has none"
    return "agrees" if abs(model - paper) <= tol else f"differs by {model - paper:+.3g}"


def diff(model, paper) -> str:
    if not isinstance(model, (int, float)) or isinstance(model, bool) or not isinstance(paper, (int, float)):
        return "-"
    return f"{model - paper:+.3g}"


def abs_or_none(x):
    return None if x is None else abs(x)
