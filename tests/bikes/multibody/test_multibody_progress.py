"""A multibody run shows a bar of simulated time on stderr when asked, and nothing by default."""

import exudyn  # noqa: E402,F401  (a core dependency: missing, it fails the run instead of skipping)

from bikes import load_bike  # noqa: E402
from bikes.multibody import MultibodyBicycle  # noqa: E402


def test_progress_bar_only_when_asked(capfd):
    model = MultibodyBicycle(load_bike("racing-hands-on"), contact="tyre")
    model.simulate(15.0, 0.3)
    assert capfd.readouterr().err == ""
    model.simulate(15.0, 0.3, progress=True)
    err = capfd.readouterr().err
    assert "multibody" in err and "/0.3 s simulated" in err
