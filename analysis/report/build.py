"""Build the report: run the sections of the mode, record their numbers, write the files."""
from __future__ import annotations

import html
import time
import traceback
from pathlib import Path

from tqdm import tqdm

from analysis.report.comparison import section_comparison
from analysis.report.context import PAPER, Context, Section
from analysis.report.sections import (section_bicycle, section_bifurcation, section_ride, section_simulations,
                                      section_stability, section_tyres, section_whipple)
from analysis.report.sections_models import (section_crosscheck, section_damping, section_frequencies,
                                             section_multibody, section_two_parameter)
from analysis.json_data import to_json_data, write_json
from bikes.atomic_files import write_text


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
    _write(out, bike.name, sections, ctx.results)
    return out / "index.html"


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("shimmy")
    except Exception:  # not installed (running from a checkout)
        return "unknown"


def _write(out: Path, bike_name: str, sections: list[Section], results: dict) -> None:
    md = [f"# shimmy report: {bike_name}", ""]
    body = [f"<h1>shimmy report: {html.escape(bike_name)}</h1>"]
    for s in sections:
        md += [f"## {s.title}", "", s.text, ""]
        body += [f"<h2>{html.escape(s.title)}</h2>", f"<p>{html.escape(s.text)}</p>"]
        if s.table:
            md.append("| " + " | ".join(_md_cell(c) for c in s.table[0]) + " |")
            md.append("|" + "---|" * len(s.table[0]))
            md += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in s.table[1:]]
            md.append("")
            body.append("<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in s.table[0]) + "</tr>")
            body += ["<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in s.table[1:]]
            body.append("</table>")
        for f in s.figures:
            md += [f"![{s.title}]({f})", ""]
            body.append(f'<img src="{html.escape(f)}" alt="{html.escape(s.title)}">')
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
             "td,th{border:1px solid #999;padding:2px 6px;font-size:90%}img{max-width:100%}")
    # After loading, the page records how many of its figures decoded (checked by a headless-browser test).
    script = ("<script>window.addEventListener('load',function(){var i=document.images,n=0;"
              "for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0)n++;}"
              "document.body.setAttribute('data-images-loaded',n+'/'+i.length);});</script>")
    page = f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>shimmy report</title><style>{style}</style>" \
           f"{script}</head><body>{''.join(body)}</body></html>"
    write_text(out / "index.html", page)
    write_text(out / "report.md", "\n".join(md))
    write_json(out / "results.json", results, indent=1, default=str)


def _md_cell(text: str) -> str:
    """A Markdown table cell: a literal '|' (e.g. |roll| in a reason) must not split the cell."""
    return str(text).replace("|", "\\|")
