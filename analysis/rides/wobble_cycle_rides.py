"""The wobble limit cycle of a model measured by constant-speed rides on it (`cycle_reference_from_rides`),
for the relative onset criterion of the hysteresis study on the multibody model
(`multibody_wobble_cycle_reference`, cached).

Why rides and not a continuation: the multibody is an Exudyn simulation, not an ODE right-hand side
the collocation can continue. At each speed of a grid the model rides at constant speed from a
state on the reduced model's continued wobble cycle (the orbit nearest that speed, with a small
roll-rate perturbation `WEAVE_KICK_RAD_S` that seeds the weave), without road kicks:

* it settles onto its own wobble cycle within a few seconds (the cycles of the two models differ by
  a few per cent at full size, docs/cross-check.md); the cycle's amplitude is the median wobble-band
  (4-15 Hz) envelope of the lateral acceleration over `AMPLITUDE_WINDOW_S`, the channel and the band
  of the onset criterion (on the reduced model a ride's envelope matches the continued cycle's
  fundamental to 1 %, docs/hysteresis.md);
* the weave perturbation grows or decays on the cycle at the rate of its weave Floquet exponent:
  the slope of log(weave-band roll-rate envelope) over `RATE_WINDOW_S` while it is small (below
  `WEAVE_LINEAR_LIMIT_RAD_S`). The cycle is stable where it decays; the speed where the rate changes
  sign (linear interpolation between the two grid speeds that bracket it) is the cycle's NS point,
  v_NSwo, below which a ride loses the cycle to the weave.

Validated on the reduced model (tests/analysis/test_hysteresis_models.py): the same rides put its
v_NSwo within 0.005 m/s of the continuation's. Cost on the multibody: `duration_s` (30 s) of
simulated time per grid speed, ~4-5 s wall each on a shared core (9 speeds: ~40 s); cached under
$SHIMMY_CACHE_DIR/wobble_cycle, keyed by the bike's parameter values, the code version and the grid.
"""
from __future__ import annotations

import math
import time

import numpy as np

from analysis.rides.wobble_cycle import WobbleCycleReference
from analysis.spectrum import amplitude_spectrum, band_envelope
from scenarios.scenario import DEFAULT_BAND_HZ
from bikes.status import COMPLETED

RIDE_DURATION_S = 30.0
AMPLITUDE_WINDOW_S = (10.0, 20.0)
RATE_WINDOW_S = (5.0, 28.0)
WEAVE_BAND_HZ = (0.4, 2.0)
WEAVE_KICK_RAD_S = 0.01  # roll rate added to the cycle state: seeds the weave well above round-off
WEAVE_LINEAR_LIMIT_RAD_S = 0.05  # weave-band roll-rate envelope up to which its growth is exponential
GRID_STEP_M_S = 0.1


def ride_on_cycle(model, speed_m_s: float, initial: dict, duration_s: float = RIDE_DURATION_S,
                  band_hz=DEFAULT_BAND_HZ, scale: float = 1.0) -> dict:
    """One constant-speed ride from `initial` (on or near the wobble cycle): the cycle's amplitude
    (g) and frequency (Hz), and the growth rate (1/s) of the weave perturbation on it (module doc),
    fitted while the weave is below `scale` x WEAVE_LINEAR_LIMIT_RAD_S. A fall or failure is a
    result: None values and the status with its time."""
    res = model.simulate(float(speed_m_s), duration_s, initial=initial, output_step_s=0.002)
    row = {"speed_m_s": float(speed_m_s), "status": res.status, "fall_time_s": res.fall_time_s,
           "amplitude_g": None, "frequency_hz": None, "weave_growth_per_s": None}
    t = res.t_s
    if res.status != COMPLETED or t.size < 64:
        return row
    band, env = band_envelope(t, res.lateral_acceleration_g, band_hz)
    win = (t >= AMPLITUDE_WINDOW_S[0]) & (t < AMPLITUDE_WINDOW_S[1])
    row["amplitude_g"] = float(np.median(env[win]))
    peaks = amplitude_spectrum(t[win], band[win]).peaks_hz
    row["frequency_hz"] = float(peaks[0]) if peaks else None
    _, weave = band_envelope(t, res.roll_rate_rad_s, WEAVE_BAND_HZ)
    sel = (t >= RATE_WINDOW_S[0]) & (t < min(RATE_WINDOW_S[1], duration_s - 2.0))
    small = np.flatnonzero(sel & (weave > scale * WEAVE_LINEAR_LIMIT_RAD_S))
    if small.size:  # fit only the exponential part, before the weave saturates
        sel &= t < t[small[0]]
    if sel.sum() > 500:
        row["weave_growth_per_s"] = float(np.polyfit(t[sel], np.log(weave[sel]), 1)[0])
    return row


