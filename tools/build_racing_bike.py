#!/usr/bin/env python
"""Regenerate ``bikes/data/racing-hands-on.toml``: a carbon road racing bicycle with an adult male
rider, hands on the brake hoods, upper body leaning forward (the configuration of Tomiati, Colombo,
Magnani 2018, section 2; their parameters come from Klinger et al. 2014, which we do not have).

BUILD-TIME ONLY: this script needs ``bicycleparameters`` (1.5.2) and ``yeadon`` (2.0.1), which are
NOT runtime dependencies of shimmy. shimmy only reads the TOML this script writes (checked in).

    python tools/build_racing_bike.py            # write the TOML, print a summary
    python tools/build_racing_bike.py --stdout   # print the TOML instead of writing it
    python tools/build_racing_bike.py --doc      # also print the markdown tables used
                                                                # in docs/racing-hands-on.md

Where each number comes from (details and reasons in docs/racing-hands-on.md):

* Bicycle geometry (wheelbase, trail, steer-axis tilt, wheel radii) and the mass distribution of the
  frames and wheels: the Bianchi Pista measured by Moore (2012, PhD thesis, UC Davis), shipped with
  bicycleparameters as ``app-data/bicycles/Pista/Parameters/PistaBenchmark.txt`` (read here from the
  installed package). Masses are replaced by those of a carbon road racing bicycle; inertias are
  scaled with the mass (the measured centres of mass and radii of gyration are kept).
* Rider: the Yeadon (1990) 95 anthropometric measurements of "Jason" (the rider of Moore 2012),
  total mass 83.5 kg incl. clothes, helmet and shoes, as published in moorepants/BicycleParameters
  ``data/riders/Jason/RawData/JasonYeadonMeas.txt`` (commit 6f5cbdac50c3e6351bb20d6911e88922357c7d60)
  and csu-hmc/opty ``examples-gallery/advanced/JasonYeadonMeas.txt`` (which adds ``totalmass: 83.5``).
  They are not shipped with the installed packages, so they are transcribed below (in cm).
  yeadon builds the rider; its joint angles are solved here so that the rider sits on the bicycle in
  a racing posture (bicycle fit numbers below), and the segments are combined with the rear frame by
  the parallel-axis theorem, as bicycleparameters' ``rider.configure_rider`` does, except that the
  segment inertias are rotated here (yeadon 2.0.1 rotates them the wrong way; see segment_inertia).
* frame twist k_beta: Tomiati 2018, section 3.1 (4784.2 N m/rad, "the value estimated in [6]").
* tyres: Tomiati 2018, Tables 1-2 (same front and rear).
"""
from __future__ import annotations

import argparse
import copy
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

try:
    import bicycleparameters
    import yeadon
    from bicycleparameters.io import load_parameter_text_file, remove_uncertainties
except ImportError as exc:  # pragma: no cover
    sys.exit(f"build_racing_bike.py needs bicycleparameters and yeadon (build-time only): {exc}")

ROOT = Path(__file__).resolve().parents[1]
# The measured (uncalibrated) set; `shimmy calibrate` turns it into bikes/data/racing-hands-on.toml.
OUT = ROOT / "bikes" / "data" / "racing-hands-on-measured.toml"

PISTA_FILE = (Path(bicycleparameters.__file__).parent / "app-data" / "bicycles" / "Pista" / "Parameters"
              / "PistaBenchmark.txt")
PISTA_SRC = "Moore 2012 (UC Davis) measured Bianchi Pista, bicycleparameters 1.5.2 PistaBenchmark.txt"

# ---------------------------------------------------------------------------------------------
# Rider: Yeadon measurements of Jason (Moore 2012), in cm. Source: see module docstring.
# ---------------------------------------------------------------------------------------------
RIDER_NAME = "Jason (Moore 2012)"
RIDER_MASS_KG = 83.5  # measured total mass incl. clothes, helmet, shoes (opty JasonYeadonMeas.txt;
#                       also mB = 83.5+/-2.0 in BicycleParameters data/riders/Jason/Parameters/JasonRigidBenchmark.txt)
JASON_CM = dict(
    Ls1L=17.6, Ls2L=27.7, Ls3L=38.8, Ls4L=49.3, Ls5L=54.5, Ls6L=15.2, Ls7L=20.8, Ls8L=30.8,
    Ls0p=97, Ls1p=86.5, Ls2p=84.5, Ls3p=90.5, Ls5p=37.5, Ls6p=53, Ls7p=60,
    Ls0w=34.7, Ls1w=31.7, Ls2w=28.5, Ls3w=29.6, Ls4w=34.3, Ls4d=21.5,
    La2L=29.6, La3L=35.3, La4L=55.3, La5L=4.8, La6L=7.6, La7L=14.8,
    La0p=32.9, La1p=29, La2p=27.6, La3p=28, La4p=16.7, La5p=24, La6p=22.5, La7p=11.6,
    La4w=5.6, La5w=9.5, La6w=9.3, La7w=4.5,
    Lb2L=30.3, Lb3L=34.7, Lb4L=57.5, Lb5L=5, Lb6L=8.5, Lb7L=16.1,
    Lb0p=34.5, Lb1p=29.3, Lb2p=28, Lb3p=28.6, Lb4p=16.5, Lb5p=24, Lb6p=24, Lb7p=12.5,
    Lb4w=5.5, Lb5w=10, Lb6w=10.2, Lb7w=4.9,
    Lj1L=6.4, Lj3L=44.1, Lj4L=54.7, Lj5L=88.1, Lj6L=4, Lj8L=14.2, Lj9L=19.7,
    Lj1p=61.4, Lj2p=59, Lj3p=40, Lj4p=28.8, Lj5p=23.5, Lj6p=35.5, Lj7p=25.4, Lj8p=24, Lj9p=22.5,
    Lj8w=10.2, Lj9w=10.4, Lj6d=12.4,
    Lk1L=6, Lk3L=45.7, Lk4L=57.1, Lk5L=87.5, Lk6L=6, Lk8L=16.5, Lk9L=23.9,
    Lk1p=62, Lk2p=57.2, Lk3p=38.3, Lk4p=39.2, Lk5p=26, Lk6p=33.5, Lk7p=25, Lk8p=25, Lk9p=20.5,
    Lk8w=10.1, Lk9w=8.9, Lk6d=12,
)
DENSITY_SET = "Dempster"  # yeadon default; densities are then scaled to the measured mass

