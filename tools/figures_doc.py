"""Write docs/figures.md, the figure-by-figure table of the report, from a report's results.json:
    python tools/figures_doc.py report/results.json > docs/figures.md"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.report.document import markdown_table  # noqa: E402
from analysis.report.figure_table import HEADER  # noqa: E402


def main(path: str) -> None:
    results = json.loads(Path(path).read_text())
    rows = [HEADER] + [[r[h] for h in HEADER] for r in results["figures_table"]]
    print("# Paper figures 4-14, one by one\n")
    print(f"From `shimmy report{' --' + results['mode'] if results['mode'] != 'default' else ''}` on "
          f"{results['bike']['name']} (the same table is in every report; Figures 10-14 need `--full`). For each "
          "figure: what the paper shows, with its numbers; what shimmy shows, the same quantity in the same units; "
          "the verdict with its reason; the tests that check it (a strict xfail marks a miss the suite measures).\n")
    print(markdown_table(rows))


if __name__ == "__main__":
    main(sys.argv[1])
