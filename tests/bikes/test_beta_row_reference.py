"""The derived linear mechanics (sympy, `bikes.derivation`) against independent references, entry by entry,
with the beta row and column in view (the Whipple benchmark checks only the rigid-frame part, and the paper's
numbers check beta only through integral quantities such as the Hopf speeds: a 2 % error in M[beta, delta]
moves H_wobble by 0.005 m/s).

References:
* by hand, a point mass (and then a body with a known inertia) on the front frame, every other mass zero:
  M = m j j^T + W^T I W with j the lateral partial velocities written out below (beta axis through the steer
  axis at height h_beta, direction (cos lam, 0, -sin lam); steer axis (sin lam, 0, cos lam));
* the exact numpy kinematics of the multibody model (`bikes.multibody.kinematics`, written apart from the
  sympy derivation): M = sum m v_i.v_j + w_i^T I w_j from its body velocities per unit q', Kg = the Hessian
  of the potential on the front-contact constraint (pitch from `solve_pitch`), G = the wheels' spin
  gyroscopic couple, and the contact, heading, camber and sensor rows by finite differences of its poses.
"""
import math

import numpy as np
import pytest

from bikes import load_bike
from bikes.derivation import PARAMETER_NAMES, linear_terms
from bikes.linear import BETA, DELTA, PHI, parameter_vector
from bikes.multibody import kinematics as kin

Q5 = (kin.Y, kin.PSI, kin.PHI, kin.DELTA, kin.BETA)  # the reduced q in the multibody coordinates
# The references use central differences (1e-6 on the poses; measured agreement 3e-13 of the largest entry).
RTOL = 1e-9
KG_RTOL = 1e-5  # Hessian of the potential by differences of 1e-3 rad: measured 4e-7


def _params(bike_name="racing-hands-on"):
    bike = load_bike(bike_name)
    return dict(zip(PARAMETER_NAMES, parameter_vector(bike)))


def _terms(p: dict) -> dict:
    return linear_terms([p[n] for n in PARAMETER_NAMES])


def _close(derived, reference, what, rtol=RTOL):
    scale = max(np.abs(reference).max(), 1e-12)
    err = np.abs(np.asarray(derived) - reference) / scale
    assert err.max() <= rtol, (f"{what}: derived\n{np.asarray(derived)}\nreference\n{reference}\n"
                               f"rel. error {err.max():.2e}")


def _close_beta(derived, reference, what, rtol=RTOL):
    """The whole matrix, then the beta row and column against their own largest entry, so that an error
    in a small beta entry is not hidden by the large ones."""
    _close(derived, reference, what, rtol)
    _close(derived[BETA, :], reference[BETA, :], f"{what}[beta, :]", rtol)
    _close(derived[:, BETA], reference[:, BETA], f"{what}[:, beta]", rtol)
    for j in (PHI, DELTA):
        _close(derived[BETA, j], reference[BETA, j], f"{what}[beta, {j}]", max(rtol, 1e-9))


# ---- by hand: one point mass / one body on the front frame --------------------------------------------
def _front_only(p: dict, mass_kg: float, inertia=(0.0, 0.0, 0.0, 0.0)) -> dict:
    q = dict(p)
    for name in ("mR", "IRxx", "IRyy", "mB", "IBxx", "IByy", "IBzz", "IBxz", "mF", "IFxx", "IFyy"):
        q[name] = 0.0
    q["mH"] = mass_kg
    q["IHxx"], q["IHyy"], q["IHzz"], q["IHxz"] = inertia
    return q


def _hand_partials(p: dict) -> np.ndarray:
    """Lateral partial velocities of the front-frame mass centre (xH, zH), by hand: y' -> 1; yaw about the
    rear contact -> x; roll about the road line -> -z; steer about the steer axis and beta about the beta
    axis, both through Pb = (xb, -h_beta): the y component of axis x (r - Pb)."""
    lam, h = p["lam"], p["hbeta"]
    xb = p["w"] + p["c"] - h * math.tan(lam)
    dx, dz = p["xH"] - xb, p["zH"] + h
    return np.array([1.0, p["xH"], -p["zH"], math.cos(lam) * dx - math.sin(lam) * dz,
                     -math.sin(lam) * dx - math.cos(lam) * dz])