def _sign_changes(speeds: np.ndarray, rates: np.ndarray) -> tuple[list, list]:
    """Speeds where the growth rate changes sign (linear interpolation) and their grid brackets."""
    ns, brackets = [], []
    for k in range(speeds.size - 1):
        r0, r1 = rates[k], rates[k + 1]
        if np.isfinite(r0) and np.isfinite(r1) and r0 * r1 < 0:
            ns.append(float(speeds[k] + r0 / (r0 - r1) * (speeds[k + 1] - speeds[k])))
            brackets.append([float(speeds[k]), float(speeds[k + 1])])
    return ns, brackets


def cycle_reference_from_rides(model, start: WobbleCycleReference, speeds_m_s, duration_s: float = RIDE_DURATION_S,
                               band_hz=DEFAULT_BAND_HZ, progress: bool = False,
                               scale: float = 1.0) -> WobbleCycleReference:
    """The wobble cycle of `model` measured by `ride_on_cycle` at each of `speeds_m_s`, each ride
    started on the orbit of `start` (the reduced model's continued cycle) nearest its speed.
    `scale`: start state, weave kick and weave limit times `scale`, for a bike whose tyre
    saturations are scaled by it (`analysis.compare.saturation_scaled`: the reduced model's cycle
    is then exactly the full one times `scale`; the multibody's geometric nonlinearity shrinks)."""
    from tqdm import tqdm

    t0, rows = time.perf_counter(), []
    for v in tqdm([float(x) for x in speeds_m_s], desc=f"{getattr(model, 'name', 'model')} wobble cycle",
                  unit="speed", disable=not progress, leave=False):
        initial = {k: scale * x for k, x in start.start_state(v).items()}
        initial["roll_rate_rad_s"] += scale * WEAVE_KICK_RAD_S
        rows.append(ride_on_cycle(model, v, initial, duration_s, band_hz, scale))
    ok = [r for r in rows if r["amplitude_g"] is not None]
    if len(ok) < 2:
        why = "; ".join(f"{r['speed_m_s']:g} m/s {r['status']}" for r in rows)
        raise ValueError(f"the wobble cycle of {getattr(model, 'name', 'the model')} could not be measured: {why}")
    v = np.array([r["speed_m_s"] for r in ok])
    rate = np.array([math.nan if r["weave_growth_per_s"] is None else r["weave_growth_per_s"] for r in ok])
    ns, brackets = _sign_changes(v, rate)
    cost = {"rides": len(rows), "simulated_s": len(rows) * duration_s, "wall_s": time.perf_counter() - t0,
            "not_completed": [r for r in rows if r["amplitude_g"] is None]}
    return WobbleCycleReference(
        hopf_speed_m_s=start.hopf_speed_m_s, speeds_m_s=v, amplitude_g=np.array([r["amplitude_g"] for r in ok]),
        frequency_hz=np.array([math.nan if r["frequency_hz"] is None else r["frequency_hz"] for r in ok]),
        stable=rate < 0, ns_speeds_m_s=ns, lpc_speeds_m_s=[], start_states=None, weave_growth_per_s=rate,
        ns_brackets_m_s=brackets, cost=cost,
        source=(f"constant-speed rides of {getattr(model, 'name', 'the model')} on its wobble cycle, {duration_s:g} s "
                f"each at {v.size} speeds {v.min():g}-{v.max():g} m/s, started on the reduced model's continued "
                "cycle; NS where the weave perturbation's growth rate changes sign (Hopf speed: the reduced model's)"))


def ride_grid(lo_m_s: float, hi_m_s: float, step_m_s: float = GRID_STEP_M_S) -> np.ndarray:
    """Speeds from `lo_m_s` to `hi_m_s` (both included, rounded to mm/s) in steps of about `step_m_s`."""
    n = max(2, int(round((hi_m_s - lo_m_s) / step_m_s)) + 1)
    return np.round(np.linspace(lo_m_s, hi_m_s, n), 3)


def multibody_wobble_cycle_reference(bike, start: WobbleCycleReference, speeds_m_s, duration_s: float = RIDE_DURATION_S,
                                     band_hz=DEFAULT_BAND_HZ, progress: bool = False,
                                     cache: bool = True) -> WobbleCycleReference:
    """`cycle_reference_from_rides` on `MultibodyBicycle(bike, contact="tyre")`, from the results cache
    when an entry for this bike (parameter values), code version, grid and duration exists."""
    from analysis.report.cache import ResultsCache
    from bikes.derivation import _cache_dir
    from bikes.multibody import MultibodyBicycle

    speeds = [float(x) for x in speeds_m_s]
    store = ResultsCache(bike, "multibody-wobble-cycle", root=_cache_dir() / "wobble_cycle", enabled=cache)
    section = f"rides-{len(speeds)}-{min(speeds):.3f}-{max(speeds):.3f}-{duration_s:g}s-{band_hz[0]:g}-{band_hz[1]:g}Hz"
    hit = store.load(section)
    if hit is not None and hit.get("speeds_m_s_grid") == speeds:
        return WobbleCycleReference.from_dict(hit["reference"])
    ref = cycle_reference_from_rides(MultibodyBicycle(bike, contact="tyre"), start, speeds, duration_s, band_hz,
                                     progress)
    store.store(section, {"speeds_m_s_grid": speeds, "reference": ref.to_dict()})
    return ref
