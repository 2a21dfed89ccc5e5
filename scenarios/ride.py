"""Simulating a ride: a model driven by a speed profile, optionally disturbed by random kicks.

Road disturbances of the dynamics. A deterministic simulation started near straight running decays
towards it (or grows from it) exponentially and without floor: an amplitude of 1e-40 rad is as good
as any other to a floating-point ODE solver. A real bicycle is kicked continually by the road, which
keeps the oscillation amplitude at a floor where it is stable and seeds a growing one where it is
unstable. Without that floor, a slow passage through a Hopf point shows the "delayed loss of
stability" of deterministic slow passage (the onset can be delayed by as much as the distance from
the start to the Hopf speed, whatever the ramp rate), which is a property of the noise-free
mathematics, not of a ride.

`Kicks` add a random increment (Gaussian, standard deviation `std`, in the unit of the state) to one
velocity state every `interval_s`: for the steer rate this is a short steer-torque impulse (a bump
or a seam under the front tyre hitting the trail), of size I_steer * delta_rate. `simulate_ride`
turns them into a `bikes.kicks.KickSchedule` and runs ONE simulation of the model, which applies the
kicks itself (`model.simulate(..., kicks=schedule)`: the reduced model restarts its integrator at
each kick, the multibody changes its velocities in its pre-step). The increments depend on `seed`
only, so both models see the same kicks at the same times.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikes.kicks import KickSchedule
from bikes.result import SimulationResult
from bikes.speed import as_profile
from scenarios.profiles import check_number
from scenarios.sensors import rng_for

KICK_STREAM = 17  # random stream of the kicks (independent of the sensor streams)


@dataclass(frozen=True)
class Kicks:
    """Every `interval_s`, add N(0, std) to state `state` (std in that state's unit)."""

    std: float
    interval_s: float = 0.25
    state: str = "steer_rate_rad_s"
    seed: int = 0

    def __post_init__(self):
        check_number(self.std, "disturbance.std", 0.0, 10.0)
        check_number(self.interval_s, "disturbance.interval_s", 0.01, 10.0, unit="s")
        if not isinstance(self.state, str) or not self.state:
            raise ValueError(f"disturbance.state must be a state name, got {self.state!r}")
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"disturbance.seed must be an integer >= 0, got {self.seed!r}")

    def increments(self, n: int) -> np.ndarray:
        return rng_for(self.seed, KICK_STREAM).normal(0.0, self.std, n)

    def schedule(self, duration_s: float, output_step_s: float) -> KickSchedule:
        """The kicks of a ride of `duration_s`: at every multiple of `interval_s` (rounded to the output
        grid) before its end, the next of `increments`."""
        every = max(1, int(round(self.interval_s / output_step_s))) * output_step_s
        n = int(math.ceil(duration_s / every - 1e-9))
        times = [k * every for k in range(1, n) if k * every < duration_s - 0.5 * output_step_s]
        return KickSchedule(self.state, times, self.increments(n)[:len(times)])

    def to_dict(self) -> dict:
        return {"kind": "kicks", "std": self.std, "interval_s": self.interval_s, "state": self.state,
                "seed": int(self.seed)}


def simulate_ride(model, profile, duration_s: float, initial: dict | None = None, kicks: Kicks | None = None,
                  output_step_s: float = 0.002, **options) -> SimulationResult:
    """`model.simulate(profile, duration_s, initial, output_step_s=.., kicks=..)`: one run with the
    kicks of `kicks` (if any; their schedule on the grid of `output_step_s`). `options` go to the
    model (e.g. ``progress=True``)."""
    profile = as_profile(profile)
    duration_s = check_number(duration_s, "duration_s", 0.0, 1e5, low_open=True, unit="s")
    schedule = None if kicks is None or kicks.std == 0 else kicks.schedule(duration_s, output_step_s)
    res = model.simulate(profile, duration_s, initial=initial, output_step_s=output_step_s, kicks=schedule, **options)
    if schedule is not None:
        res.parameters = dict(res.parameters, disturbance=kicks.to_dict())
    return res
