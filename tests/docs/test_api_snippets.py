"""docs/api.md: every Python snippet runs as it stands, each is under 10 lines, and every function it
calls has a real docstring (a sentence that says what it does, not a pointer elsewhere)."""
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
API = (ROOT / "docs" / "api.md").read_text()
SNIPPETS = re.findall(r"```python\n(.*?)```", API, re.S)


def test_the_page_has_the_four_jobs():
    assert len(SNIPPETS) == 4
    for heading in ("## Load a bike", "## Get the Hopf speeds", "## Simulate", "## Draw the Figure 8 diagram"):
        assert heading in API


@pytest.mark.parametrize("code", SNIPPETS, ids=["load", "hopf", "simulate", "figure8"])
def test_snippet_runs(code, tmp_path):
    lines = [x for x in code.splitlines() if x.strip() and not x.startswith(("import ", "from "))]
    assert len(lines) < 10, lines
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "HOME": str(Path.home())}, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip()
    if "figure8.png" in code:
        assert (tmp_path / "figure8.png").read_bytes()[:4] == b"\x89PNG"


def _documented():
    from analysis.bifurcation import OneParameterDiagram, one_parameter_diagram
    from analysis.regimes import classify
    from analysis.stability import hopf_points
    from bikes import available_bikes, load_bike
    from bikes.reduced import ReducedBicycle
    from bikes.result import SimulationResult

    return (available_bikes, load_bike, hopf_points, ReducedBicycle, ReducedBicycle.straight_running_jacobian,
            ReducedBicycle.simulate, classify, SimulationResult.summary, one_parameter_diagram,
            OneParameterDiagram.plot, OneParameterDiagram.to_dict)


@pytest.mark.parametrize("func", _documented(), ids=lambda f: f.__qualname__)
def test_named_functions_have_real_docstrings(func):
    assert func.__qualname__.split(".")[-1] in API
    doc = inspect.getdoc(func) or ""
    assert len(doc) >= 40 and not doc.lower().startswith(("see ", "simulate;")), (func.__qualname__, doc)
