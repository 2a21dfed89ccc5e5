"""The report's multibody work in a second process, so that the two cores of a laptop share it with
the reduced-model sections: the constant-speed runs of the time-simulation figures, then the
multibody Hopf speeds and the ramp onset of both models. The sections wait for what they need
(`MultibodyJobs.runs`, `.models`); a failure there fails only the section that needs it."""
from __future__ import annotations

import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor


def _runs(bike, runs_s: dict) -> dict:
    from bikes.multibody import MultibodyBicycle

    model = MultibodyBicycle(bike, contact="tyre")
    return {v: model.simulate(v, duration) for v, duration in sorted(runs_s.items())}


def _models(bike, hopf_start_m_s: dict) -> dict:
    from analysis.compare import DEFAULT_RAMP, ONSET_THRESHOLD_DEG, compare_onset, multibody_hopf_speeds

    hopf = multibody_hopf_speeds(bike, hopf_start_m_s)
    onset = compare_onset(bike, DEFAULT_RAMP, isolate=False, thresholds_deg=(ONSET_THRESHOLD_DEG,))
    return {"hopf": hopf, "onset": onset}


def reduced_hopf_start(model) -> dict:
    """{mode: speed m/s} of the reduced model's wobble Hopf point (unstable above) and weave Hopf point
    (stable above): where the multibody identification starts."""
    import numpy as np

    from analysis.stability import REDUCED_ANGLES, hopf_points

    pts = hopf_points(model.straight_running_jacobian, np.linspace(1.0, 30.0, 117), REDUCED_ANGLES)
    return {mode: next((p.speed_m_s for p in pts if p.mode == mode and p.stable_above == stable), None)
            for mode, stable in (("wobble", False), ("weave", True))}


class MultibodyJobs:
    """One worker process (spawned: no fork of the progress thread) running `_runs` then `_models`."""

    def __init__(self, bike, runs_s: dict | None, hopf_start_m_s: dict | None):
        self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
        self.runs: Future | None = self._pool.submit(_runs, bike, runs_s) if runs_s else None
        self.models: Future | None = (self._pool.submit(_models, bike, hopf_start_m_s)
                                      if hopf_start_m_s is not None else None)

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
