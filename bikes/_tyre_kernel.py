"""Compiled (numba) evaluation of any `tyres` characteristic, for the hot loops of both models.

A tyre law gives its compiled form as four components y = D * outer(C * inner(B * x))
(`tyres.components`, `Tyre.components()`: rows F vs alpha, F vs gamma, M vs alpha, M vs gamma;
columns B, C, D, inner, outer). `tyre_eval` sums them; `tyres` stays the reference (tests compare).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from tyres.components import ATAN, SIN, TANH, check_table


def component_table(tyre) -> np.ndarray:
    """(4, 5) table of one tyre law (`Tyre.components()`, scale and camber_torque folded in)."""
    return check_table(tyre.components())


@numba.njit(cache=True)
def _component(x, row):
    """Value and derivative of one component at x."""
    B, C, D, inner, outer = row[0], row[1], row[2], int(row[3]), int(row[4])
    u = B * x
    if inner == TANH:
        s = math.tanh(u)
        ds = B * (1.0 - s * s)
    elif inner == ATAN:
        s = math.atan(u)
        ds = B / (1.0 + u * u)
    else:
        s = u
        ds = B
    if outer == SIN:
        return D * math.sin(C * s), D * C * math.cos(C * s) * ds
    return D * C * s, D * C * ds


@numba.njit(cache=True)
def tyre_eval(alpha, gamma, table):
    """(fy, mz_m, dfy_dalpha, dfy_dgamma, dmz_dalpha, dmz_dgamma) like `Tyre.evaluate_scalar`."""
    fa, dfa = _component(alpha, table[0])
    fg, dfg = _component(gamma, table[1])
    ma, dma = _component(alpha, table[2])
    mg, dmg = _component(gamma, table[3])
    return fa + fg, ma + mg, dfa, dfg, dma, dmg
