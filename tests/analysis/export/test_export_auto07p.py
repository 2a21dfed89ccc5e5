"""AUTO-07p export: the C file compiled with gcc (stub main, no AUTO) against the model."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from analysis.export import export_model

FROZEN_BIKE = Path(__file__).resolve().parents[1] / "bifurcation" / "racing_frozen.toml"

STUB = r"""
#define SHIMMY_STANDALONE
#include "%s"
#include <stdio.h>
int main(void)
{
  double u[12], par[36], f[12], dfdu[144], dfdp[12 * 36];
  int icp[2] = {0, 10}, i;
  while (1) {
    for (i = 0; i < 12; i++) if (scanf("%%lf", &u[i]) != 1) return 0;
    for (i = 0; i < 3; i++) if (scanf("%%lf", &par[i]) != 1) return 0;
    func(12, u, icp, par, 2, f, dfdu, dfdp);
    for (i = 0; i < 12; i++) printf("%%.17g\n", f[i]);
    for (i = 0; i < 144; i++) printf("%%.17g\n", dfdu[i]);
    for (i = 0; i < 36; i++) printf("%%.17g\n", dfdp[i]);
  }
}
"""


@pytest.fixture(scope="module")
def model():
    from bikes import load_bike
    from bikes.reduced import ReducedBicycle

    return ReducedBicycle(load_bike(FROZEN_BIKE, {"c_delta_Nms_rad": 2.0}))


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed")
def test_c_file_matches_the_model(model, tmp_path):
    paths = export_model(model, "auto07p", tmp_path, name="bike")
    names = {p.name for p in paths}
    assert {"bike.c", "c.bike.eq", "c.bike.po", "bike.auto"} <= names
    eq = (tmp_path / "c.bike.eq").read_text()
    assert "IPS = 1" in eq and "ICP = [1]" in eq and "JAC = 1" in eq
    po = (tmp_path / "c.bike.po").read_text()
    assert "IPS = 2" in po and "ICP = [1, 11]" in po and "ISP = 2" in po
    (tmp_path / "stub.c").write_text(STUB % (tmp_path / "bike.c"))
    exe = tmp_path / "stub"
    subprocess.run(["gcc", "-O2", "-Wall", "-Werror", "-o", str(exe), str(tmp_path / "stub.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    rng = np.random.default_rng(3)
    cases = []
    for _ in range(20):
        x = rng.normal(size=12) * rng.choice([0.01, 0.1, 0.5])
        p = np.array([rng.uniform(1, 30), rng.uniform(2000, 8000), rng.uniform(0, 10)])
        cases.append((x, p))
    text = "\n".join(" ".join(repr(float(v)) for v in np.concatenate([x, p])) for x, p in cases)
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    vals = np.array([float(s) for s in out.split()]).reshape(len(cases), 12 + 144 + 36)
    for (x, p), row in zip(cases, vals):
        f, J, dp = row[:12], row[12:156].reshape(12, 12, order="F"), row[156:].reshape(12, 3, order="F")
        ref = model.f(x, p)
        assert np.max(np.abs(f - ref)) <= 1e-12 * np.max(np.abs(ref))
        Jr = model.fx(x, p)
        assert np.max(np.abs(J - Jr)) <= 1e-12 * np.max(np.abs(Jr))
        Pr = model.fp(x, p)
        assert np.max(np.abs(dp - Pr)) <= 1e-12 * np.max(np.abs(Pr))
    # stpnt: the straight-running equilibrium
    assert "for (i = 0; i < ndim; i++) u[i] = 0.0;" in (tmp_path / "bike.c").read_text()


def _auto_ready() -> bool:
    return all(shutil.which(t) for t in ("auto-07p", "gfortran", "gcc"))


@pytest.mark.skipif(not _auto_ready(),
                    reason="needs Debian's auto-07p and gfortran (apt-get install auto-07p gfortran)")
def test_auto07p_runs_the_export_and_agrees_with_ours(tmp_path):
    """The exported files run unchanged in AUTO-07p (its own script, its own constants), and its
    HB, TR (Neimark-Sacker) and LP points equal our H, NS and LPC speeds to 1e-6 m/s."""
    import json
    import os

    from bikes import load_bike
    from bikes.reduced import ReducedBicycle

    from analysis.bifurcation import one_parameter_diagram

    model = ReducedBicycle(load_bike("racing-hands-on"))
    export_model(model, "auto07p", tmp_path)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    run = subprocess.run(["auto-07p", "racing_hands_on.auto"], cwd=tmp_path, capture_output=True, text=True,
                         env=env, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    line = [s for s in run.stdout.splitlines() if s.startswith("SHIMMY_AUTO_RESULT ")]
    assert line, run.stdout[-2000:] + run.stderr[-2000:]
    auto = json.loads(line[0].split(" ", 1)[1])["points"]
    ours = one_parameter_diagram(model, (5.0, 25.0), progress=False)
    kinds = {"HB": "H", "TR": "NS", "LP": "LPC"}
    theirs = sorted((kinds[p["type"]], p["speed_m_s"]) for p in auto if p["type"] in kinds)
    mine = sorted((p.type, p.speed_m_s) for p in ours.points if p.type in kinds.values())
    assert [t for t, _ in theirs] == [t for t, _ in mine] and len(mine) == 5
    for (t, a), (_, b) in zip(theirs, mine):
        assert abs(a - b) < 1e-6, (t, a, b)
