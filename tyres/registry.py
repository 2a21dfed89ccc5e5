"""The tyre laws by name: one registry that bike files, `make_tyre` and both bicycle models read.

A law is a `Tyre` class (`tyres.characteristics`; `ComponentTyre` for one written in the compiled
vocabulary of `tyres.components` alone) registered with `register(TyreLaw(...))`: its name (the
``tyres.model`` of a bike file), its coefficients (bike-file key -> coefficient name with unit,
dimension) and a builder from a flat coefficient dict. Both models' compiled kernels evaluate
`Tyre.components()`, so adding a law touches no other file.

Coefficient keys (units in the name): C_falpha_1_rad, C_fgamma_1_rad, C_malpha_m_rad,
C_mgamma_m_rad, A1, A2, A3_m, A4_m, A5, A6. Extra keys are ignored so one table can feed every law.

Note: for "paper" and "magic-formula" the aligning stiffness is derived from eq. 10, C_malpha =
A4*A5*A6, and a C_malpha_m_rad entry is ignored. With the paper's numbers A4*A5*A6 = -0.009*3.23*11.8258
= -0.34377 m/rad, equal to Table 1's -0.3438 to the 4 digits printed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from .characteristics import LinearTyre, MagicFormulaTyre, PaperTyre, Tyre

__all__ = ["TyreLaw", "register", "unregister", "law", "models", "known_coefficients", "make_tyre",
           "PAPER_TABLE1", "PAPER_TABLE2", "PAPER_COEFFICIENTS"]

# Tomiati, Colombo, Magnani, "A nonlinear model of bicycle shimmy", Vehicle
# System Dynamics 2018, Table 1 (linear case; from Klinger et al. 2014,
# 0.24/deg, 0.015/deg, -0.006 m/deg, 0.0006 m/deg converted to per rad).
# Same values front and rear.  Treat as read-only: copy before editing.
PAPER_TABLE1 = {
    "C_falpha_1_rad": 13.7510,
    "C_fgamma_1_rad": 0.8594,
    "C_malpha_m_rad": -0.3438,
    "C_mgamma_m_rad": 0.0344,
}

# Same paper, Table 2 (nonlinear case, eqs. 6-9).  Read-only, as above.
PAPER_TABLE2 = {
    "A1": 0.7000,
    "A2": 0.6200,
    "A3_m": 0.0400,
    "A4_m": -0.0090,
    "A5": 3.2300,
    "A6": 11.8258,
}

# Both tables in one dict: enough for every model.
PAPER_COEFFICIENTS = {**PAPER_TABLE1, **PAPER_TABLE2}

# bike-file key -> (coefficient name, dimension of `bikes.parameters`)
SLOPES = {"C_falpha": ("C_falpha_1_rad", "per_angle"), "C_fgamma": ("C_fgamma_1_rad", "per_angle"),
          "C_malpha": ("C_malpha_m_rad", "length_per_angle"), "C_mgamma": ("C_mgamma_m_rad", "length_per_angle")}
SATURATIONS = {"A1": ("A1", "dimensionless"), "A2": ("A2", "dimensionless"), "A3": ("A3_m", "length"),
               "A4": ("A4_m", "length"), "A5": ("A5", "dimensionless"), "A6": ("A6", "dimensionless")}


@dataclass(frozen=True)
class TyreLaw:
    """A registered tyre law: `build(coefficients, scale, camber_torque)` makes the `Tyre`;
    `coefficients` maps bike-file keys to (coefficient name, dimension); `required` are the names
    `build` needs."""

    name: str
    build: Callable[[Mapping, float, bool], Tyre]
    coefficients: Mapping[str, tuple[str, str]]
    required: tuple[str, ...]


_LAWS: dict[str, TyreLaw] = {}


def register(tyre_law: TyreLaw) -> TyreLaw:
    """Add (or replace) a law; returns it."""
    if not isinstance(tyre_law.name, str) or not tyre_law.name:
        raise ValueError(f"a tyre law needs a non-empty name, got {tyre_law.name!r}")
    unknown = [r for r in tyre_law.required if r not in {name for name, _ in tyre_law.coefficients.values()}]
    if unknown:
        raise ValueError(f"tyre law {tyre_law.name!r}: required coefficient(s) {unknown} are not among its "
                         "coefficients")
    _LAWS[tyre_law.name] = tyre_law
    return tyre_law


def unregister(name: str) -> None:
    """Remove a law (KeyError if it is not registered)."""
    del _LAWS[name]


def models() -> tuple[str, ...]:
    """Names of the registered laws, in registration order."""
    return tuple(_LAWS)


def law(model: str) -> TyreLaw:
    """The registered law `model`; ValueError listing the choices."""
    if model not in _LAWS:
        raise ValueError(f"model must be one of {', '.join(repr(m) for m in _LAWS)} (got {model!r})")
    return _LAWS[model]


def known_coefficients() -> dict[str, tuple[str, str]]:
    """Bike-file key -> (coefficient name, dimension) over every registered law."""
    out: dict[str, tuple[str, str]] = {}
    for tyre_law in _LAWS.values():
        out.update(tyre_law.coefficients)
    return out


def _pick(model: str, coefficients: Mapping, keys: tuple[str, ...]) -> dict:
    missing = [k for k in keys if k not in coefficients]
    if missing:
        raise ValueError(f"coefficients for model {model!r} lack required key(s): {', '.join(missing)}")
    return {k: coefficients[k] for k in keys}


def make_tyre(model: str, coefficients: Mapping, scale: float = 1.0, camber_torque: bool = True) -> Tyre:
    """Tyre of the registered law ``model`` ("linear" | "paper" | "magic-formula" | ...) from a flat
    coefficient dict. "magic-formula" is ``MagicFormulaTyre.matching(PaperTyre(...))``: the Magic
    Formula fitted to the paper's curve (same slopes, saturations, aligning peak and asymptote).
    ``scale`` [-] and ``camber_torque`` as in :mod:`tyres.characteristics`."""
    tyre_law = law(model)
    if not isinstance(coefficients, Mapping):
        raise ValueError(f"coefficients must be a mapping of name -> value (got {type(coefficients).__name__})")
    return tyre_law.build(_pick(model, coefficients, tyre_law.required), scale, camber_torque)


_LINEAR_KEYS = ("C_falpha_1_rad", "C_fgamma_1_rad", "C_malpha_m_rad", "C_mgamma_m_rad")
_PAPER_KEYS = ("C_falpha_1_rad", "C_fgamma_1_rad", "C_mgamma_m_rad", "A1", "A2", "A3_m", "A4_m", "A5", "A6")

register(TyreLaw("linear", lambda c, scale, torque: LinearTyre(**c, scale=scale, camber_torque=torque),
                 SLOPES, _LINEAR_KEYS))
register(TyreLaw("paper", lambda c, scale, torque: PaperTyre(**c, scale=scale, camber_torque=torque),
                 {**SLOPES, **SATURATIONS}, _PAPER_KEYS))
register(TyreLaw("magic-formula",
                 lambda c, scale, torque: MagicFormulaTyre.matching(PaperTyre(**c, scale=scale, camber_torque=torque)),
                 {**SLOPES, **SATURATIONS}, _PAPER_KEYS))
