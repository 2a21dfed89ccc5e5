"""Every shipped scenario runs on the Exudyn multibody bicycle, in one simulation, through the function
the command line uses (`analysis.rides.run_scenario`)."""
import numpy as np
import pytest

import exudyn  # noqa: E402,F401  (a core dependency: missing, it fails the run instead of skipping)

from analysis.rides import run_scenario  # noqa: E402
from bikes.result import COMPLETED  # noqa: E402
from scenarios import available_scenarios, load_scenario  # noqa: E402


@pytest.mark.parametrize("name", available_scenarios())
def test_shipped_scenario_runs_3_s_on_the_multibody(name):
    sc = load_scenario(name)
    ride = run_scenario(sc.with_changes(duration_s=3.0), model_kind="multibody")
    sim = ride.simulation
    assert sim.status == COMPLETED, sim.message
    assert sim.t_s[-1] == pytest.approx(3.0)
    # the rear wheel holds the scenario's speed profile throughout the one run
    expected = np.array([sc.profile.speed_m_s(t) for t in sim.t_s])
    assert np.abs(sim.speed_m_s - expected).max() < 1e-6 * expected.max()
    if sc.disturbance is not None and sc.disturbance.std > 0:
        assert sim.parameters["disturbance"] == sc.disturbance.to_dict()