# ---------------------------------------------------------------------------------------------
# Carbon road racing bicycle: masses replacing the steel Pista's (typical 2010s catalogue masses,
# each +/- ~20 %; see the doc). Inertias are scaled with mass, centres of mass kept.
# ---------------------------------------------------------------------------------------------
REAR_WHEEL_KG = 1.15   # carbon clincher rim+hub+spokes ~0.80, 700x23c tyre ~0.21, tube ~0.10, QR ~0.05
#                        (the cassette does not spin with the wheel when coasting: it is in the frame)
FRONT_WHEEL_KG = 0.95  # carbon clincher ~0.60, tyre ~0.21, tube ~0.10, QR ~0.05
REAR_FRAME_KG = 3.50   # frame ~1.0, seat post+saddle ~0.45, crankset+BB ~0.75, pedals ~0.25,
#                        chain ~0.25, derailleurs ~0.30, cassette ~0.22, rear brake ~0.15, cables/cages ~0.13
FRONT_FRAME_KG = 1.50  # carbon fork ~0.38, stem ~0.13, bar ~0.23, brake/shift levers ~0.42,
#                        front brake ~0.15, tape, headset parts, computer mount ~0.19

# ---------------------------------------------------------------------------------------------
# Bicycle fit (rider placement); benchmark axes x forward, z down, lengths in m.
# ---------------------------------------------------------------------------------------------
CHAINSTAY = 0.405        # road racing frame (56-58 cm), typical 0.405-0.41 m
BB_DROP = 0.070          # bottom bracket below the wheel axles, typical road 0.068-0.072 m
CRANK = 0.1725           # crank length
SEAT_TUBE_ANGLE = 73.5   # deg from horizontal; the hip joint centre lies on the seat-tube line
KNEE_FLEXION_BDC = 30.0  # deg, knee flexion with the pedal at bottom dead centre (fit rule 25-35 deg,
#                          Holmes et al. 1994; Bini et al. 2011)
# yeadon's foot is a chain of solids along the line ankle joint -> ball -> toes (it has no ankle joint:
# it is built along the shank axis, pointed toes; we turn it about the ankle). With the sole level this
# line slopes FOOT_AXIS_TO_SOLE toe-down (ankle joint ~0.07 m, metatarsal heads ~0.025 m above the sole,
# ~0.15 m apart).
FOOT_AXIS_TO_SOLE = 17.0   # deg
SOLE_ANGLE_BDC = 15.0      # deg toe-down of the sole at bottom dead centre (for the saddle rule)
SOLE_ANGLE_COASTING = 0.0  # deg, soles level on the horizontal pedals
BALL_ABOVE_SPINDLE = 0.04  # metatarsal heads above the pedal spindle axis (sole + cleat + pedal body)
PEDAL_POSITION = "horizontal"  # coasting downhill: right crank forward (3 o'clock), left back
STACK = 0.565            # head-tube top above the bottom bracket (56 cm road racing frame)
STEM_BASE_ABOVE_HT = 0.035  # headset cap + spacer, along the steer axis
STEM_LENGTH = 0.110
STEM_ANGLE = -6.0        # deg relative to the normal of the steerer
HOOD_FORWARD = 0.090     # grip point on the brake hoods ahead of the bar clamp (bar reach + hood)
HOOD_UP = 0.025          # grip point above the bar clamp centre
HOOD_HALF_WIDTH = 0.200  # hoods centre to centre 0.40 m (42 cm bar)
ELBOW_FLEXION = 25.0     # deg, slightly bent elbows on the hoods (input; the trunk angle follows)

