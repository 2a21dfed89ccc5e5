"""Normalised tyre characteristics and relaxation (no knowledge of bicycles).

Fy/Fz [-] and Mz/Fz [m] as functions of side-slip alpha [rad] and camber
gamma [rad], after Tomiati, Colombo, Magnani, "A nonlinear model of bicycle
shimmy" (VSD 2018), eqs. 1-14.  Axes x forward, y right, z down (Meijaard
2007); alpha > 0 gives Fy > 0; gamma > 0 leans the wheel top to +y; see
:mod:`tyres.characteristics` for the full sign convention.
"""

from .characteristics import ComponentTyre, LinearTyre, MagicFormulaTyre, PaperTyre, Tyre, TyreResponse, TyreSlopes
from .components import Component
from .plot import plot_characteristics
from .registry import PAPER_COEFFICIENTS, PAPER_TABLE1, PAPER_TABLE2, TyreLaw, make_tyre, models, register
from .relaxation import Relaxation

__all__ = [
    "Tyre",
    "ComponentTyre",
    "Component",
    "TyreLaw",
    "register",
    "models",
    "LinearTyre",
    "PaperTyre",
    "MagicFormulaTyre",
    "TyreResponse",
    "TyreSlopes",
    "Relaxation",
    "make_tyre",
    "PAPER_TABLE1",
    "PAPER_TABLE2",
    "PAPER_COEFFICIENTS",
    "plot_characteristics",
]
