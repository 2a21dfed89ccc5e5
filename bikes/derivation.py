"""Symbolic derivation of the linearised bicycle mechanics with sympy.physics.mechanics (Kane's method).

Configuration: generalised coordinates q = (y, psi, phi, delta, beta): lateral position of the rear
contact, yaw, roll, steer, frame twist (Meijaard 2007 axes: x forward, y right, z down). The rear frame
pitch theta is a dependent coordinate fixed by the holonomic front-contact constraint; it is second
order in q (symmetry), so it enters only the potential energy, through its second-order expansion.
The wheels spin at -v/r about their axles (rolling at forward speed v; first-order spin perturbations
vanish by left/right symmetry). The forward motion x = v t is a uniform translation and leaves the
mechanics unchanged (Galilean invariance); it enters only through the contact kinematics.

Linearising Kane's equations  Fr + Fr* = 0  about straight running gives

    M q'' + v G q' + g Kg q = Bt [Fy_r, Mz_r, Fy_f, Mz_f]^T + (spring-damper terms on delta, beta)

and the contact kinematics  alpha_hat = H q - J q' / v,  gamma_hat = Gam q  for both wheels, where
J (rows) are the partial velocities of the contact points along y, so that Bt's force columns are J^T.
All matrices are functions of the parameter symbols below; `linear_terms()` returns a fast numeric
function of them, derived once and cached on disk.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

# Parameter symbols, in the order of the numeric parameter vector.
PARAMETER_NAMES = (
    "w", "c", "lam", "rR", "rF",
    "mR", "IRxx", "IRyy",
    "mB", "xB", "zB", "IBxx", "IByy", "IBzz", "IBxz",
    "mH", "xH", "zH", "IHxx", "IHyy", "IHzz", "IHxz",
    "mF", "IFxx", "IFyy",
    "hbeta",  # height of the beta axis on the steer axis, m
    "xS", "zS",  # IMU position on the rear frame, m (benchmark axes)
)
COORDINATES = ("y", "psi", "phi", "delta", "beta")
OUTPUT_NAMES = ("M", "G", "Kg", "Bt", "H", "J", "Gam", "JS")


def _derive():
    """Return {name: sympy Matrix} of the linear terms (see module docstring). One function of ~140
    lines on purpose: a single Kane's-method derivation (frames, points, velocities, forces,
    linearisation) that reads top to bottom, its steps sharing a dozen frames and symbols."""
    import sympy as sm
    import sympy.physics.mechanics as me

    p = {n: sm.Symbol(n, real=True) for n in PARAMETER_NAMES}
    v = sm.Symbol("v", positive=True)
    q = me.dynamicsymbols("y psi phi delta beta")
    y, psi, phi, delta, beta = q
    qd = [qi.diff(me.dynamicsymbols._t) for qi in q]
    qdd = [qi.diff(me.dynamicsymbols._t) for qi in qd]
    theta = sm.Symbol("theta")  # rear-frame pitch (dependent), used in the potential only
    zero = {qi: 0 for qi in q} | {qi: 0 for qi in qd} | {qi: 0 for qi in qdd}

    lam = p["lam"]
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [psi, N.z])  # yaw
    L = A.orientnew("L", "Axis", [phi, A.x])  # roll about the rear contact line

    def frames(pitch):
        """Rear frame B, twisted frame T (beta) and steered front frame H for a given pitch."""
        B = L.orientnew("B", "Axis", [pitch, L.y])
        beta_axis = sm.cos(lam) * B.x - sm.sin(lam) * B.z  # in the symmetry plane, normal to the steer axis
        T = B.orientnew("T", "Axis", [beta, beta_axis])
        steer_axis = sm.sin(lam) * T.x + sm.cos(lam) * T.z  # pointing down
        H = T.orientnew("H", "Axis", [delta, steer_axis])
        return B, T, H

    def points(B, T, H):
        """Mass centres and contact-related points (reference-configuration coordinates)."""
        O = me.Point("O")
        O.set_vel(N, 0)
        P = O.locatenew("P", y * N.y)  # rear contact
        Rc = P.locatenew("Rc", -p["rR"] * L.z)  # rear wheel centre
        Bc = Rc.locatenew("Bc", p["xB"] * B.x + (p["zB"] + p["rR"]) * B.z)
        S = Rc.locatenew("S", p["xS"] * B.x + (p["zS"] + p["rR"]) * B.z)  # IMU on the rear frame
        xb = p["w"] + p["c"] - p["hbeta"] * sm.tan(lam)  # beta-axis point on the steer axis
        Pb = Rc.locatenew("Pb", xb * B.x + (p["rR"] - p["hbeta"]) * B.z)
        Hc = Pb.locatenew("Hc", (p["xH"] - xb) * H.x + (p["zH"] + p["hbeta"]) * H.z)
        Fc = Pb.locatenew("Fc", (p["w"] - xb) * H.x + (p["hbeta"] - p["rF"]) * H.z)
        Qf = Fc.locatenew("Qf", p["rF"] * H.z)  # point of the fork at the front contact (q = 0)
        Pr = Rc.locatenew("Pr", p["rR"] * B.z)  # point of the rear frame at the rear contact
        return dict(Rc=Rc, Bc=Bc, S=S, Hc=Hc, Fc=Fc, Qf=Qf, Pr=Pr), O

    # ---- dynamics (pitch is second order: it does not enter the inertia terms) ----------------
    B, T, H = frames(0)
    pts, O = points(B, T, H)
    spin_R = -v / p["rR"]
    spin_F = -v / p["rF"]
    wheel_R = me.ReferenceFrame("WR")
    wheel_R.orient(B, "DCM", sm.eye(3))
    wheel_R.set_ang_vel(B, spin_R * B.y)  # axisymmetric wheel: orientation about the axle is irrelevant
    wheel_F = me.ReferenceFrame("WF")
    wheel_F.orient(H, "DCM", sm.eye(3))
    wheel_F.set_ang_vel(H, spin_F * H.y)

    bodies = [
        (p["mB"], pts["Bc"], B, me.inertia(B, p["IBxx"], p["IByy"], p["IBzz"], 0, 0, p["IBxz"])),
        (p["mH"], pts["Hc"], H, me.inertia(H, p["IHxx"], p["IHyy"], p["IHzz"], 0, 0, p["IHxz"])),
        (p["mR"], pts["Rc"], wheel_R, me.inertia(B, p["IRxx"], p["IRyy"], p["IRxx"])),
        (p["mF"], pts["Fc"], wheel_F, me.inertia(H, p["IFxx"], p["IFyy"], p["IFxx"])),
    ]

    # Replace q'' and q' by plain symbols so that q can be set to zero without touching them.
    acc_sym = sm.symbols(f"a0:{len(q)}")
    vel_sym = sm.symbols(f"u0:{len(q)}")
    to_symbols = dict(zip(qdd, acc_sym)) | dict(zip(qd, vel_sym))
    at_q0 = {qi: 0 for qi in q}
    at_u0 = {s: 0 for s in acc_sym + vel_sym}

    def lin(vec, frame=N):
        """Vector at q = 0 with q', q'' kept as symbols (components in N)."""
        return [sm.expand(me.msubs(vec.dot(e), to_symbols).subs(at_q0)) for e in (frame.x, frame.y, frame.z)]

    def at0(expr):
        return sm.simplify(me.msubs(expr, to_symbols).subs(at_q0).subs(at_u0))

    def dot(a, b):
        return sum(x * y for x, y in zip(a, b))

    # Kane's generalised inertia forces Fr* = -sum(m a.v_r + (I.alpha + w x I.w).w_r), linearised:
    # v_r, w_r at q = 0; a and the inertia torque to first order in (q', q'').
    n = len(q)
    fr_star = [0] * n
    for m, point, frame, inertia in bodies:
        vel = point.pos_from(O).dt(N)
        omega = frame.ang_vel_in(N)
        acc = lin(vel.dt(N))
        torque = lin(inertia.dot(omega.dt(N)) + omega.cross(inertia.dot(omega)))
        for r in range(n):
            v_r = lin(vel.diff(qd[r], N))
            w_r = lin(omega.diff(qd[r], N))
            fr_star[r] -= m * dot(acc, v_r) + dot(torque, w_r)
    M = sm.zeros(n, n)
    Gv = sm.zeros(n, n)
    for r in range(n):
        expr = sm.expand(fr_star[r])
        for j in range(n):
            M[r, j] = sm.simplify(-expr.diff(acc_sym[j]).subs(at_u0))
            Gv[r, j] = sm.simplify(-expr.diff(vel_sym[j]).subs(at_u0) / v)

    # ---- gravity on the front-contact constraint manifold -------------------------------------
    Bp, Tp, Hp = frames(theta)
    pts_p, Op = points(Bp, Tp, Hp)
    axle_z = Hp.y.dot(N.z)
    contact_gap = pts_p["Fc"].pos_from(Op).dot(N.z) + p["rF"] * sm.sqrt(1 - axle_z**2)  # lowest point z
    lateral = [phi, delta, beta]
    at_ref = zero | {theta: 0}
    g_theta = sm.simplify(contact_gap.diff(theta).subs(at_ref))
    # potential per unit g (z down: V = -g sum m z)
    V = -sum(m * pts_p[name].pos_from(Op).dot(N.z) for m, name in
             [(p["mB"], "Bc"), (p["mH"], "Hc"), (p["mR"], "Rc"), (p["mF"], "Fc")])
    V_theta = sm.simplify(V.diff(theta).subs(at_ref))
    Kg = sm.zeros(n, n)
    for a in lateral:
        for b in lateral:
            gap_ab = sm.simplify(contact_gap.diff(a).diff(b).subs(at_ref))
            theta_ab = -gap_ab / g_theta  # second-order pitch from the implicit function theorem
            Kg[q.index(a), q.index(b)] = sm.simplify(V.diff(a).diff(b).subs(at_ref) + V_theta * theta_ab)

    # ---- contact kinematics and tyre force input ----------------------------------------------
    rear_axle, front_axle = B.y, H.y
    contacts = [(pts["Pr"], B, rear_axle), (pts["Qf"], H, front_axle)]
    J = sm.zeros(2, n)
    Hm = sm.zeros(2, n)
    Gam = sm.zeros(2, n)
    Bt = sm.zeros(n, 4)
    for k, (point, carrier, axle) in enumerate(contacts):
        vel = point.pos_from(O).dt(N)
        omega = carrier.ang_vel_in(N)
        for j in range(n):
            J[k, j] = at0(vel.diff(qd[j], N).dot(N.y))
            Hm[k, j] = at0(-axle.dot(N.x).diff(q[j]))  # heading angle of the wheel
            Gam[k, j] = at0(axle.dot(N.z).diff(q[j]))  # camber (sin gamma to first order)
            Bt[j, 2 * k] = J[k, j]
            Bt[j, 2 * k + 1] = at0(omega.diff(qd[j], N).dot(N.z))
    JS = sm.Matrix([[at0(pts["S"].pos_from(O).dt(N).diff(qd[j], N).dot(N.y)) for j in range(n)]])
    return {"M": M, "G": Gv, "Kg": Kg, "Bt": Bt, "H": Hm, "J": J, "Gam": Gam, "JS": JS}