# ---------------------------------------------------------------------------------------------
# Frame twist, tyres (Tomiati 2018)
# ---------------------------------------------------------------------------------------------
K_BETA = 4784.2          # N m/rad, Tomiati 2018 section 3.1
BETA_DAMPING_RATIO = 0.02  # structural damping ratio of the front-assembly lateral mode (assumption)
AXLE_TO_CROWN = 0.368    # m, 700c road racing fork (typical 0.365-0.372 m)
RELAXATION_LENGTH = 0.10  # m, both alpha and gamma, to be calibrated
TYRE_TABLE = [  # key, value, unit, table
    ("C_falpha", 13.7510, "1/rad", 1), ("C_fgamma", 0.8594, "1/rad", 1),
    ("C_malpha", -0.3438, "m/rad", 1), ("C_mgamma", 0.0344, "m/rad", 1),
    ("A1", 0.7000, "-", 2), ("A2", 0.6200, "-", 2), ("A3", 0.0400, "m", 2),
    ("A4", -0.0090, "m", 2), ("A5", 3.2300, "-", 2), ("A6", 11.8258, "-", 2),
]

# yeadon global frame (x left, y backward, z up) -> benchmark frame (x forward, y right, z down);
# v_bike = R v_yeadon (bicycleparameters.rider uses the same matrix).
R_YB = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def rad(deg: float) -> float:
    return math.radians(deg)


# --- small rigid-body helpers (bike frame, inertia tensors about each part's centre of mass) ----
class Part:
    def __init__(self, name: str, mass: float, com, inertia):
        self.name, self.mass = name, float(mass)
        self.com = np.asarray(com, float).reshape(3)
        self.inertia = np.asarray(inertia, float).reshape(3, 3)


def combine(name: str, parts: list[Part]) -> Part:
    m = sum(p.mass for p in parts)
    c = sum(p.mass * p.com for p in parts) / m
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com - c
        inertia += p.inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Part(name, m, c, inertia)


def benchmark_body(name: str, mass: float, x: float, z: float, ixx, iyy, izz, ixz) -> Part:
    return Part(name, mass, (x, 0.0, z), [[ixx, 0, ixz], [0, iyy, 0], [ixz, 0, izz]])


# --- the measured bicycle -------------------------------------------------------------------------
def load_pista() -> dict:
    return remove_uncertainties(load_parameter_text_file(str(PISTA_FILE)))


def steer_axis_x(p: dict, height: float) -> float:
    """x of the steer-axis point at `height` above the road (benchmark geometry)."""
    return p["w"] + p["c"] - height * math.tan(p["lam"])


# --- the rider -------------------------------------------------------------------------------------
def make_rider() -> "yeadon.Human":
    meas = {k: v * 0.01 for k, v in JASON_CM.items()}
    human = yeadon.Human(meas, symmetric=True, density_set=DENSITY_SET)
    # scale_human_by_mass mutates the densities dict; give this human its own copy first.
    human.segmental_densities = copy.deepcopy(yeadon.Human.segmental_densities)
    human.scale_human_by_mass(RIDER_MASS_KG)
    return human


def leg_lengths(human) -> tuple[float, float, float]:
    """(thigh, shank, ankle-to-ball) lengths in m, from the (left-right averaged) measurements."""
    m = human.meas
    return m["Lj3L"], m["Lj5L"] - m["Lj3L"], m["Lj8L"]


def fit_points(p: dict, human) -> dict:
    """Bottom bracket, hip joint centre, pedal spindles and hood grip points in the bike frame."""
    rR = p["rR"]
    bb = np.array([math.sqrt(CHAINSTAY**2 - BB_DROP**2), 0.0, -(rR - BB_DROP)])
    thigh, shank, foot = leg_lengths(human)
    # saddle rule: hip-ankle distance at BDC with the knee flexed KNEE_FLEXION_BDC
    reach = math.sqrt(thigh**2 + shank**2 + 2 * thigh * shank * math.cos(rad(KNEE_FLEXION_BDC)))
    ball = bb + np.array([0.0, 0.0, CRANK - BALL_ABOVE_SPINDLE])
    ankle = ball - foot * foot_direction(SOLE_ANGLE_BDC)
    u = np.array([-math.cos(rad(SEAT_TUBE_ANGLE)), 0.0, -math.sin(rad(SEAT_TUBE_ANGLE))])  # up the seat tube
    r0 = bb - ankle  # |r0 + d u| = reach
    b = r0 @ u
    d = -b + math.sqrt(b * b - (r0 @ r0 - reach**2))
    hip = bb + d * u
    # cockpit: stem on the steer axis above the head tube, hoods ahead of the bar clamp
    ht_height = -bb[2] + STACK
    lam = p["lam"]
    up_axis = np.array([-math.sin(lam), 0.0, -math.cos(lam)])
    ht_top = np.array([steer_axis_x(p, ht_height), 0.0, -ht_height])
    stem_base = ht_top + STEM_BASE_ABOVE_HT * up_axis
    normal = np.array([math.cos(lam), 0.0, -math.sin(lam)])  # perpendicular to the steerer, forward-up
    ang = rad(STEM_ANGLE)
    stem_dir = math.cos(ang) * normal + math.sin(ang) * up_axis
    clamp = stem_base + STEM_LENGTH * stem_dir
    grip = clamp + np.array([HOOD_FORWARD, 0.0, -HOOD_UP])
    pedal = {"right": bb + np.array([CRANK, 0.0, 0.0]), "left": bb + np.array([-CRANK, 0.0, 0.0])}
    return dict(bb=bb, hip=hip, seat_tube_length_to_hip=d, ht_top=ht_top, clamp=clamp,
                grip_left=grip + np.array([0.0, -HOOD_HALF_WIDTH, 0.0]),
                grip_right=grip + np.array([0.0, HOOD_HALF_WIDTH, 0.0]),
                pedal_left=pedal["left"], pedal_right=pedal["right"])


