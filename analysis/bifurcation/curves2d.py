"""The curves of the (v, k_beta) diagram: Hopf, NS and LPC curves with global names and their
codim-2 points.

* Hopf curves: `continue_hopf_curve` from every seed Hopf point that no curve computed so far
  passes through (HH, ZH, GH, BT detected and located; the curve ends on the box edge or at BT).
* NS and LPC curves: `continue_cycle_bifurcation_curve` (minimally augmented defining systems)
  from every seed NS / LPC point not on an earlier curve of its type and mode, both ways, until
  the box edge, a strong resonance R1 (or a defective R2), or the equilibrium (HH / GH).
* Names are global: ``TYPE_mode`` (``H_wo``, ``NS_we``, ``LPC_we``), numbered ``TYPE_mode2``,
  ``TYPE_mode3`` in the order found when several distinct curves share one; a slice point takes the
  name of the curve it lies on (`name_slice_points`), so one curve has one name on every slice.
"""
from __future__ import annotations

import math

import numpy as np

from analysis.continuation import continue_cycle_bifurcation_curve, continue_hopf_curve
from analysis.continuation.results import to_jsonable

from ._common import IK, IV, abbreviation

__all__ = ["CURVE_TYPES", "on_polyline", "hopf_curve", "cycle_curve", "covered", "name_curves",
           "codim2_points", "name_slice_points"]

CURVE_TYPES = ("NS", "LPC")
# tolerance of "the point lies on the curve": distance in (v [m/s], k_beta / 1000 [N m/rad])
ON_CURVE = 2e-3


