"""Build the report: run the sections of the mode, record their numbers, write the files."""
from __future__ import annotations

import time
import traceback
from pathlib import Path

from tqdm import tqdm

from analysis.report.comparison import section_comparison
from analysis.report.context import PAPER, Context, Section
from analysis.report.document import ReportDocument, write_report
from analysis.report.sections import (section_bicycle, section_bifurcation, section_ride, section_simulations,
                                      section_stability, section_tyres, section_whipple)
from analysis.report.sections_models import (section_crosscheck, section_damping, section_frequencies,
                                             section_multibody, section_two_parameter)
from analysis.json_data import to_json_data


# (key, builder, modes it runs in): "quick" leaves out the multibody runs, "full" adds Figures 10-14.
ALL, NOT_QUICK, FULL = ("quick", "default", "full"), ("default", "full"), ("full",)
SECTIONS = (("bicycle", section_bicycle, ALL), ("tyres", section_tyres, ALL), ("stability", section_stability, ALL),
            ("bifurcation", section_bifurcation, ALL), ("two_parameter", section_two_parameter, FULL),
            ("frequencies", section_frequencies, FULL), ("damping", section_damping, FULL),
            ("simulations", section_simulations, ALL), ("ride", section_ride, ALL),
            ("multibody", section_multibody, NOT_QUICK), ("crosscheck", section_crosscheck, FULL),
            ("comparison", section_comparison, ALL),
            ("whipple", section_whipple, ALL))


def build_report(bike, out_dir, quick: bool = False, full: bool = False) -> Path:
    """Write the report of `bike` (a `bikes.Bike`, or a shipped name / TOML path) into `out_dir`;
    returns the path of its index.html."""
    from bikes import Bike, load_bike
    from bikes.reduced import ReducedBicycle

    started = time.time()
    out = Path(out_dir)
    bike = bike if isinstance(bike, Bike) else load_bike(bike)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    ctx = Context(bike=bike, model=ReducedBicycle(bike), out=out, quick=quick, full=full,
                  results={"version": _version(), "bike": bike.to_dict(), "paper": to_json_data(PAPER),
                           "mode": "quick" if quick else "full" if full else "default", "section_times_s": {}})
    sections: list[Section] = []
    mode = ctx.results["mode"]
    bar = tqdm([s for s in SECTIONS if mode in s[2]], desc="shimmy report", unit="section")
    for key, make, _ in bar:
        bar.set_postfix_str(key)
        t0 = time.time()
        try:
            sections.append(make(ctx))
        except Exception as exc:  # one failing section must not lose the others; the page says what failed
            sections.append(Section(f"{key} (failed)", f"{type(exc).__name__}: {exc}"))
            ctx.results.setdefault("errors", {})[key] = traceback.format_exc()
        ctx.results["section_times_s"][key] = time.time() - t0
    ctx.results["run_time_s"] = time.time() - started
    return write_report(ReportDocument(bike.name, sections, ctx.results), out)


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("shimmy")
    except Exception:  # not installed (running from a checkout)
        return "unknown"
