"""Two-parameter curves of cycle bifurcations (LPC, NS) by pseudo-arclength continuation.

The minimally augmented defining systems of :mod:`.cycle_curves` are continued
from a located LPC / NS point of a one-parameter branch in both directions.
Along the curve (:mod:`.curve_events`):

* LPC curves: CPC (the normal-form coefficient ``b`` changes sign), R1 (a
  second multiplier reaches 1), LPNS / LPPD (another multiplier crosses the
  unit circle as a complex pair / at -1);
* NS curves: R2 / R3 / R4 (``theta`` = pi, 2 pi/3, pi/2), CH (the real part
  of the normal-form coefficient ``d`` changes sign), LPNS / PDNS / NSNS
  (another multiplier reaches 1 / -1 / the unit circle as a pair); the curve
  ends at R1 (``theta -> 0``) and at R2 (``theta -> pi``), located by extrapolating
  ``theta^2`` (``(pi - theta)^2``) to zero along the arclength.

A curve ends where it leaves the parameter box (the crossing of the edge is
located), at an R1/R2 end, or where the orbit shrinks to the equilibrium
(HH / ZH for NS, GH for LPC: zero amplitude, extrapolated in amplitude^2).
Every NS point is checked: the condensed monodromy has a multiplier pair on
the unit circle (``BifurcationCurve.unit_circle_error``).
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
from tqdm.auto import tqdm

from .arclength import PseudoArclength, join_directions
from .collocation import ArclengthScales, CollocationScheme, adapted_mesh, remesh_profile
from .curve_events import (CurveState, analyse_curve_point, curve_special_point, detect_curve_events,
                           edge_end, end_by_extrapolation, locate_curve_event, locate_edge,
                           pair_spread)
from .cycle_curves import FoldCurveProblem, TorusCurveProblem
from .results import STOP_BOUNDS, STOP_CODIM2, STOP_EQUILIBRIUM, BifurcationCurve, SpecialPoint
from .settings import ContinuationSettings, make_settings

__all__ = ["continue_cycle_bifurcation_curve"]

PROBLEMS = {"LPC": FoldCurveProblem, "NS": TorusCurveProblem}


def _start(system, point: SpecialPoint, second_index, scales, ntst=None):
    """Problem and unknown vector at the located one-parameter point (its orbit moved to an
    adapted mesh of ``ntst`` intervals if given)."""
    cyc = point.cycle
    mesh, profile = cyc.mesh, cyc.profile
    if ntst is not None and ntst != cyc.ntst:
        scheme = CollocationScheme.make(cyc.ncol)
        fine = np.interp(np.linspace(0.0, 1.0, ntst + 1), np.linspace(0.0, 1.0, cyc.ntst + 1), cyc.mesh)
        mesh = adapted_mesh(scheme, fine, remesh_profile(scheme, cyc.mesh, profile, fine))
        profile = remesh_profile(scheme, cyc.mesh, cyc.profile, mesh)
    prob = PROBLEMS[point.type](system, cyc.parameters, (cyc.index, second_index), mesh,
                                cyc.ncol, scales)
    u0 = prob.coll.pack(profile, cyc.period, [cyc.parameters[cyc.index],
                                              cyc.parameters[second_index]])
    if point.type == "NS":
        u0 = np.append(u0, point.info["angle"])
    return prob, u0


def _remesh(prob, st: CurveState, s):
    """The curve problem on an adapted mesh, with the point corrected on it (or None)."""
    coll = prob.coll
    X, T, _ = prob.unpack(st.arc.u)
    new_mesh = adapted_mesh(coll.scheme, coll.mesh, X)
    if np.max(np.abs(np.diff(new_mesh) / np.diff(coll.mesh) - 1.0)) < 0.1:
        return None
    nprob = type(prob)(coll.system, coll.p, coll.free, new_mesh, coll.m, coll.scales)
    tail = st.arc.u[coll.nX:]
    un = np.concatenate([remesh_profile(coll.scheme, coll.mesh, X, new_mesh).ravel(), tail])
    tX = coll.unpack(st.arc.tangent)[0]
    tn = np.concatenate([remesh_profile(coll.scheme, coll.mesh, tX, new_mesh).ravel(),
                         st.arc.tangent[coll.nX:]])
    tn /= np.sqrt(np.dot(nprob.weights * tn, tn))
    drv = PseudoArclength(nprob, s)
    res = drv.correct(un, un, tn, 0.0, nprob.make_reference(un))
    if not res.converged:
        return None
    arc = drv.make_point(res.u, tn, st.arc.s, res.iterations)
    return nprob, drv, analyse_curve_point(nprob, arc, st.kind, st)


def _inside(bounds, p2d) -> bool:
    """Whether the two parameters lie in the box."""
    return all(bounds[c][0] <= p2d[c] <= bounds[c][1] for c in range(2))


def _step_end(drv, prob, A: CurveState, st: CurveState, bounds, amp_min, theta_min, k, specials):
    """Locate the events between ``A`` and ``st``; ``(stop, end, last state)`` if the curve ends
    there (a terminal resonance, the box edge, the equilibrium), else None."""
    events = detect_curve_events(A, st)
    for kind in events:
        located = locate_curve_event(drv, prob, A, st, kind, k)
        if located is None or not _inside(bounds, located[1].p2d):
            continue
        sp_, at = located
        if st.kind == "NS" and kind in ("R1", "R2"):
            target = 1.0 if kind == "R1" else -1.0
            spread, ref = pair_spread(at, target), pair_spread(A, target)
            sp_.info["defective"] = bool(spread < 0.5 * ref)
            sp_.info["eigenvector_spread"] = [spread, ref]
            if sp_.info["defective"]:
                return STOP_CODIM2, sp_, at    # the NS curve ends at the strong resonance
        specials.append(sp_)
    if not _inside(bounds, st.p2d):
        edge = locate_edge(drv, prob, A, st, bounds, k)
        return STOP_BOUNDS, edge_end(edge, k + 1), edge
    if st.vanished(A, amp_min):
        return STOP_EQUILIBRIUM, end_by_extrapolation(prob, [A], st, "amplitude", k), None
    if st.kind == "NS" and st.folded < min(theta_min, A.folded) and "R1" not in events:
        return STOP_CODIM2, end_by_extrapolation(prob, [A, st], None, "R1", k + 1), st
    return None


def retrace_cut(states, specials, rtol: float = 1e-5, steps_past: int = 3):
    """``(states, specials, CPC point)`` cut at the last CPC point if the curve, a few steps past it,
    has come back onto its own track before it; else None.

    The bicycle is left-right symmetric: the two mirror-image cycles born at a branch point of
    cycles fold at the same parameters, so a fold curve of such cycles turns at a cusp (CPC)
    into the fold of the mirror cycle and retraces its track in (v, k_beta). The rest adds nothing,
    and the curve ends at the cusp. `rtol`: distance to the track relative to the parameters'
    magnitude (a generic cusp's two branches part as s^(3/2), far above it a few steps on)."""
    cpcs = [z for z in specials if z.type == "CPC"]
    if not cpcs:
        return None
    k = cpcs[-1].branch_index
    if k < 1 or len(states) - 1 < k + steps_past:
        return None
    track = np.array([z.p2d for z in states[:k + 1]], float)
    scale = np.maximum(np.abs(track).max(axis=0), 1e-300)
    a, b, q = track[:-1] / scale, track[1:] / scale, np.asarray(states[-1].p2d, float) / scale
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    if np.min(np.linalg.norm(a + t[:, None] * ab - q, axis=1)) >= rtol:
        return None
    return states[:k + 1], [z for z in specials if z.branch_index <= k], cpcs[-1]


def _one_direction(prob, first: CurveState, bounds, s, adapt_mesh, theta_min, amp_min, bar):
    """Accepted states, special points and the end (stop reason, end point) of one direction."""
    drv = PseudoArclength(prob, s)
    states, specials = [first], []
    stop, end = "", None
    h = s.h0
    while not stop:
        remeshed = False
        gen = drv.run(states[-1].arc, h)
        for arc in gen:
            st = analyse_curve_point(prob, arc, first.kind, states[-1])
            done = _step_end(drv, prob, states[-1], st, bounds, amp_min, theta_min, len(states) - 1,
                             specials)
            if done is not None:
                stop, end, last = done
                if last is not None:
                    states.append(last)
                break
            states[-1].arc.lin = None          # only the newest point's linearisation is reused
            states.append(st)
            cut = retrace_cut(states, specials) if first.kind == "LPC" else None
            if cut is not None:
                states, specials, end = cut
                stop = STOP_CODIM2
                break
            bar.update(1)
            h = drv.last_step
            if len(states) >= s.max_steps:
                stop = "max_steps reached"
                break
            if adapt_mesh and len(states) % adapt_mesh == 0:
                new = _remesh(prob, st, s)
                if new is not None:
                    prob, drv, states[-1] = new
                    remeshed = True
                    break
        else:
            stop, end = _gave_up(prob, drv, states, theta_min)
        gen.close()
        if not remeshed and not stop:
            stop = drv.stop_reason or "step size below h_min"
    return states, specials, stop, end


def _gave_up(prob, drv, states, theta_min):
    """Stop reason and end when the continuation itself stopped (Newton next to a Jordan
    block at +1 or -1 of an NS curve: the strong resonance is extrapolated)."""
    last = states[-1]
    if last.kind == "NS" and min(last.folded, np.pi - last.folded) < 4 * theta_min and len(states) > 1:
        what = "R1" if last.folded < np.pi / 2 else "R2"
        return STOP_CODIM2, end_by_extrapolation(prob, states[-3:], None, what, len(states) - 1)
    return drv.stop_reason, None


def continue_cycle_bifurcation_curve(system, point: SpecialPoint, second_index: int, *,
                                     bounds1: Sequence[float] = (-np.inf, np.inf),
                                     bounds2: Sequence[float] = (-np.inf, np.inf),
                                     parameter_scales: Sequence[float] = (1.0, 1.0),
                                     direction="both", adapt_mesh: int = 0, ntst: Optional[int] = None,
                                     theta_min: float = 0.02, amplitude_min: Optional[float] = None,
                                     settings: Optional[ContinuationSettings] = None,
                                     progress: bool = False, **overrides) -> BifurcationCurve:
    """Continue an LPC or NS point of a cycle branch in two parameters.

    Parameters
    ----------
    point : a located 'LPC' or 'NS' :class:`SpecialPoint` (its orbit seeds the curve).
    second_index : index of the second free parameter (the first is the point's own).
    bounds1, bounds2 : the box; a curve that leaves it ends on its edge.
    parameter_scales : scales of the two parameters in the arclength metric.
    direction : +1 / -1 (initial sign of the change of the second parameter) or 'both'.
    adapt_mesh : redistribute the mesh every this many steps (0: never).
    ntst : mesh intervals of the curve (default: the point's own mesh).
    theta_min : an NS curve ends at R1 / R2 when theta or pi - theta drops below this (rad).
    amplitude_min : the curve ends at the equilibrium when the orbit's scaled half
        peak-to-peak amplitude drops below this (default: 1e-3 of the starting one).
    settings, overrides : :class:`ContinuationSettings` and field overrides.

    Returns
    -------
    BifurcationCurve ordered along the curve (for 'both': from the -1 end to the +1 end),
    with its codim-2 points in ``special_points`` and its two ends in ``ends``.
    """
    if point.type not in PROBLEMS or point.cycle is None:
        raise ValueError(f"need a located LPC or NS point with its orbit, got {point.type!r}")
    s = make_settings(settings, **overrides)
    sc = point.info.get("scales") or {}
    scales = ArclengthScales(tuple(float(x) for x in parameter_scales), sc.get("period", 1.0),
                             sc.get("state"))
    prob, u0 = _start(system, point, int(second_index), scales, ntst)
    drv = PseudoArclength(prob, s)
    k2 = prob.coll.nX + 2
    t_fix = np.zeros(prob.size)
    t_fix[k2] = 1.0 / prob.weights[k2]
    ref = prob.make_reference(u0)
    res = drv.correct(u0, u0, t_fix, 0.0, ref)
    if not res.converged:
        raise RuntimeError(f"could not converge to the {point.type} point on its defining system")
    bounds = (tuple(bounds1), tuple(bounds2))
    dirs = [-1, 1] if direction == "both" else [int(np.sign(direction))]
    bar = tqdm(total=s.max_steps * len(dirs), desc=f"{point.type} curve", disable=not progress,
               leave=False)
    parts = []
    for d in dirs:
        arc = drv.make_point(res.u, d * t_fix, 0.0, res.iterations)
        first = analyse_curve_point(prob, arc, point.type, None)
        amp_min = 1e-3 * first.amplitude if amplitude_min is None else amplitude_min
        parts.append((d,) + _one_direction(prob, first, bounds, s, adapt_mesh, theta_min,
                                           amp_min, bar))
    bar.close()
    return _assemble(point.type, prob, parts, len(dirs))


def _assemble(kind, prob, parts, ndirs) -> BifurcationCurve:
    """One curve from the parts of both directions (the -1 part reversed)."""
    states, specials, stops, ends = join_directions(parts, ndirs)
    i1, i2 = prob.coll.free
    pts = [curve_special_point(prob, z, kind, k) for k, z in enumerate(states)]
    return BifurcationCurve(kind, i1, i2, np.array([z.p2d[0] for z in states]),
                            np.array([z.p2d[1] for z in states]), np.array([z.T for z in states]),
                            np.array([z.floquet.multipliers for z in states]),
                            np.array([z.amplitude_vector for z in states]), pts,
                            "; ".join(stops), special_points=specials, ends=ends,
                            angle=np.array([z.folded for z in states]),
                            normal_form=np.array([z.normal_form for z in states]),
                            coefficients=[z.coefficients for z in states],
                            unit_circle_error=np.array([z.unit_circle_error for z in states]))
