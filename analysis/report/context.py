"""What the report's sections share: the section record, the run's context, number formatting."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from analysis.paper import report_numbers

# The paper's published numbers (Tomiati, Colombo, Magnani 2018), from analysis/data/tomiati2018_targets.json.
PAPER = report_numbers()
FREQ_TOL = 0.03  # relative tolerance on frequencies (the calibration issue's aim: within 3 %)
MEIJAARD = {"weave_m_s": 4.29238253634111, "capsize_m_s": 6.02426201538837}
SPEEDS = (13.5, 14.1, 15.0)


@dataclass
class Section:
    """One section of the report: title, text, a table (first row: header), figures (paths relative
    to the report folder), a list of points (after the text)."""

    title: str
    text: str = ""
    table: list[list[str]] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    bullets: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class RunSettings:
    """What a report mode computes. Multibody runs: the speeds (m/s) and their lengths (s of
    simulated time: long enough to show the growth from the kick and some settled cycles; the 14.1 m/s
    run needs 480 s to settle, ~2 min of CPU at today's multibody speed, so only --full has it).
    Hysteresis: the accelerations of the ramps (m/s^2; None: the bike's sweep scenario as shipped) and
    whether the constant-speed (quasi-static) check runs; the multibody's ramps (m/s^2; empty: not
    run): the same study on the Exudyn model costs 40 + 1.6 / a s of ride per ramp (0.001-0.005 m/s^2:
    3035 s of ride, ~6-12 min at 4-8x real time on a shared core), so only --full has it."""

    eigenvalue_speeds: int
    multibody_runs_s: dict
    hysteresis_accelerations_m_s2: tuple | None
    quasi_static_check: bool
    multibody_hysteresis_accelerations_m_s2: tuple = ()


SETTINGS = {
    "quick": RunSettings(59, {}, (0.002, 0.005), False),
    # the loops that close on the shipped sweep, 0.001-0.005 m/s^2, and one that does not (0.01)
    "default": RunSettings(117, {13.5: 60.0, 15.0: 40.0}, (0.001, 0.002, 0.003, 0.005, 0.01), False),
    "full": RunSettings(117, {13.5: 120.0, 14.1: 480.0, 15.0: 120.0}, None, True, (0.001, 0.002, 0.005)),
}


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
    settings: RunSettings = SETTINGS["default"]
    say: Callable[[str], None] = lambda text: None  # names the step under way (the progress bar)
    scratch: dict = field(default_factory=dict)  # what the summary sections share, not written out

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


# The calibration's targets (keys of bikes/data/*.calibration.json "targets") in words, with units.
TARGET_NAMES = {"H_wobble_m_s": "wobble Hopf speed", "H_weave_m_s": "weave Hopf speed",
                "wobble_frequency_hz": "wobble frequency at the wobble Hopf point",
                "weave_frequency_13_5_hz": "linear weave frequency at 13.5 m/s",
                "NS_wobble_m_s": "NS of the wobble cycle",
                "NS_weave_m_s": "NS of the weave cycle", "LPC_weave_m_s": "fold (LPC) of the weave cycle"}


def words(items) -> str:
    """'a', 'a and b', 'a, b and c' (prose, not a Python list)."""
    items = [str(x) for x in items]
    if len(items) <= 1:
        return "".join(items) or "none"
    return ", ".join(items[:-1]) + " and " + items[-1]
