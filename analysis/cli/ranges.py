"""The one grammar of numbers on the command line, and its parser.

    START:STOP:STEP   inclusive grid (STOP >= START, STEP > 0), e.g. 5:25:2.5
    START:STOP        the same with the option's default step, where it has one
    a,b,c             a list, in the order given

Every parse names the option in its error (a `UsageError`: field, what is wrong, what is
allowed) and caps the number of points (`MAX_POINTS` unless the option sets its own cap): a
grid of 1e18 points is refused before it is built, with the cap in the message. Grid values are
rounded to 12 decimals, so that 0:1:0.1 gives 0.3, not 0.30000000000000004.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

from analysis.cli.errors import UsageError
from bikes.physical_ranges import RANGES, Range

MAX_POINTS = int(RANGES["grid_points"].high)  # the default cap on the number of values of one option


def bounds(quantity: str) -> dict:
    """The keyword bounds (low, high, low_open, high_open, unit) of `RANGES[quantity]`, for the parsers below."""
    r = RANGES[quantity]
    return {"low": r.low, "high": r.high, "low_open": r.low_open, "high_open": r.high_open, "unit": r.unit}


def number(quantity: str):
    """An argparse `type` for one number of `RANGES[quantity]` (an int for a count): a value outside
    is refused at parse time, naming the option and the range."""
    r = RANGES[quantity]
    allowed = f"must be {r.describe()}" + (f" ({r.what})" if r.what else "")

    def parse(text: str):
        try:
            value = int(text) if r.integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"got {text!r}; {allowed}") from None
        if not r.contains(value):
            raise argparse.ArgumentTypeError(f"got {text}; {allowed}")
        return value

    parse.__name__ = quantity  # argparse names the type in some messages
    parse.quantity = quantity
    return parse


@dataclass(frozen=True)
class Grid:
    """START:STOP:STEP (inclusive)."""

    start: float
    stop: float
    step: float

    @property
    def count(self) -> float:
        """Number of points (a float: inf for an absurd grid, compared with the cap before use)."""
        ratio = (self.stop - self.start) / self.step
        return math.floor(ratio + 1e-9) + 1.0 if math.isfinite(ratio) else math.inf

    def values(self) -> list[float]:
        return [round(self.start + self.step * k, 12) for k in range(int(self.count))]


def _floats(text: str, sep: str) -> list[float] | None:
    try:
        return [float(p) for p in str(text).split(sep)]
    except ValueError:
        return None


def _describe(low, high, low_open, high_open, unit) -> str:
    """'a finite number in (0, 40] m/s' (the wording of `bikes.physical_ranges.Range`), '' if unbounded."""
    if low is None and high is None:
        return ""
    return Range(low, high, unit, low_open=low_open, high_open=high_open).describe()


def check_values(values, field: str, *, low=None, high=None, low_open=False, high_open=False, unit="") -> list[float]:
    """`values` unchanged if each lies in the bounds, else a UsageError naming the first outside."""
    for v in values:
        bad = ((low is not None and (v <= low if low_open else v < low))
               or (high is not None and (v >= high if high_open else v > high)))
        if bad:
            raise UsageError(field, f"got {v:g}",
                             "every value must be " + _describe(low, high, low_open, high_open, unit))
    return list(values)


def parse_grid(text: str, field: str, default_step: float | None = None, max_points: int = MAX_POINTS) -> Grid:
    """'START:STOP:STEP' (or 'START:STOP' with `default_step`) as a Grid, checked and capped."""
    form = "START:STOP:STEP" + (" or START:STOP" if default_step is not None else "")
    parts = _floats(text, ":")
    if parts is not None and len(parts) == 2 and default_step is not None:
        parts.append(float(default_step))
    if (parts is None or len(parts) != 3 or not all(math.isfinite(x) for x in parts)
            or parts[2] <= 0 or parts[1] < parts[0]):
        raise UsageError(field, f"malformed range {text!r}", f"expected {form} with STOP >= START and STEP > 0")
    grid = Grid(*parts)
    if not grid.count <= max_points:
        count = f"{grid.count:.3g}" if math.isfinite(grid.count) else "too many"
        raise UsageError(field, f"{text!r} has {count} points", f"at most {max_points} (the option's cap)")
    return grid


def parse_range(text: str, field: str, default_step: float | None = None, *, max_points: int = MAX_POINTS,
                quantity: str | None = None, low=None, high=None, low_open=False, high_open=False,
                unit="") -> list[float]:
    """'START:STOP:STEP' (inclusive), 'START:STOP' (with `default_step`) or 'a,b,c' as a list of floats,
    each within the bounds (those of `RANGES[quantity]` when given), at most `max_points` of them."""
    if quantity is not None:
        low, high, low_open, high_open, unit = bounds(quantity).values()
    text = str(text)
    if ":" in text:
        values = parse_grid(text, field, default_step, max_points).values()
    else:
        values = _floats(text, ",") if text.strip() else None
        if values is None or not all(math.isfinite(v) for v in values):
            form = "START:STOP:STEP" + (" or START:STOP" if default_step is not None else "")
            raise UsageError(field, f"malformed range {text!r}",
                             f"expected {form} with STOP >= START and STEP > 0, or a comma-separated list a,b,c")
        if len(values) > max_points:
            raise UsageError(field, f"{len(values)} values", f"at most {max_points} (the option's cap)")
    return check_values(values, field, low=low, high=high, low_open=low_open, high_open=high_open, unit=unit)


def parse_list(text: str, field: str, *, count: int | None = None, sep: str = ",", names: str = "a,b,c",
               max_points: int = MAX_POINTS, quantity: str | None = None, low=None, high=None, low_open=False,
               high_open=False, unit="") -> list[float]:
    """A list 'a,b,c' (`count` values if given; `names` spells the expected form) of finite numbers,
    within the bounds (those of `RANGES[quantity]` when given)."""
    if quantity is not None:
        low, high, low_open, high_open, unit = bounds(quantity).values()
    values = _floats(text, sep) if str(text).strip() else None
    ok = values is not None and all(math.isfinite(v) for v in values) and (count is None or len(values) == count)
    if not ok:
        n = f"{count} numbers " if count is not None else "numbers "
        raise UsageError(field, f"malformed value {text!r}", f"expected {n}{names}")
    if len(values) > max_points:
        raise UsageError(field, f"{len(values)} values", f"at most {max_points} (the option's cap)")
    return check_values(values, field, low=low, high=high, low_open=low_open, high_open=high_open, unit=unit)


def parse_interval(text: str, field: str, *, quantity: str | None = None, low=None, high=None, low_open=False,
                   unit="") -> tuple[float, float]:
    """'START:STOP' (or 'START,STOP') with START < STOP, both within the bounds (those of
    `RANGES[quantity]` when given)."""
    high_open = False
    if quantity is not None:
        low, high, low_open, high_open, unit = bounds(quantity).values()
    sep = ":" if ":" in str(text) else ","
    parts = _floats(text, sep)
    allowed = _describe(low, high, low_open, high_open, unit)
    expected = "expected START:STOP with START < STOP" + (f", both {allowed}" if allowed else "")
    if parts is None or len(parts) != 2 or not all(math.isfinite(x) for x in parts):
        raise UsageError(field, f"malformed interval {text!r}", expected)
    if parts[0] >= parts[1]:
        raise UsageError(field, f"{'empty' if parts[0] == parts[1] else 'inverted'} interval {text!r}", expected)
    check_values(parts, field, low=low, high=high, low_open=low_open, high_open=high_open, unit=unit)
    return parts[0], parts[1]
