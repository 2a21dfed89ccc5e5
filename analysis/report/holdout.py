"""The leave-one-out record of the calibration, when the repository has one for this bike
(analysis/data/holdout_<bike>_<stage>.json, written by analysis.holdout): each target predicted by
a fit that did not see it. The report reads the JSON only, so it shows whatever record is there."""
from __future__ import annotations

import json
from importlib import resources

from analysis.report.context import FREQ_TOL, TARGET_NAMES, Context, Section, fmt, verdict


def holdout_records(bike_name: str) -> list[dict]:
    """The parsed records analysis/data/holdout_<bike_name>_*.json (none: empty list)."""
    out = []
    folder = resources.files("analysis").joinpath("data")
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.startswith(f"holdout_{bike_name}_") and entry.name.endswith(".json"):
            try:
                out.append({"file": entry.name, **json.loads(entry.read_text(encoding="utf-8"))})
            except ValueError:
                continue
    return out


def _tolerance(target: str, paper: float) -> float:
    return FREQ_TOL * paper if target.endswith("_hz") else 0.05


def holdout_rows(record: dict) -> list[list[str]]:
    """One row per left-out target: paper, the value the fit without it predicts, error, verdict.
    Targets no fit of the stage used (e.g. the NS and LPC speeds of a linear-stage record) come from
    the fit to every target of the stage."""
    paper = record.get("paper", {})
    fits = {f.get("left_out"): f for f in record.get("fits", [])}
    rows = [["target", "paper", "predicted without it", "error", "tolerance", "verdict", "from"]]
    for target, p in paper.items():
        fit = fits.get(target)
        source = f"the fit without {TARGET_NAMES.get(target, target)}"
        if fit is None:
            fit, source = fits.get(None), "the fit to every target of the stage (never fitted there)"
            if fit is None or target in fit.get("fitted", []):
                continue
        value = (fit.get("achieved") or {}).get(target, (fit.get("cycle_frequencies_hz") or {}).get(target))
        tol = _tolerance(target, p)
        rows.append([TARGET_NAMES.get(target, target.replace("_", " ")), fmt(float(p), 3),
                     fmt(value, 3) if value is not None else "none (the fit lost this mode)",
                     "-" if value is None else f"{value - p:+.3f}", f"±{tol:.3g}", verdict(value, p, tol), source])
    return rows


def section_holdout(ctx: Context) -> Section | None:
    records = holdout_records(ctx.bike.name)
    if not records:
        return None
    rec = records[-1]
    rows = holdout_rows(rec)
    ctx.results["holdout"] = {"file": rec["file"], "stage": rec.get("stage"), "rows": rows}
    return Section(f"Leave-one-out: how well the fit predicts a target it did not see ({rec.get('stage')} stage)",
                   f"From the record analysis/data/{rec['file']} (the calibration repeated with each target left out "
                   f"in turn, starting from {rec.get('bike')}): the honest measure of what the calibrated model "
                   "predicts. Not recomputed by this report.", rows)