def foot_direction(sole_toe_down_deg: float) -> np.ndarray:
    """Unit vector ankle -> ball (bike frame) for a sole at this toe-down angle."""
    a = rad(sole_toe_down_deg + FOOT_AXIS_TO_SOLE)
    return np.array([math.cos(a), 0.0, math.sin(a)])


def to_bike(hip: np.ndarray, v_yeadon) -> np.ndarray:
    return hip + R_YB @ np.asarray(v_yeadon, float).reshape(3)


def grip_point(arm_segment) -> np.ndarray:
    """Palm centre: midway between the base of the thumb and the knuckles (yeadon levels 5, 6).
    Limb solids are built toward -z: a solid's `end_pos` is its proximal end."""
    s = arm_segment.solids
    return 0.5 * (s[3].end_pos + s[4].end_pos).reshape(3)


def ankle_point(leg_segment) -> np.ndarray:
    return leg_segment.solids[2].end_pos.reshape(3)  # proximal end of the ankle-heel solid


def posture(human, pts: dict) -> dict:
    """Solve the joint angles (yeadon CFG) that put the hands on the hoods (elbows flexed
    ELBOW_FLEXION) and the feet on horizontal pedals, the hip joint centre at pts['hip']."""
    hip = pts["hip"]
    foot = leg_lengths(human)[2]
    ankle_target = {side: pts[f"pedal_{side}"] + np.array([0.0, 0.0, -BALL_ABOVE_SPINDLE])
                    - foot * foot_direction(SOLE_ANGLE_COASTING)
                    for side in ("left", "right")}  # ball of the foot over the spindle

    def cfg_of(x):
        som, ca_ext, ca_add, pj_ext, j_flex, pk_ext, k_flex = x
        cfg = {k: 0.0 for k in yeadon.Human.CFGnames}
        cfg.update(somersault=som, CA1extension=ca_ext, CA1adduction=ca_add,
                   CB1extension=ca_ext, CB1abduction=-ca_add,
                   A1A2extension=-rad(ELBOW_FLEXION), B1B2extension=-rad(ELBOW_FLEXION),
                   PJ1extension=pj_ext, J1J2flexion=j_flex, PK1extension=pk_ext, K1K2flexion=k_flex)
        return cfg

    def residual(x):
        human.set_CFG_dict(cfg_of(x))
        r_arm = to_bike(hip, grip_point(human.A2)) - pts["grip_left"]
        r_left = (to_bike(hip, ankle_point(human.J2)) - ankle_target["left"])[[0, 2]]
        r_right = (to_bike(hip, ankle_point(human.K2)) - ankle_target["right"])[[0, 2]]
        return np.concatenate([r_arm, r_left, r_right])

    x0 = np.array([rad(50), rad(-60), rad(0), rad(-120), rad(80), rad(-120), rad(80)])
    lo = [0.0, -math.pi, -math.pi / 2, -math.pi, 0.0, -math.pi, 0.0]
    hi = [math.pi / 2, math.pi / 2, math.pi / 2, math.pi / 2, math.pi, math.pi / 2, math.pi]
    sol = least_squares(residual, x0, bounds=(lo, hi), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if np.abs(sol.fun).max() > 1e-6:
        raise RuntimeError(f"rider posture not reached: residuals {sol.fun} m")
    human.set_CFG_dict(cfg_of(sol.x))
    # mirror check: right hand on the right hood
    err = np.abs(to_bike(hip, grip_point(human.B2)) - pts["grip_right"]).max()
    if err > 1e-6:
        raise RuntimeError(f"right hand misses the hood by {err} m")
    shoulder = to_bike(hip, 0.5 * (human.A1.pos + human.B1.pos))
    d = shoulder - hip
    trunk_deg = math.degrees(math.atan2(d[0], -d[2]))  # hip-shoulder line, forward from vertical
    knee = {"left": math.degrees(sol.x[4]), "right": math.degrees(sol.x[6])}
    # plausibility of the solved posture (brief: trunk 45-60 deg from vertical)
    assert 45.0 <= trunk_deg <= 60.0, trunk_deg
    assert all(40.0 <= k <= 120.0 for k in knee.values()), knee
    return dict(cfg=human.CFG.copy(), trunk_from_vertical_deg=trunk_deg,
                shoulder=shoulder, knee_flexion_deg=knee, ankle_target=ankle_target, residual=sol.fun)


def foot_rotation(leg_segment) -> tuple[np.ndarray, np.ndarray]:
    """yeadon builds the foot along the shank axis (pointed toes). Rotation (about the ankle, in the
    leg's sagittal plane) that turns the foot onto the pedal (sole at SOLE_ANGLE_COASTING); returns
    (Q, ankle) in yeadon axes."""
    ankle = ankle_point(leg_segment)
    knee = leg_segment.pos.reshape(3)  # the segment base is the knee joint
    d = (ankle - knee) / np.linalg.norm(ankle - knee)
    f = R_YB.T @ foot_direction(SOLE_ANGLE_COASTING)  # in yeadon axes
    a = math.atan2(np.cross(d, f)[0], d @ f)  # rotation about yeadon x
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), ankle


