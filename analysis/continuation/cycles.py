"""One-parameter continuation of periodic orbits by orthogonal collocation."""
from __future__ import annotations

from typing import List, Optional, Sequence, Union

import numpy as np

from tqdm.auto import tqdm

from .arclength import PseudoArclength
from .collocation import ArclengthScales, CollocationProblem, adapted_mesh, remesh_profile
from .cycle_bifurcations import (CYCLE_EVENTS, CycleState, analyse_cycle, detect_events,
                                 locate_event, make_special_point)
from .results import Branch, Cycle, HopfPoint, SpecialPoint
from .settings import ContinuationSettings, make_settings

__all__ = ["continue_cycles", "cycle_from_samples", "correct_cycle"]


def _hopf_start(system, hp: HopfPoint, mesh, ncol, scales):
    """Trivial orbit at the Hopf point and the eigen-oscillation as initial tangent."""
    prob = CollocationProblem(system, hp.parameters, hp.index, mesh, ncol, scales)
    t = prob.node_times()
    q = hp.eigenvector
    # Re(q exp(2 pi i t)): the linearised oscillation, period-1 in scaled time
    phi = np.outer(np.cos(2 * np.pi * t), q.real) - np.outer(np.sin(2 * np.pi * t), q.imag)
    u0 = prob.pack(np.tile(hp.x, (len(t), 1)), hp.period, hp.parameter)
    t0 = prob.pack(phi, 0.0, 0.0)
    t0 /= np.sqrt(np.dot(prob.weights * t0, t0))
    return prob, u0, t0, prob.phase_row(phi)


def correct_cycle(system, cycle: Cycle,
                  settings: Optional[ContinuationSettings] = None) -> Cycle:
    """Newton-correct an approximate orbit at its fixed parameter value.

    The phase condition is taken against the guess itself.  Raises
    ``RuntimeError`` if Newton does not converge.
    """
    s = make_settings(settings)
    prob = CollocationProblem(system, cycle.parameters, cycle.index, cycle.mesh, cycle.ncol)
    drv = PseudoArclength(prob, s)
    u0 = prob.pack(cycle.profile, cycle.period, cycle.parameter)
    ep = np.zeros(prob.size)
    ep[-1] = 1.0
    res = drv.correct(u0, u0, ep, 0.0, prob.make_reference(u0))
    if not res.converged:
        raise RuntimeError("orbit correction did not converge")
    X, T, pv = prob.unpack(res.u)
    return Cycle(prob.mesh.copy(), X.copy(), float(T), prob.parameters(pv), prob.index, prob.m)


