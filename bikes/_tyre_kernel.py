"""Compiled (numba) evaluation of any `tyres` characteristic, for the hot loops of both models.

A tyre law gives its compiled form as four components y = D * outer(C * inner(B * x))
(`tyres.components`, `Tyre.components()`: rows F vs alpha, F vs gamma, M vs alpha, M vs gamma;
columns B, C, D, inner, outer). `tyre_eval` sums them; `tyres` stays the reference (tests compare).
"""
from __future__ import annotations

import numba
import numpy as np

from tyres.components import check_table, component_value


def component_table(tyre) -> np.ndarray:
    """(4, 5) table of one tyre law (`Tyre.components()`, scale and camber_torque folded in)."""
    return check_table(tyre.components())


_value = numba.njit(cache=True)(component_value)  # the numpy reference of `tyres.components`, compiled


@numba.njit(cache=True)
def tyre_eval(alpha, gamma, table):
    """(fy, mz_m, dfy_dalpha, dfy_dgamma, dmz_dalpha, dmz_dgamma) like `Tyre.evaluate_scalar`."""
    fa, dfa = _value(table[0], alpha)
    fg, dfg = _value(table[1], gamma)
    ma, dma = _value(table[2], alpha)
    mg, dmg = _value(table[3], gamma)
    return fa + fg, ma + mg, dfa, dfg, dma, dmg
