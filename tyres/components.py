"""The compiled form of a tyre law: four components y = D * outer(C * inner(B * x)).

Every tyre law gives its characteristic as the sum of four components (`Tyre.components()`), rows

    0: Fy/Fz vs side slip alpha,  1: Fy/Fz vs camber gamma,  2: Mz/Fz vs alpha,  3: Mz/Fz vs gamma

each (B, C, D, inner, outer) with inner in {IDENTITY, TANH, ATAN} and outer in {IDENTITY, SIN}:
    linear:        D = slope, B = C = 1, identity/identity
    paper (6-9):   tanh parts D = A_i, B = slope/A_i, C = 1, tanh/identity; aligning D = A4, C = A5,
                   B = A6, tanh/sin
    magic formula: D, C, B of eq. 13-14, atan/sin
The compiled kernels of both bicycle models (`bikes._tyre_kernel`) evaluate these rows, so a new law
needs no new kernel code as long as it is written in this vocabulary.
`tyres.characteristics.ComponentTyre` is the base class of such a law: it derives the numpy
evaluation and the slopes from the components.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

IDENTITY, TANH, ATAN, SIN = 0, 1, 2, 3
INNER = (IDENTITY, TANH, ATAN)
OUTER = (IDENTITY, SIN)
ROWS = ("F_alpha", "F_gamma", "M_alpha", "M_gamma")


class Component(NamedTuple):
    """y = D * outer(C * inner(B * x)); D carries the unit of the characteristic (-, m)."""

    B: float
    C: float
    D: float
    inner: int = IDENTITY
    outer: int = IDENTITY


def component_value(row, x):
    """(y, dy/dx) of one component at x [rad]: a float, or a numpy array (then dy/dx may be a float
    to broadcast). Written for numpy and numba alike: `bikes._tyre_kernel` compiles this function."""
    B, C, D, inner, outer = row[0], row[1], row[2], int(row[3]), int(row[4])
    u = B * x
    if inner == TANH:
        s = np.tanh(u)
        ds = B * (1.0 - s * s)
    elif inner == ATAN:
        s = np.arctan(u)
        ds = B / (1.0 + u * u)
    else:
        s = u
        ds = B + 0.0 * u
    if outer == SIN:
        return D * np.sin(C * s), D * C * np.cos(C * s) * ds
    return D * C * s, D * C * ds


def check_table(table) -> np.ndarray:
    """The (4, 5) float table of `components()`, checked: finite numbers, known inner/outer codes."""
    t = np.asarray(table, dtype=float)
    if t.shape != (4, 5) or not np.all(np.isfinite(t)):
        raise ValueError(f"tyre components must be 4 finite rows (B, C, D, inner, outer), got {t!r}")
    for name, row in zip(ROWS, t):
        if int(row[3]) not in INNER or int(row[4]) not in OUTER or row[3] != int(row[3]) or row[4] != int(row[4]):
            raise ValueError(f"tyre component {name}: inner must be one of {INNER}, outer one of {OUTER}, "
                             f"got {row[3]!r}, {row[4]!r}")
    return t
