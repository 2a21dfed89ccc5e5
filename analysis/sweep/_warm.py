"""Imported once by the local pool's fork server (`engine.local_pool`): loads the compiled model
code and the cached derivation, so that every worker forked from the server starts warm.
Any failure here is silent: workers then warm up on their first point. The fork server also
dies with the main process that started it (`lifeline`)."""
from analysis.sweep.lifeline import die_with_parent

die_with_parent()

try:  # pragma: no cover - runs in the fork server
    import analysis.regimes  # noqa: F401
    import analysis.stability  # noqa: F401
    import bikes.simulate  # noqa: F401  (numba / CyRK compiled code)
    from bikes import load_bike
    from bikes.reduced import ReducedBicycle

    ReducedBicycle(load_bike("racing-hands-on"))  # the derivation, cached in memory
except Exception:  # noqa: BLE001
    pass