# NOTE on yeadon 2.0.1: Segment.inertia and Solid.inertia are computed as R^T I_local R (yeadon's
# inertia.rotate_inertia) although R maps local to global axes (centres of mass are pos + R rel_com),
# so the global inertia of every rotated segment is that of the segment rotated the OTHER way
# (products of inertia of a segment tilted in the sagittal plane change sign). Human.inertia and
# inertia_transformed inherit this. We therefore rotate the local tensors ourselves: R I_local R^T.
def segment_inertia(seg) -> np.ndarray:
    """Inertia about the segment's centre of mass, yeadon global axes (corrected rotation)."""
    r = np.asarray(seg.rot_mat)
    return r @ seg.rel_inertia @ r.T


def solids_part(name: str, seg, solids, hip: np.ndarray, q: np.ndarray | None = None,
                pivot: np.ndarray | None = None) -> Part:
    """Solids of one segment as a bike-frame Part, optionally turned by q (yeadon axes) about pivot."""
    r = np.asarray(seg.rot_mat)
    q = np.eye(3) if q is None else q
    pivot = np.zeros(3) if pivot is None else pivot
    parts = []
    for s in solids:
        c = pivot + q @ (s.center_of_mass.reshape(3) - pivot)
        inertia = q @ (r @ s.rel_inertia @ r.T) @ q.T
        parts.append(Part(s.label, s.mass, to_bike(hip, c), R_YB @ inertia @ R_YB.T))
    return combine(name, parts)


def rider_parts(human, hip: np.ndarray) -> list[Part]:
    """Segments (shanks and feet as separate parts, feet turned onto the pedals) in the bike frame."""
    parts = [Part(seg.label, seg.mass, to_bike(hip, seg.center_of_mass), R_YB @ segment_inertia(seg) @ R_YB.T)
             for seg in (human.P, human.T, human.C, human.A1, human.A2, human.B1, human.B2, human.J1, human.K1)]
    for seg, side in ((human.J2, "left"), (human.K2, "right")):
        parts.append(solids_part(f"{side} shank", seg, seg.solids[:2], hip))
        q, ankle = foot_rotation(seg)
        parts.append(solids_part(f"{side} foot", seg, seg.solids[2:], hip, q, ankle))
    return parts


def steer_axis_inertia(part: Part, p: dict) -> float:
    """Moment of inertia of a part about the steer axis (upright reference configuration)."""
    lam = p["lam"]
    e = np.array([-math.sin(lam), 0.0, -math.cos(lam)])  # up the steer axis
    point = np.array([p["w"] + p["c"], 0.0, 0.0])  # where the steer axis meets the road
    r = part.com - point
    return e @ part.inertia @ e + part.mass * (r @ r - (r @ e) ** 2)


def beta_axis_inertia(front_frame: Part, front_wheel: Part, p: dict, height: float) -> float:
    """Moment of inertia of fork+handlebar+front wheel about the beta axis (symmetry plane,
    perpendicular to the steer axis, through the steer-axis point at `height`)."""
    lam = p["lam"]
    e = np.array([math.cos(lam), 0.0, -math.sin(lam)])
    point = np.array([steer_axis_x(p, height), 0.0, -height])
    total = 0.0
    for b in (front_frame, front_wheel):
        r = b.com - point
        total += e @ b.inertia @ e + b.mass * (r @ r - (r @ e) ** 2)
    return total


