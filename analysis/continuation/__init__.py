"""Numerical continuation engine (equilibria, Hopf points and curves, periodic
orbits by orthogonal collocation, bifurcations of cycles) for generic ODEs.

A system is any object with ``n``, ``f(x, p)``, ``fx(x, p)`` and optionally
``fp(x, p)``, vectorised over the columns of ``x`` (see :mod:`.system`).

Typical use::

    scan = eigenvalues_along(model, lambda v: x0, p, iv, np.linspace(5, 25, 81))
    hopf = locate_hopf(model, x0, p, iv, scan.hopf_brackets()[0])
    branch = continue_cycles(model, hopf, bounds=(5, 25))
    ns = branch.special("NS")[0]
    curve = continue_cycle_bifurcation_curve(model, ns, ik, bounds2=(3500, 6000))
    hcurve = continue_hopf_curve(model, hopf, None, None, (iv, ik))
"""
from .system import System, check_system
from .settings import ContinuationSettings
from .results import (Branch, BifurcationCurve, Cycle, EigenvalueScan, Equilibrium,
                      HopfCurve, HopfPoint, MonodromyResult, SpecialPoint)
from .equilibria import eigenvalues_along, solve_equilibrium
from .hopf import first_lyapunov_coefficient, locate_hopf
from .hopf_curve import continue_hopf_curve
from .cycles import continue_cycles, correct_cycle, cycle_from_samples
from .floquet import floquet_from_monodromy, monodromy_by_shooting
from .two_parameter import continue_cycle_bifurcation_curve

__all__ = [
    "System", "check_system", "ContinuationSettings",
    "Branch", "BifurcationCurve", "Cycle", "EigenvalueScan", "Equilibrium", "HopfCurve",
    "HopfPoint", "MonodromyResult", "SpecialPoint",
    "eigenvalues_along", "solve_equilibrium", "first_lyapunov_coefficient", "locate_hopf",
    "continue_hopf_curve", "continue_cycles", "correct_cycle", "cycle_from_samples",
    "floquet_from_monodromy", "monodromy_by_shooting", "continue_cycle_bifurcation_curve",
]
