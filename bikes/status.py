"""The status words of every layer, in one place.

A simulation (`bikes.result.SimulationResult.status`) ends COMPLETED, FELL (a result: the bicycle
fell, with the time) or FAILED (the solver could not go on). A sweep point (`analysis.sweep`) is OK
(its task returned), FAILED (its task reported a failure: a fall or a solver failure, via
`PointFailure`), ERROR (its task raised, or its worker was lost) or MISSING (not computed yet). A
continuation converges or not (a boolean, inside `analysis.continuation`); where its results leave
it they are a value or a missing one (None), never a third word. FAILED means the same everywhere:
the computation ran and reported that it could not finish.
"""
from __future__ import annotations

COMPLETED, FELL, FAILED = "completed", "fell", "failed"
OK, ERROR, MISSING = "ok", "error", "missing"

SIMULATION_STATUSES = (COMPLETED, FELL, FAILED)
POINT_STATUSES = (OK, FAILED, ERROR)