# --------------------------------------------------------------------------------------------------
def build() -> dict:
    p = load_pista()
    human = make_rider()
    pts = fit_points(p, human)
    post = posture(human, pts)
    parts = rider_parts(human, pts["hip"])
    rider = combine("rider", parts)
    assert abs(rider.mass - RIDER_MASS_KG) < 1e-6

    k_rw, k_fw = REAR_WHEEL_KG / p["mR"], FRONT_WHEEL_KG / p["mF"]
    k_rf, k_ff = REAR_FRAME_KG / p["mB"], FRONT_FRAME_KG / p["mH"]
    rear_frame_bike = benchmark_body("rear frame (bicycle)", REAR_FRAME_KG, p["xB"], p["zB"],
                                     k_rf * p["IBxx"], k_rf * p["IByy"], k_rf * p["IBzz"], k_rf * p["IBxz"])
    rear = combine("rear frame + rider", [rear_frame_bike, rider])
    front_frame = benchmark_body("front frame", FRONT_FRAME_KG, p["xH"], p["zH"],
                                 k_ff * p["IHxx"], k_ff * p["IHyy"], k_ff * p["IHzz"], k_ff * p["IHxz"])
    front_wheel_inertia = (k_fw * p["IFxx"], k_fw * p["IFyy"])
    rear_wheel_inertia = (k_rw * p["IRxx"], k_rw * p["IRyy"])
    front_wheel = benchmark_body("front wheel", FRONT_WHEEL_KG, p["w"], -p["rF"], front_wheel_inertia[0],
                                 front_wheel_inertia[1], front_wheel_inertia[0], 0.0)

    # beta axis at the fork crown (lower head-tube bearing), from the measured fork offset
    lam, rF = p["lam"], p["rF"]
    offset = rF * math.sin(lam) - p["c"] * math.cos(lam)
    crown_height = rF - offset * math.sin(lam) + math.sqrt(AXLE_TO_CROWN**2 - offset**2) * math.cos(lam)
    j_beta = beta_axis_inertia(front_frame, front_wheel, p, crown_height)
    c_beta = 2 * BETA_DAMPING_RATIO * math.sqrt(K_BETA * j_beta)

    arms = {name: [q for q in parts if q.name.startswith(prefix)] for name, prefix in
            (("upper arms", ("A1", "B1")), ("forearms+hands", ("A2", "B2")))}
    hands = [hand_part(human, seg, pts["hip"]) for seg in (human.A2, human.B2)]
    return dict(p=p, human=human, pts=pts, post=post, parts=parts, rider=rider, rear=rear,
                rear_frame_bike=rear_frame_bike, front_frame=front_frame, front_wheel=front_wheel,
                front_wheel_inertia=front_wheel_inertia, rear_wheel_inertia=rear_wheel_inertia,
                offset=offset, crown_height=crown_height, j_beta=j_beta, c_beta=c_beta,
                arms={k: combine(k, v) for k, v in arms.items()}, hands=combine("hands", hands),
                all_arms=combine("arms", arms["upper arms"] + arms["forearms+hands"]))


def hand_part(human, seg, hip) -> Part:
    return solids_part(seg.label + " hand", seg, seg.solids[2:], hip)  # wrist-thumb-knuckles-nails


# --------------------------------------------------------------------------------------------------
def fmt(x: float, sig: int = 5) -> str:
    if x == 0:
        return "0.0"
    s = f"{x:.{sig}g}"
    if "e" in s:
        s = f"{x:.{sig + 3}f}".rstrip("0")
    return s if "." in s else s + ".0"


def entry(value: float, unit: str, source: str, sig: int = 5) -> str:
    src = source.replace('"', "'")
    return f'{{ value = {fmt(value, sig)}, unit = "{unit}", source = "{src}" }}'