def test_point_mass_on_the_front_frame_by_hand():
    p = _front_only(_params(), mass_kg=7.0)
    j = _hand_partials(p)
    M = _terms(p)["M"]
    _close(M, 7.0 * np.outer(j, j), "M of a 7 kg point mass on the front frame")
    # the beta entries in closed form: m d^2 with d the distance of the mass from the beta axis
    lam, h = p["lam"], p["hbeta"]
    xb = p["w"] + p["c"] - h * math.tan(lam)
    d = math.sin(lam) * (p["xH"] - xb) + math.cos(lam) * (p["zH"] + h)
    assert M[BETA, BETA] == pytest.approx(7.0 * d * d, rel=1e-9)


def test_body_with_inertia_on_the_front_frame_by_hand():
    inertia = (0.3, 0.25, 0.12, -0.05)  # Ixx, Iyy, Izz, Ixz in kg m^2, benchmark axes
    p = _front_only(_params(), mass_kg=4.0, inertia=inertia)
    j = _hand_partials(p)
    ixx, iyy, izz, ixz = inertia
    I = np.array([[ixx, 0, ixz], [0, iyy, 0], [ixz, 0, izz]])
    lam = p["lam"]
    # angular partial velocities: y' none, yaw z, roll x, steer the steer axis, beta the beta axis
    W = np.array([[0, 0, 0], [0, 0, 1], [1, 0, 0], [math.sin(lam), 0, math.cos(lam)],
                  [math.cos(lam), 0, -math.sin(lam)]], float)
    _close(_terms(p)["M"], 4.0 * np.outer(j, j) + W @ I @ W.T, "M of a body with inertia on the front frame")


# ---- the multibody model's kinematics -------------------------------------------------------------
def _geometry(p: dict) -> kin.Geometry:
    return kin.Geometry(w=p["w"], c=p["c"], lam=p["lam"], rR=p["rR"], rF=p["rF"], xB=p["xB"], zB=p["zB"],
                        xH=p["xH"], zH=p["zH"], hbeta=p["hbeta"])


def _bodies(p: dict) -> dict:
    """{kinematics body: (mass kg, inertia about its mass centre in benchmark axes)}; the twist body is massless."""
    def frame(m, ixx, iyy, izz, ixz):
        return p[m], np.array([[p[ixx], 0, p[ixz]], [0, p[iyy], 0], [p[ixz], 0, p[izz]]])
    return {"rear_wheel": (p["mR"], np.diag([p["IRxx"], p["IRyy"], p["IRxx"]])),
            "rear_frame": frame("mB", "IBxx", "IByy", "IBzz", "IBxz"),
            "front_frame": frame("mH", "IHxx", "IHyy", "IHzz", "IHxz"),
            "front_wheel": (p["mF"], np.diag([p["IFxx"], p["IFyy"], p["IFxx"]]))}


def _partials(geo) -> list[dict]:
    """Body velocities per unit q'_j (j over the reduced q), at q = 0; wheel spins held (they enter G)."""
    out = []
    for i in Q5:
        u = np.zeros(kin.N_Q)
        u[i] = 1.0
        out.append(kin.body_velocities(geo, np.zeros(kin.N_Q), u))
    return out


def _mass_matrix(p: dict) -> np.ndarray:
    parts = _partials(_geometry(p))
    M = np.zeros((5, 5))
    for body, (m, inertia) in _bodies(p).items():
        v = np.array([pt[body][0] for pt in parts])
        w = np.array([pt[body][1] for pt in parts])
        M += m * v @ v.T + w @ inertia @ w.T
    return M


def _gyroscopic(p: dict) -> np.ndarray:
    """Spin couple of the wheels (spinning at -v/r about their axles, the right axle y of the carrier):
    v G[r, j] = W_r . (W_j x axle) I_yy (-v/r); the forward motion itself is a Galilean translation."""
    parts = _partials(_geometry(p))
    G = np.zeros((5, 5))
    for body, iyy, radius in (("rear_wheel", p["IRyy"], p["rR"]), ("front_wheel", p["IFyy"], p["rF"])):
        w = np.array([pt[body][1] for pt in parts])
        G += -iyy / radius * np.array([[wr @ np.cross(wj, [0.0, 1.0, 0.0]) for wj in w] for wr in w])
    return G


