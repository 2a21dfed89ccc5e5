"""Branch switching at branch points (BPC) and period doublings (PD) of cycles.

* BPC: a nontrivial multiplier 1 with its own periodic eigenfunction makes the Jacobian of the
  collocation system (unknowns X, T, p) rank deficient by one more; its null space is spanned by
  the branch tangent and ``(phi_X, phi_T, 0)``, the null vector of the bordered fold operator
  (:func:`.bordered.fold_operator`).  The other branch starts along that direction, both ways.
* PD: the eigenfunction ``v`` with ``v(1) = -v(0)`` (null vector of the torus operator at
  ``theta = pi``) continued over two periods, ``v(t + T) = -v(t)``, is the tangent of the branch of
  period-doubled orbits at the doubled orbit ``x(t)``, ``t in [0, 2T]``.

In both cases a point on the new branch is found by a pseudo-arclength correction on the
hyperplane ``<t_new, u - u_0> = h`` and returned as a start for :func:`.cycles.continue_cycles`.
"""
from __future__ import annotations

from typing import List, Optional

import numpy as np

from .arclength import PseudoArclength
from .bordered import fold_operator, initial_borders, solve_bordered_pair, torus_operator
from .collocation import ArclengthScales, CollocationProblem
from .results import Cycle, SpecialPoint
from .settings import ContinuationSettings, make_settings

__all__ = ["branch_switch_starts"]


def _scales(point: SpecialPoint) -> ArclengthScales:
    sc = point.info.get("scales") or {}
    return ArclengthScales(sc.get("parameter", 1.0), sc.get("period", 1.0), sc.get("state"))


def _null_direction(prob: CollocationProblem, u, kind: str) -> np.ndarray:
    """Unit (weighted) direction of the new branch in the unknowns of ``prob``."""
    X = prob.unpack(u)[0]
    phase = prob.phase_row(X)
    if kind == "BPC":
        make = lambda b, c: fold_operator(prob, u, phase, b, c)                      # noqa: E731
        sol = solve_bordered_pair(make(*initial_borders(make, prob.nX + 1)))
        t = np.concatenate([sol.phi.real, [0.0]])
    else:
        make = lambda b, c: torus_operator(prob, u, np.pi, b, c)                     # noqa: E731
        sol = solve_bordered_pair(make(*initial_borders(make, prob.nX, complex)))
        v = sol.phi[:prob.nX]
        v = v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))]))                  # real up to a phase
        t = np.concatenate([v.real, [0.0, 0.0]])
    return t / np.sqrt(np.dot(prob.weights * t, t))


def _doubled(cyc: Cycle, v_nodes: np.ndarray):
    """The orbit over two periods on the doubled mesh, and ``v`` continued with ``v(t+T) = -v(t)``."""
    mesh = np.concatenate([cyc.mesh / 2.0, 0.5 + cyc.mesh[1:] / 2.0])
    X = np.concatenate([cyc.profile, cyc.profile[1:]])
    V = np.concatenate([v_nodes, -v_nodes[1:]])
    return Cycle(mesh, X, 2.0 * cyc.period, cyc.parameters.copy(), cyc.index, cyc.ncol), V


def branch_switch_starts(system, point: SpecialPoint, h: float = 1e-2,
                         settings: Optional[ContinuationSettings] = None) -> List[SpecialPoint]:
    """Starts of the branches through a located BPC (two, one each way) or PD (the doubled one).

    Each start is a :class:`SpecialPoint` of the same type carrying an orbit on the new branch
    (``h`` away from the point in the arclength metric) and the new branch's direction as its
    tangent, ready for ``continue_cycles(system, start)``.
    """
    if point.type not in ("BPC", "PD") or point.cycle is None:
        raise ValueError(f"branch switching needs a located BPC or PD point with its orbit, got {point.type!r}")
    s = make_settings(settings)
    cyc = point.cycle
    scales = _scales(point)
    prob = CollocationProblem(system, cyc.parameters, cyc.index, cyc.mesh, cyc.ncol, scales)
    u = prob.pack(cyc.profile, cyc.period, cyc.parameter)
    t = _null_direction(prob, u, point.type)
    if point.type == "BPC" and point.tangent is not None:
        t1 = point.tangent / np.sqrt(np.dot(prob.weights * point.tangent, point.tangent))
        t = t - np.dot(prob.weights * t, t1) * t1          # across the branch it came along
        t /= np.sqrt(np.dot(prob.weights * t, t))
    if point.type == "PD":
        cyc2, V = _doubled(cyc, t[:prob.nX].reshape(-1, prob.n))
        prob = CollocationProblem(system, cyc2.parameters, cyc2.index, cyc2.mesh, cyc2.ncol, scales)
        u = prob.pack(cyc2.profile, cyc2.period, cyc2.parameter)
        t = prob.pack(V, 0.0, 0.0)
        t /= np.sqrt(np.dot(prob.weights * t, t))
    drv = PseudoArclength(prob, s)
    starts = []
    for sign in ((1.0, -1.0) if point.type == "BPC" else (1.0,)):
        res = drv.correct(u + sign * h * t, u, sign * t, h, prob.make_reference(u))
        if not res.converged:
            continue
        X, T, pv = prob.unpack(res.u)
        new = Cycle(prob.mesh.copy(), X.copy(), float(T), prob.parameters(pv), prob.index, prob.m)
        info = dict(point.info, switched_from={"type": point.type, "parameter": point.parameter,
                                               "direction": sign})
        starts.append(SpecialPoint(point.type, float(pv), new.parameters, float(T), point.multipliers,
                                   X[0].copy(), 0, new, True, 0.0, info, sign * t))
    return starts