def toml_text(r: dict) -> str:
    """The bike file's text: one `add` per TOML entry, in the order of the file, with its unit and
    source. Long by design (~100 lines, one per entry): it reads like the file it writes."""
    p, rear, ff = r["p"], r["rear"], r["front_frame"]
    post = r["post"]
    lines = []
    add = lines.append
    scaled = "inertia scaled with mass from " + PISTA_SRC
    rider_src = (f"rear frame of a carbon racing bike ({REAR_FRAME_KG} kg, Pista-measured distribution) + rider "
                 f"{RIDER_NAME} {RIDER_MASS_KG} kg (yeadon, Yeadon 1990) in racing posture; parallel-axis sum, "
                 "tools/build_racing_bike.py")
    add("# Racing bicycle, rider hands on the handlebar (brake hoods), upper body leaning forward:")
    add("# the configuration of Tomiati, Colombo, Magnani (2018), section 2, whose parameters (Klinger et al.")
    add("# 2014, Veh Syst Dyn 52 suppl:51-68) are not available. PLAUSIBLE, NOT CALIBRATED: built from measured")
    add("# public data (Moore 2012 Bianchi Pista; Moore's rider Jason, Yeadon measurements) with carbon racing")
    add("# masses. GENERATED by tools/build_racing_bike.py (do not edit by hand); provenance and assumptions in")
    add("# docs/racing-hands-on.md. Axes: Meijaard 2007 benchmark (x forward, y right, z down, origin at the")
    add("# rear contact); inertias about each body's own centre of mass. The whole rider (arms included) is in")
    add("# rear_frame; the share of the arms that moves with the handlebar is listed in the doc.")
    add("")
    add("[bike]")
    add('name = "racing-hands-on-measured"')
    add('description = "Carbon road racing bicycle (Pista-measured geometry), 83.5 kg rider, hands on the hoods, '
        f'trunk {post["trunk_from_vertical_deg"]:.0f} deg from vertical; plausible, to be calibrated"')
    add("")
    add("[geometry]")
    add(f"wheelbase = {entry(p['w'], 'm', PISTA_SRC + ' (w)', 4)}")
    add(f"trail = {entry(p['c'], 'm', PISTA_SRC + ' (c)', 4)}")
    add(f"steer_axis_tilt = {entry(math.degrees(p['lam']), 'deg', PISTA_SRC + ' (lam = 0.27576 rad; head angle 74.2 deg)', 5)}")
    add(f"gravity = {entry(9.81, 'm/s^2', 'standard value, as Meijaard 2007 and PistaBenchmark.txt', 3)}")
    add("")
    add("[rear_wheel]")
    add(f"radius = {entry(p['rR'], 'm', PISTA_SRC + ' (rR, 700c)', 4)}")
    add(f"mass = {entry(REAR_WHEEL_KG, 'kg', 'carbon clincher racing wheel incl. 700x23c tyre, tube, QR; cassette in rear_frame (typical catalogue masses, see doc)', 4)}")
    add(f"inertia_xx = {entry(r['rear_wheel_inertia'][0], 'kg m^2', f'IRxx {scaled}', 4)}")
    add(f"inertia_yy = {entry(r['rear_wheel_inertia'][1], 'kg m^2', f'IRyy {scaled}', 4)}")
    add("")
    add("[rear_frame]")
    add(f"mass = {entry(rear.mass, 'kg', rider_src, 5)}")
    add(f"com_x = {entry(rear.com[0], 'm', rider_src, 4)}")
    add(f"com_z = {entry(rear.com[2], 'm', rider_src, 4)}")
    for key, (i, j) in (("inertia_xx", (0, 0)), ("inertia_yy", (1, 1)), ("inertia_zz", (2, 2)),
                        ("inertia_xz", (0, 2))):
        add(f"{key} = {entry(rear.inertia[i, j], 'kg m^2', rider_src + ' (products xy, yz of the asymmetric crank position dropped)' if key == 'inertia_xz' else rider_src, 4)}")
    add("")
    add("[front_frame]")
    ff_src = f"carbon fork + stem + bar + levers {FRONT_FRAME_KG} kg; COM from {PISTA_SRC} (xH, zH)"
    add(f"mass = {entry(ff.mass, 'kg', 'carbon fork, stem, handlebar, brake/shift levers, front brake (typical catalogue masses, see doc)', 4)}")
    add(f"com_x = {entry(ff.com[0], 'm', ff_src, 4)}")
    add(f"com_z = {entry(ff.com[2], 'm', ff_src, 4)}")
    for key, (i, j), name in (("inertia_xx", (0, 0), "IHxx"), ("inertia_yy", (1, 1), "IHyy"),
                              ("inertia_zz", (2, 2), "IHzz"), ("inertia_xz", (0, 2), "IHxz")):
        add(f"{key} = {entry(ff.inertia[i, j], 'kg m^2', f'{name} {scaled}', 4)}")
    add("")
    add("[front_wheel]")
    add(f"radius = {entry(p['rF'], 'm', PISTA_SRC + ' (rF, 700c)', 4)}")
    add(f"mass = {entry(FRONT_WHEEL_KG, 'kg', 'carbon clincher racing wheel incl. 700x23c tyre, tube, QR (typical catalogue masses, see doc)', 4)}")
    add(f"inertia_xx = {entry(r['front_wheel_inertia'][0], 'kg m^2', f'IFxx {scaled}', 4)}")
    add(f"inertia_yy = {entry(r['front_wheel_inertia'][1], 'kg m^2', f'IFyy {scaled}', 4)}")
    add("")
    add("[frame_twist]")
    add("# The beta axis: in the symmetry plane, perpendicular to the steer axis, through the point of the")
    add("# steer axis at this height above the road. Fixed in the rear frame; the steer axis twists with it.")
    add(f"# Here: the fork crown / lower head-tube bearing (Pista fork offset {r['offset']:.4f} m, axle-to-crown "
        f"{AXLE_TO_CROWN} m).")
    offset, j_beta = r["offset"], r["j_beta"]
    axis_src = (f"fork crown = lower head-tube bearing: Pista rF, lam, c (fork offset {offset:.4f} m) + "
                f"axle-to-crown {AXLE_TO_CROWN} m of a 700c road fork; see doc")
    damp_src = (f"assumption: damping ratio {BETA_DAMPING_RATIO} of the beta mode, c = 2 zeta sqrt(k_beta J_beta), "
                f"J_beta = {j_beta:.4f} kg m^2 (fork+bar+front wheel about the beta axis); to be calibrated")
    add(f"axis_height = {entry(r['crown_height'], 'm', axis_src, 3)}")
    add(f"stiffness = {entry(K_BETA, 'N m/rad', 'Tomiati 2018, section 3.1: value estimated in Klinger 2014 [6]', 5)}")
    add(f"damping = {entry(r['c_beta'], 'N m s/rad', damp_src, 3)}")
    add("")
    add("[steering]")
    add(f"damper = {entry(0.0, 'N m s/rad', 'Tomiati 2018, section 4: the additional steering damper is zero by default')}")
    add("")
    add("[rider_arms]")
    add("# Hands on the hoods: the hands (and part of the forearms) move with the handlebar, modelled as two")
    add("# point masses at the hood grip points; the arms couple trunk and grips, modelled as an equivalent")
    add("# spring-damper about the steer axis. Mass and damping are calibrated (shimmy calibrate).")
    grip = r["pts"]["grip_right"]
    hands = r["hands"]
    add(f"mass = {entry(hands.mass, 'kg', 'hands of rider Jason (Yeadon segments, Moore 2012); calibration range up to hands + forearms (3.74 kg)', 4)}")
    add(f"grip_x = {entry(grip[0], 'm', 'hood grip point: Pista steer axis + stack/stem/bar reach, see doc', 4)}")
    add(f"grip_z = {entry(grip[2], 'm', 'hood grip point: Pista steer axis + stack/stem/bar reach, see doc', 4)}")
    add(f"grip_half_width = {entry(HOOD_HALF_WIDTH, 'm', 'hoods 0.40 m apart (42 cm road handlebar)', 3)}")
    add(f"steer_stiffness = {entry(0.0, 'N m/rad', 'assumption: relaxed arms add no steer stiffness; calibration may change it', 3)}")
    add(f"steer_damping = {entry(2.0, 'N m s/rad', 'assumption: passive hands-on arm damping about the steer axis, order 1-10 N m s/rad; to be calibrated', 3)}")
    add("")
    add("[tyres]")
    add('model = "paper"')
    add(f"scale = {entry(1.0, '-', 'Tomiati 2018, section 3.3 (1 = nominal tyre)')}")
    sig_src = ("not given by Tomiati 2018; ~0.1 m = order of the earlier bicycle-tyre measurement cited by VTI Rapport 952 "
               "(which estimates 0.2-0.3 m for its tyre); racing tyres: Dell'Orto et al. 2023 Meccanica 58:1523 "
               "(pressure dependent); to be calibrated")
    add(f"relaxation_length_alpha = {entry(RELAXATION_LENGTH, 'm', sig_src)}")
    add(f"relaxation_length_gamma = {entry(RELAXATION_LENGTH, 'm', sig_src + '; taken equal to the side-slip one')}")
    for key, value, unit, table in TYRE_TABLE:
        add(f'{key} = {{ value = {value:.4f}, unit = "{unit}", source = "Tomiati 2018, Table {table}" }}')
    return "\n".join(lines) + "\n"