def _potential_per_g(geo, p, phi, delta, beta) -> float:
    """-sum m z of the mass centres (z down), the pitch putting the front wheel on the road."""
    q = np.zeros(kin.N_Q)
    q[kin.PHI], q[kin.DELTA], q[kin.BETA] = phi, delta, beta
    q[kin.THETA] = kin.solve_pitch(geo, phi, delta, beta)
    poses = kin.poses(geo, q)
    return -sum(m * poses[body][0][2] for body, (m, _) in _bodies(p).items())


def _gravity_stiffness(p: dict, h: float = 1e-3) -> np.ndarray:
    geo = _geometry(p)
    K = np.zeros((5, 5))
    lateral = (PHI, DELTA, BETA)
    for a in lateral:
        for b in lateral:
            def V(da, db):
                x = np.zeros(5)
                x[a] += da
                x[b] += db
                return _potential_per_g(geo, p, x[PHI], x[DELTA], x[BETA])
            K[a, b] = (V(h, h) - V(h, -h) - V(-h, h) + V(-h, -h)) / (4 * h * h)
    return K


def _point_rows(p: dict, body: str, point: np.ndarray) -> np.ndarray:
    """Lateral partial velocities of a point fixed to `body` (benchmark coordinates at q = 0)."""
    geo = _geometry(p)
    centre = kin.poses(geo, np.zeros(kin.N_Q))[body][0]
    return np.array([(pt[body][0] + np.cross(pt[body][1], point - centre))[1] for pt in _partials(geo)])


def _axle_rows(p: dict, body: str):
    """(heading, camber) rows: -d(axle . x)/dq and d(axle . z)/dq of the wheel's axle."""
    geo = _geometry(p)
    h = 1e-6
    heading, camber = np.zeros(5), np.zeros(5)
    for j, i in enumerate(Q5):
        dq = np.zeros(kin.N_Q)
        dq[i] = h
        d = (kin.poses(geo, dq)[body][1][:, 1] - kin.poses(geo, -dq)[body][1][:, 1]) / (2 * h)
        heading[j], camber[j] = -d[0], d[2]
    return heading, camber


@pytest.fixture(scope="module", params=["racing-hands-on", "benchmark"])
def case(request):
    p = _params(request.param)
    return p, _terms(p)


def test_mass_matrix_against_the_multibody_kinematics(case):
    p, terms = case
    _close_beta(terms["M"], _mass_matrix(p), "M")


def test_gyroscopic_matrix_against_the_wheel_spin_couple(case):
    p, terms = case
    _close_beta(terms["G"], _gyroscopic(p), "G")


def test_gravity_stiffness_against_the_potential_on_the_contact_constraint(case):
    p, terms = case
    _close_beta(terms["Kg"], _gravity_stiffness(p), "Kg", KG_RTOL)


def test_contact_heading_camber_and_sensor_rows(case):
    p, terms = case
    rear_contact, front_contact = np.zeros(3), np.array([p["w"], 0.0, 0.0])
    J_ref = np.array([_point_rows(p, "rear_frame", rear_contact), _point_rows(p, "front_frame", front_contact)])
    _close(terms["J"], J_ref, "J (lateral partial velocities of the contact points)")
    # the front contact's beta entry in closed form: c sin(lam) - h_beta / cos(lam)
    assert terms["J"][1, BETA] == pytest.approx(p["c"] * math.sin(p["lam"]) - p["hbeta"] / math.cos(p["lam"]), rel=1e-9)
    rows = [_axle_rows(p, "rear_wheel"), _axle_rows(p, "front_wheel")]
    _close(terms["H"], np.array([r[0] for r in rows]), "H (heading of the wheels)")
    _close(terms["Gam"], np.array([r[1] for r in rows]), "Gam (camber of the wheels)")
    geo = _geometry(p)
    parts = _partials(geo)
    torque_rows = [np.array([pt[body][1][2] for pt in parts]) for body in ("rear_frame", "front_frame")]
    Bt_ref = np.column_stack([J_ref[0], torque_rows[0], J_ref[1], torque_rows[1]])
    _close(terms["Bt"], Bt_ref, "Bt (generalised tyre forces)")
    _close(terms["JS"], _point_rows(p, "rear_frame", np.array([p["xS"], 0.0, p["zS"]]))[None, :], "JS (sensor)")