def on_polyline(v, k, vs, ks, tol=0.05) -> bool:
    """Whether (v, k) lies on the polyline (vs, ks) (k scaled by 1/1000)."""
    if len(vs) < 2:
        return len(vs) == 1 and math.hypot(v - vs[0], (k - ks[0]) / 1000.0) < tol
    P = np.stack([np.asarray(vs, float), np.asarray(ks, float) / 1000.0], axis=1)
    q = np.array([v, k / 1000.0])
    a, b = P[:-1], P[1:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
    dist = np.linalg.norm(a + t[:, None] * d - q, axis=1)
    return bool(dist.min() < tol)


def _point_dict(sp, curve_name: str) -> dict:
    """A codim-2 point (or curve end) of the engine as a plain dict."""
    info = sp.info
    d = {"type": sp.type, "speed_m_s": float(sp.parameters[IV]), "k_beta": float(sp.parameters[IK]),
         "located": bool(sp.located), "curves": [curve_name]}
    for key in ("omega", "omega2"):
        if key in info and info[key] is not None and np.isfinite(info[key]):
            d.setdefault("frequencies_hz", []).append(float(info[key]) / (2 * math.pi))
    if "frequencies_hz" in d:
        d["frequencies_hz"] = sorted(d["frequencies_hz"])
    if sp.cycle is not None:
        d["period_s"] = float(sp.period)
    for key in ("normal_form", "b", "b_w", "kappa", "d", "angle", "defective", "method",
                "lyapunov"):
        if key in info and info[key] is not None:
            d["angle_rad" if key == "angle" else key] = to_jsonable(info[key])
    return d


def hopf_curve(model, label: str, hp, speeds, k_betas, max_steps: int) -> dict:
    """The Hopf curve through the Hopf point ``hp`` (mode ``label``) as a plain dict."""
    hc = continue_hopf_curve(model, hp, None, None, (IV, IK), bounds1=speeds, bounds2=k_betas,
                             scales=(1.0, 1000.0), max_steps=max_steps, h_max=0.1)
    name = f"H_{abbreviation(label)}"
    return {"type": "H", "label": label, "branch": label, "name": name, "speed_m_s": hc.p1,
            "k_beta": hc.p2, "frequency_hz": hc.omega / (2 * math.pi), "lyapunov": hc.lyapunov,
            "stop_reason": hc.stop_reason, "seed": {"speed_m_s": float(hp.parameters[IV]),
                                                    "k_beta": float(hp.parameters[IK])},
            "curve": hc}


def cycle_curve(model, point, speeds, k_betas, adapt_mesh: int, max_steps: int, ntst=None) -> dict:
    """The NS / LPC curve through a slice point (`DiagramPoint`) as a plain dict (orbits on ``ntst``
    intervals; default: the point's own mesh)."""
    bc = continue_cycle_bifurcation_curve(model, point.special, IK, bounds1=speeds, bounds2=k_betas,
                                          parameter_scales=(1.0, 1000.0), h_max=0.2,
                                          max_steps=max_steps, adapt_mesh=adapt_mesh, ntst=ntst)
    name = f"{point.type}_{abbreviation(point.branch)}"
    out = {"type": point.type, "branch": point.branch, "label": point.branch, "name": name,
           "speed_m_s": bc.parameter, "k_beta": bc.second, "period_s": bc.period,
           "stop_reason": bc.stop_reason, "normal_form": bc.normal_form,
           "unit_circle_error_max": float(np.nanmax(bc.unit_circle_error)) if len(bc) else math.nan,
           "seed": {"speed_m_s": point.speed_m_s, "k_beta": float(point.special.parameters[IK])},
           "curve": bc}
    if point.type == "NS":
        out["angle_rad"] = bc.angle
    return out


def covered(kind: str, label: str, v: float, k: float, curves) -> bool:
    """Whether a point of type ``kind`` and mode ``label`` at (v, k) lies on a computed curve."""
    return any(c["type"] == kind and c["branch"] == label
               and on_polyline(v, k, c["speed_m_s"], c["k_beta"], ON_CURVE) for c in curves)


def name_curves(curves) -> None:
    """Global names: the base name, numbered in the order found when several curves share it."""
    groups = {}
    for c in curves:
        base = c["name"].rstrip("0123456789") if c.get("base") is None else c["base"]
        c["base"] = base
        groups.setdefault(base, []).append(c)
    for base, group in groups.items():
        for i, c in enumerate(group):
            c["name"] = base if i == 0 else f"{base}{i + 1}"
            c["first"] = i == 0


def _merge(points: list, new: dict, tol_v=1e-4, tol_k=0.1) -> None:
    """Add a codim-2 point, or the curve name to an equal one already listed."""
    for q in points:
        if q["type"] == new["type"] and abs(q["speed_m_s"] - new["speed_m_s"]) < tol_v \
                and abs(q["k_beta"] - new["k_beta"]) < tol_k:
            q["curves"] = sorted(set(q["curves"]) | set(new["curves"]))
            return
    points.append(new)


def codim2_points(hopf_curves, cycle_curves) -> list:
    """Every codim-2 point and curve end of the curves; an NS / LPC end at zero amplitude is
    matched to the HH / GH point located on a Hopf curve (``match_distance``)."""
    pts = []
    for c in hopf_curves:
        for sp in c["curve"].special_points + [e for e in c["curve"].ends if e is not None]:
            if sp.type != "EP":
                _merge(pts, _point_dict(sp, c["name"]))
    for c in cycle_curves:
        bc = c["curve"]
        for sp in bc.special_points:
            _merge(pts, _point_dict(sp, c["name"]))
        c["ends"] = []
        for e in bc.ends:
            if e is None:
                c["ends"].append(None)
                continue
            d = _point_dict(e, c["name"])
            c["ends"].append(d)
            if e.type in ("HH", "GH", "ZH"):
                _snap(d, pts)
            if e.type != "EP":
                _merge(pts, dict(d))
    return pts


def _snap(end: dict, pts: list) -> None:
    """Replace an extrapolated zero-amplitude end by the point located on the Hopf curves."""
    best, dist = None, math.inf
    for q in pts:
        if q["type"] in ("HH", "GH", "ZH") and q.get("method") is None:
            d = math.hypot(q["speed_m_s"] - end["speed_m_s"], (q["k_beta"] - end["k_beta"]) / 1000.0)
            if d < dist:
                best, dist = q, d
    if best is not None and dist < 1e-2:
        end["match_distance"] = dist
        end["extrapolated"] = {"speed_m_s": end["speed_m_s"], "k_beta": end["k_beta"]}
        end.update({"type": best["type"], "speed_m_s": best["speed_m_s"], "k_beta": best["k_beta"]})


def name_slice_points(diagram, curves) -> None:
    """Rename the H / NS / LPC points of a one-parameter slice after the curve they lie on."""
    for p in diagram.points:
        if p.type not in ("H",) + CURVE_TYPES:
            continue
        k = diagram.k_beta
        for c in curves:
            if c["type"] == p.type and c["branch"] == p.branch \
                    and on_polyline(p.speed_m_s, k, c["speed_m_s"], c["k_beta"], ON_CURVE):
                p.name = c["name"]
                break
    for h in diagram.hopf:
        for p in diagram.points:
            if p.type == "H" and p.special is h.point:
                h.name = p.name