def cycle_from_samples(t, x, parameters, index: int, ntst: int = 40, ncol: int = 4) -> Cycle:
    """Approximate :class:`Cycle` from samples of one period (e.g. a simulation).

    ``t``: times covering exactly one period (t[-1] - t[0] = period);
    ``x``: states ``(n, len(t))``.  The profile is linearly interpolated on a
    uniform mesh; use :func:`correct_cycle` or :func:`continue_cycles` next.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    T = t[-1] - t[0]
    mesh = np.linspace(0.0, 1.0, ntst + 1)
    from .collocation import node_times
    tn = node_times(mesh, ncol)
    prof = np.stack([np.interp(tn * T, t - t[0], xi) for xi in x], axis=1)
    prof[-1] = prof[0]
    return Cycle(mesh, prof, float(T), np.array(parameters, float), int(index), int(ncol))


def _start_from_cycle(system, cyc: Cycle, tangent, direction, scales, s):
    """Correct a given orbit and orient its tangent by ``direction``."""
    prob = CollocationProblem(system, cyc.parameters, cyc.index, cyc.mesh, cyc.ncol, scales)
    drv = PseudoArclength(prob, s)
    u0 = prob.pack(cyc.profile, cyc.period, cyc.parameter)
    ref = prob.make_reference(u0)
    if tangent is None:
        ep = np.zeros(prob.size)
        ep[-1] = 1.0
        res = drv.correct(u0, u0, ep, 0.0, ref)
        if not res.converged:
            raise RuntimeError("could not correct the starting orbit")
        t_prev = direction * ep
        u0 = res.u
    else:
        t_prev = direction * np.asarray(tangent, float)
    return prob, drv.make_point(u0, t_prev, 0.0, 0)


def continue_cycles(system, start: Union[HopfPoint, Cycle, SpecialPoint], *,
                    ntst: int = 40, ncol: int = 4, direction: int = 1,
                    bounds: Sequence[float] = (-np.inf, np.inf), period_max: float = np.inf,
                    amplitude_min: Optional[float] = None, detect: Sequence[str] = CYCLE_EVENTS,
                    parameter_scale: float = 1.0, period_scale: float = 1.0,
                    state_scale=None, adapt_mesh: int = 0, join: Sequence[SpecialPoint] = (),
                    settings: Optional[ContinuationSettings] = None,
                    progress: bool = False, **overrides) -> Branch:
    """Continue a branch of periodic orbits in one parameter.

    Parameters
    ----------
    system : model with ``n``, ``f``, ``fx`` (``fp`` optional).
    start : a :class:`HopfPoint` (branch born there; first step of amplitude
        ~``h0`` along the critical eigenvector), a :class:`Cycle` (corrected
        first; continued in the direction of increasing parameter for
        ``direction=+1``), or a located :class:`SpecialPoint` (continued along
        its stored tangent, reversed for ``direction=-1``).
    ntst, ncol : mesh intervals and collocation degree (Hopf start only;
        other starts keep their own mesh).
    bounds : stop when the parameter leaves ``[lo, hi]``.
    period_max, amplitude_min : stop when the period exceeds ``period_max``
        or the largest scaled half peak-to-peak amplitude drops below
        ``amplitude_min`` (default ``h0 / 2``: the branch ran back into a Hopf point).
    detect : subset of ('LPC', 'BPC', 'PD', 'NS') to detect and locate.
    parameter_scale, period_scale, state_scale : scales in the arclength
        metric ``(dp/ps)^2 + (dT/ts)^2 + int |dx/ss|^2 dt`` (``state_scale``
        scalar or per component; None = 1).  Steps ``h`` are in these units.
    adapt_mesh : redistribute the mesh every this many steps (0: never).
    join : points of other branches (e.g. the BPC points of the branch this one was switched
        from) where the branch ends when it reaches one: a located special point with the same
        parameter and period (to 1e-5 relative: the points of ``join`` need not be
        located) is where it joins that branch (beyond it, a
        branch between two branch points only repeats itself or its mirror image).
    settings, overrides : :class:`ContinuationSettings` and field overrides
        (e.g. ``h_max=0.5, max_steps=300``).
    progress : show a tqdm progress bar.

    Returns
    -------
    Branch with one entry per accepted orbit and the located special points.
    """
    s = make_settings(settings, **overrides)
    kinds = tuple(detect)
    scales = ArclengthScales(float(parameter_scale), float(period_scale), state_scale)
    mesh = np.linspace(0.0, 1.0, ntst + 1)
    if isinstance(start, HopfPoint):
        prob, u0, t0, ref0 = _hopf_start(system, start, mesh, ncol, scales)
        drv = PseudoArclength(prob, s)
        h = s.h0
        first = None
        while h >= s.h_min:
            res = drv.correct(u0 + h * t0, u0, t0, h, ref0)
            if res.converged:
                first = drv.make_point(res.u, t0, 0.0, res.iterations, res.factor)
                break
            h *= s.shrink
        if first is None:
            raise RuntimeError("could not start the cycle branch from the Hopf point")
    else:
        cyc = start.cycle if isinstance(start, SpecialPoint) else start
        tan = start.tangent if isinstance(start, SpecialPoint) else None
        prob, first = _start_from_cycle(system, cyc, tan, 1 if direction >= 0 else -1,
                                        scales, s)
        drv = PseudoArclength(prob, s)

    restart_kind = start.type if isinstance(start, SpecialPoint) else None
    amp_w = np.sqrt(scales.state_weights(system.n))
    amp_min = 0.5 * s.h0 if amplitude_min is None else amplitude_min
    states: List[CycleState] = []
    meshes: List[np.ndarray] = []
    specials: List[SpecialPoint] = []
    stop = ""
    bar = tqdm(total=s.max_steps, desc="cycles", disable=not progress, leave=False)

    def accept(st):
        """Store an accepted orbit; the linearisation is kept only at the newest one (the chord
        Jacobian of the next step: ~2 MB an orbit at ntst = 80)."""
        if states:
            states[-1].arc.lin = None
        states.append(st)
        meshes.append(prob.mesh.copy())
        bar.update(1)

    prev = analyse_cycle(prob, first)
    accept(prev)
    h_next = s.h0
    while len(states) < s.max_steps:
        gen = drv.run(prev.arc, h_next)
        remeshed = False
        for arc in gen:
            st = analyse_cycle(prob, arc)
            events = detect_events(prev, st, kinds)
            if restart_kind and len(states) == 1:
                # a restart from a located point must not find that point again
                events = [e for e in events if e != restart_kind]
            back_to_hopf, joined = False, ""
            for kind in events:
                if kind == "LPC" and _signed_amplitude(prob, prev, st) < 0.0:
                    # the orbit's shape flipped sign: the branch went through zero
                    # amplitude, i.e. back into a Hopf point of the equilibrium.
                    # Locate it on the signed amplitude, which changes sign
                    # regularly there (the fold test t_p does not: Newton is
                    # ill-conditioned at that branch point and the Illinois
                    # iteration on t_p used to spend locate_max_iter in vain).
                    spt = _locate_hopf_end(drv, prob, prev, st, len(states) - 1)
                    back_to_hopf = True
                    if bounds[0] <= spt.parameter <= bounds[1]:
                        specials.append(spt)
                    continue
                spt = locate_event(drv, prob, prev, st, kind, len(states) - 1)
                if kind == "LPC":
                    lo, hi = spt.cycle.extrema()
                    a_loc = np.max((hi - lo) * amp_w)
                    a_nb = min(np.max((prev.x_max - prev.x_min) * amp_w),
                               np.max((st.x_max - st.x_min) * amp_w))
                    if a_loc < 0.25 * a_nb:
                        # amplitude through zero between two larger orbits: the
                        # branch crossed a Hopf point (p is extremal there too)
                        spt.type, back_to_hopf = "H", True
                if bounds[0] <= spt.parameter <= bounds[1]:
                    specials.append(spt)
                    joined = joined or _joins(spt, join)
            if back_to_hopf:
                stop = "branch returned to an equilibrium (Hopf point)"
                break
            if joined:
                stop = f"branch joined another branch at its {joined}"
                break
            X, T, pv = prob.unpack(arc.u)
            if not bounds[0] <= pv <= bounds[1]:
                stop = "parameter left bounds"
                break
            if T > period_max:
                stop = "period above period_max"
                break
            if np.max((st.x_max - st.x_min) * amp_w) / 2.0 < amp_min:
                stop = "amplitude below amplitude_min"
                break
            accept(st)
            prev = st
            if len(states) >= s.max_steps:
                stop = "max_steps reached"
                break
            if adapt_mesh and len(states) % adapt_mesh == 0:
                h_next = drv.last_step
                new = _remesh(system, prob, prev, s)
                if new is not None:
                    prob, drv, prev = new
                    remeshed = True
                    break
        else:
            stop = drv.stop_reason
        gen.close()
        if not remeshed:
            break
    bar.close()
    specials.sort(key=lambda sp: (sp.branch_index, sp.info.get("sigma", 0.0)))
    return _make_branch(prob, states, meshes, specials, stop, start)


def _joins(spt: SpecialPoint, join, rtol: float = 1e-5) -> str:
    """'TYPE at PARAMETER' of the point of ``join`` that ``spt`` coincides with, or ''."""
    for j in join:
        if abs(spt.parameter - j.parameter) <= rtol * max(1.0, abs(j.parameter)) \
                and abs(spt.period - j.period) <= rtol * j.period:
            # where a branch switched at a BPC meets its parent again it turns in the parameter
            # (detected as a fold): that point is the parent's branch point, not an LPC
            spt.info["joins"] = {"type": j.type, "parameter": float(j.parameter), "detected_as": spt.type}
            spt.type = j.type
            return f"{j.type} at {j.parameter:.9g}"
    return ""


def _deviation(prob, st: CycleState) -> np.ndarray:
    """Profile minus its node mean (the orbit's shape about its centre)."""
    X = prob.unpack(st.arc.u)[0]
    return X - X.mean(axis=0)


def _signed_amplitude(prob, ref: CycleState, st: CycleState) -> float:
    """Projection of the shape of ``st`` on that of ``ref``: > 0 on the same side of a Hopf point."""
    return float(np.sum(_deviation(prob, st) * _deviation(prob, ref)))


def _locate_hopf_end(drv, prob, A: CycleState, B: CycleState, branch_index: int) -> SpecialPoint:
    """'H' point where the branch between ``A`` and ``B`` passes through zero amplitude.

    Located on the equilibrium's extended Hopf system (the collocation problem
    is singular there: the trivial orbits cross the branch), started from the
    even fit ``p = p_H + c a^2`` in the signed amplitude ``a`` of ``A`` and ``B``.
    """
    from .hopf import HopfSystem, _newton_dense, critical_eigenvector
    from .system import jac_x

    XA, TA, pA = prob.unpack(A.arc.u)
    XB, TB, pB = prob.unpack(B.arc.u)
    aA, aB = 1.0, _signed_amplitude(prob, A, B) / max(_signed_amplitude(prob, A, A), 1e-300)
    c = (pA - pB) / (aA ** 2 - aB ** 2) if aA ** 2 != aB ** 2 else 0.0
    p_est = pA - c * aA ** 2
    w = aA / (aA - aB)
    T_est = TA + w * (TB - TA)
    x_est = XA.mean(axis=0) + w * (XB.mean(axis=0) - XA.mean(axis=0))
    par = prob.parameters(p_est)
    q, _, lam = critical_eigenvector(jac_x(prob.system, x_est, par), 2 * np.pi / T_est)
    hs = HopfSystem(prob.system, par, [prob.index])
    y, ok, res = _newton_dense(lambda z: hs.residual(z, q), lambda z: hs.jacobian(z, q),
                               hs.pack(x_est, q, abs(lam.imag), par))
    near = B if abs(aB) < aA else A
    spt = make_special_point("H", prob, near, branch_index, bool(ok), float(res),
                             {"test": "Hopf point of the equilibrium (extended system)",
                              "estimate": float(p_est)})
    if ok:
        xh, _, wh, ph = hs.unpack(y)
        spt.parameter, spt.parameters = float(ph[prob.index]), ph.copy()
        spt.period, spt.state = float(2 * np.pi / abs(wh)), xh.copy()
    else:
        spt.parameter, spt.parameters = float(p_est), par.copy()
        spt.period, spt.state = float(T_est), x_est.copy()
    return spt


def _remesh(system, prob, st: CycleState, s):
    """Move to an adapted mesh; returns ``(problem, driver, state)`` or None if not worth it."""
    X, T, pv = prob.unpack(st.arc.u)
    new_mesh = adapted_mesh(prob.scheme, prob.mesh, X)
    if np.max(np.abs(np.diff(new_mesh) / np.diff(prob.mesh) - 1.0)) < 0.1:
        return None
    nprob = CollocationProblem(system, prob.p, prob.index, new_mesh, prob.m, prob.scales)
    Xn = remesh_profile(prob.scheme, prob.mesh, X, new_mesh)
    tX = prob.unpack(st.arc.tangent)[0]
    tXn = remesh_profile(prob.scheme, prob.mesh, tX, new_mesh)
    un = nprob.pack(Xn, T, pv)
    tn = nprob.pack(tXn, st.arc.tangent[-2], st.arc.tangent[-1])
    tn /= np.sqrt(np.dot(nprob.weights * tn, tn))
    ndrv = PseudoArclength(nprob, s)
    res = ndrv.correct(un, un, tn, 0.0, nprob.make_reference(un))
    if not res.converged:
        return None
    arc = ndrv.make_point(res.u, tn, st.arc.s, res.iterations, res.factor)
    return nprob, ndrv, analyse_cycle(nprob, arc)


def _make_branch(prob, states, meshes, specials, stop, start) -> Branch:
    """Collect per-point data into a :class:`Branch`."""
    U = [prob.unpack(st.arc.u) for st in states]
    profiles = np.array([u[0] for u in U])
    par = np.array([u[2] for u in U])
    per = np.array([u[1] for u in U])
    lo = np.array([st.x_min for st in states])
    hi = np.array([st.x_max for st in states])
    mult = np.array([st.floquet.multipliers for st in states])
    return Branch(index=prob.index, parameters0=prob.p.copy(), parameter=par, period=per,
                  amplitude=np.maximum(np.abs(lo), np.abs(hi)), x_min=lo, x_max=hi,
                  multipliers=mult, stable=np.array([st.floquet.stable for st in states]),
                  arclength=np.array([st.arc.s for st in states]), mesh=np.array(meshes),
                  profiles=profiles, ncol=prob.m, special_points=specials, stop_reason=stop,
                  start=start,
                  newton_iterations=np.array([st.arc.newton_iterations for st in states]))