# ---------------------------------------------------------------------------------------------
# Cache: the derived matrices are printed once as a small numpy module and reloaded from disk.

def _cache_dir() -> Path:
    root = os.environ.get("SHIMMY_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "shimmy")
    return Path(root)


def _source_key() -> str:
    import sympy

    text = Path(__file__).read_bytes() + sympy.__version__.encode()
    return hashlib.sha256(text).hexdigest()[:16]


def _write_module(path: Path) -> None:
    import sympy as sm

    from bikes._io import atomic_write_text

    mats = _derive()
    flat = []
    for name in OUTPUT_NAMES:
        flat.extend(mats[name])
    replacements, reduced = sm.cse(flat)
    printer = sm.printing.numpy.NumPyPrinter({"fully_qualified_modules": False, "inline": True})
    lines = ["# Generated by bikes/derivation.py from sympy; do not edit.", "from numpy import *", "",
             f"SHAPES = {{{', '.join(f'{nm!r}: {mats[nm].shape}' for nm in OUTPUT_NAMES)}}}", "",
             "def evaluate(params):",
             f"    {', '.join(PARAMETER_NAMES)} = params"]
    for sym, expr in replacements:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    lines.append("    return [" + ", ".join(printer.doprint(e) for e in reduced) + "]")
    atomic_write_text(path, "\n".join(lines) + "\n")


_MODULE = None


def linear_terms_module():
    """The generated module with `evaluate(params) -> flat list` (derives on first use)."""
    global _MODULE
    if _MODULE is None:
        path = _cache_dir() / f"linear_terms_{_source_key()}.py"
        if not path.exists():
            _write_module(path)
        spec = importlib.util.spec_from_file_location(f"shimmy_linear_terms_{_source_key()}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules[spec.name] = module
        _MODULE = module
    return _MODULE


def linear_terms(params) -> dict:
    """Numeric linear terms {name: ndarray} for a parameter vector ordered as PARAMETER_NAMES."""
    import numpy as np

    module = linear_terms_module()
    flat = module.evaluate(tuple(float(x) for x in params))
    out, k = {}, 0
    for name in OUTPUT_NAMES:
        rows, cols = module.SHAPES[name]
        out[name] = np.array([float(x) for x in flat[k:k + rows * cols]]).reshape(rows, cols)
        k += rows * cols
    return out
