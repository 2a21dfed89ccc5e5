"""Numerical settings shared by all continuation drivers."""
from __future__ import annotations

from dataclasses import dataclass, replace, asdict

__all__ = ["ContinuationSettings", "make_settings"]


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control, Newton and location tolerances for pseudo-arclength runs.

    Step sizes are measured in the weighted arclength metric of the problem
    (profile L2 norm over the period for cycles, scaled parameters).
    """

    h0: float = 1e-2            # first step
    h_min: float = 1e-7         # give up below this step
    h_max: float = 0.2          # largest step
    grow: float = 1.4           # step growth after easy corrections
    shrink: float = 0.5         # step reduction after a failure
    max_steps: int = 200        # accepted points per run
    newton_tol: float = 1e-10   # ||du||_inf <= tol * (1 + ||u||_inf)
    max_newton_iter: int = 10
    fast_newton_iter: int = 3   # converged in <= this -> grow the step
    fast_chord_iter: int = 7    # the same for chord iterations (problems with a linearisation)
    chord_contraction: float = 0.3  # chord iterations must shrink the update this much
    min_cos_angle: float = 0.95  # reject steps that turn the tangent more
    locate_tol: float = 1e-10   # arclength tolerance when locating zeros
    locate_max_iter: int = 40

    def to_dict(self) -> dict:
        """Plain dict (JSON friendly)."""
        return asdict(self)


def make_settings(settings: ContinuationSettings | None = None, **overrides) -> ContinuationSettings:
    """Return ``settings`` (or defaults) with keyword overrides applied."""
    base = settings if settings is not None else ContinuationSettings()
    return replace(base, **overrides) if overrides else base