def summary(r: dict) -> str:
    post, pts = r["post"], r["pts"]
    out = [f"rider {RIDER_NAME}: {r['rider'].mass:.2f} kg, COM {r['rider'].com.round(4)} m",
           f"trunk (hip-shoulder line) {post['trunk_from_vertical_deg']:.1f} deg from vertical; elbows {ELBOW_FLEXION} deg; "
           f"knees L/R {post['knee_flexion_deg']['left']:.1f}/{post['knee_flexion_deg']['right']:.1f} deg",
           f"hip joint centre {pts['hip'].round(4)} (seat-tube length to hip {pts['seat_tube_length_to_hip']:.3f} m), "
           f"BB {pts['bb'].round(4)}, hood grip {pts['grip_right'].round(4)}, shoulder {post['shoulder'].round(4)}",
           "yeadon CFG (deg): " + ", ".join(f"{k}={math.degrees(v):.1f}" for k, v in post["cfg"].items() if abs(v) > 1e-12),
           f"rear frame + rider: m {r['rear'].mass:.3f} kg, COM {r['rear'].com.round(4)}, "
           f"dropped products Ixy {r['rear'].inertia[0, 1]:.4f} Iyz {r['rear'].inertia[1, 2]:.4f} kg m^2",
           f"beta axis height {r['crown_height']:.4f} m, J_beta {r['j_beta']:.4f} kg m^2, c_beta {r['c_beta']:.3f} N m s/rad, "
           f"natural frequency {math.sqrt(K_BETA / r['j_beta']) / 2 / math.pi:.1f} Hz"]
    for name, a in list(r["arms"].items()) + [("hands", r["hands"]), ("whole arms", r["all_arms"]),
                                             ("front frame", r["front_frame"]), ("front wheel", r["front_wheel"])]:
        out.append(f"{name}: {a.mass:.3f} kg, COM {a.com.round(4)}, about the steer axis "
                   f"{steer_axis_inertia(a, r['p']):.4f} kg m^2")
    return "\n".join(out)


def doc_tables(r: dict) -> str:
    rows = ["| part | mass [kg] | COM x [m] | COM y [m] | COM z [m] | Ixx | Iyy | Izz | Ixz | Ixy | Iyz |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    items = (r["parts"] + [r["rider"], r["arms"]["upper arms"], r["arms"]["forearms+hands"], r["hands"],
                           r["all_arms"]])
    for q in items:
        i = q.inertia
        rows.append(f"| {q.name} | {q.mass:.3f} | {q.com[0]:.4f} | {q.com[1]:.4f} | {q.com[2]:.4f} | "
                    f"{i[0, 0]:.4f} | {i[1, 1]:.4f} | {i[2, 2]:.4f} | {i[0, 2]:.4f} | {i[0, 1]:.4f} | {i[1, 2]:.4f} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stdout", action="store_true", help="print the TOML instead of writing it")
    ap.add_argument("--doc", action="store_true", help="print the per-segment rider table for the doc")
    args = ap.parse_args(argv)
    r = build()
    text = toml_text(r)
    if args.stdout:
        print(text, end="")
    else:
        OUT.write_text(text)
        print(f"wrote {OUT}")
    print(summary(r), file=sys.stderr)
    if args.doc:
        print(doc_tables(r), file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
