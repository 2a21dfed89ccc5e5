"""`shimmy report`: the paper's numbers next to ours, as HTML, Markdown, PNG figures and JSON.

One function per section (`sections`: every mode; `sections_models`: the multibody and the paper's
Figures 10-14; `comparison`: the table against the paper); each computes what it shows in this run
(no number in a "model" column comes from the paper) and records its numbers in results.json. A
section whose machinery is not available says so instead of failing the report. `build` runs them.
"""
from analysis.report.build import SECTIONS, build_report
from analysis.report.context import PAPER, Context, Section

__all__ = ["PAPER", "SECTIONS", "Context", "Section", "build_report"]
