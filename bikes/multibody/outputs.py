"""From the Exudyn bicycle's sensor rows to the outputs (`bikes.result.OUTPUT_DOC`) and states.

`rows` maps a sensor key of `bikes.multibody.model` to an (n, k) array: rotation matrices
("<body>.R", row-major 3x3), angular velocities ("<body>.w"), wheel-centre velocities ("<wheel>.v"),
joint angles and rates ("steer.angle", ...; component 2 is the joint's rotation), the IMU
acceleration, the tyre relaxation states and the normal loads. Exudyn axes (x forward, y left, z up)
in, benchmark axes (x forward, y right, z down) out. The same functions turn one live row (n = 1)
into the state a kick is applied to (`bikes.multibody._prestep`).
"""
from __future__ import annotations

import numpy as np

from bikes.multibody.kinematics import Geometry


def frame_angles(rows: dict) -> dict[str, np.ndarray]:
    """Roll, yaw, pitch of the rear frame, steer and twist angles, and their rates (benchmark signs)."""
    n = rows["rear_frame.R"].shape[0]
    RB = rows["rear_frame.R"].reshape(n, 3, 3)
    wB = rows["rear_frame.w"]
    Yb = RB[:, :, 1]  # left axle of the rear frame
    sin_phi = np.clip(Yb[:, 2], -1, 1)
    phi = np.arcsin(sin_phi)
    psi = np.arctan2(Yb[:, 0], Yb[:, 1])
    dY = np.cross(wB, Yb)
    # pitch: angle of the rear frame x axis below the lean frame's horizontal forward axis
    Xb = RB[:, :, 0]
    heading = np.stack([np.cos(psi), -np.sin(psi), np.zeros(n)], axis=1)
    lean_z = np.stack([np.sin(psi) * sin_phi, np.cos(psi) * sin_phi, -np.cos(phi)], axis=1)  # L.z (down)
    out = {
        "roll_rad": phi, "yaw_rad": psi,
        "roll_rate_rad_s": dY[:, 2] / np.cos(phi),
        "yaw_rate_rad_s": (dY[:, 0] * Yb[:, 1] - Yb[:, 0] * dY[:, 1]) / (Yb[:, 0] ** 2 + Yb[:, 1] ** 2),
        "pitch_rad": np.arctan2(-np.einsum("ij,ij->i", Xb, lean_z), np.einsum("ij,ij->i", Xb, heading)),
        "steer_rad": rows["steer.angle"][:, 2], "steer_rate_rad_s": rows["steer.rate"][:, 2],
    }
    twisted = "beta.angle" in rows
    out["beta_rad"] = rows["beta.angle"][:, 2] if twisted else np.zeros(n)
    out["beta_rate_rad_s"] = rows["beta.rate"][:, 2] if twisted else np.zeros(n)
    return out


def wheel_kinematics(rows: dict, name: str, radius_m: float):
    """(kinematic side slip, camber, contact point material velocity (n, 3), spin rate relative to the
    rear frame) of a wheel; its node's body z axis is the axle (`build.WHEEL_FRAME`)."""
    n = rows[f"{name}.R"].shape[0]
    a = rows[f"{name}.R"].reshape(n, 3, 3)[:, :, 2]
    w = rows[f"{name}.w"]
    v = rows[f"{name}.v"]
    h = np.stack([a[:, 1], -a[:, 0], np.zeros(n)], axis=1)
    h /= np.linalg.norm(h, axis=1)[:, None]
    vc = v + np.cross(w, radius_m * np.cross(a, h))
    left = np.stack([-h[:, 1], h[:, 0], np.zeros(n)], axis=1)
    alpha_hat = np.arctan2(np.einsum("ij,ij->i", vc, left), np.einsum("ij,ij->i", v, h))
    gamma_hat = np.arcsin(np.clip(a[:, 2], -1, 1))
    spin = np.einsum("ij,ij->i", w - rows["rear_frame.w"], a)  # + when rolling forward
    return alpha_hat, gamma_hat, vc, spin


def rear_motion(rows: dict, geo: Geometry, psi: np.ndarray) -> dict[str, np.ndarray]:
    """Forward speed (rear wheel spin x radius) and the rear contact's lateral velocity (heading frame)."""
    _, _, vc, spin = wheel_kinematics(rows, "rear_wheel", geo.rR)
    lateral = np.stack([-np.sin(psi), -np.cos(psi), np.zeros(psi.size)], axis=1)  # right, Exudyn axes
    return {"speed_m_s": spin * geo.rR, "lateral_velocity_m_s": np.einsum("ij,ij->i", vc, lateral)}


def tyre_outputs(rows: dict, geo: Geometry, tyre, tyre_states: bool, loads) -> dict[str, np.ndarray]:
    """Slip, camber, tyre forces. With tyres (`tyre_states`): the relaxation states and Fz * the law at
    the normal loads `loads` (rear, front arrays); ideal contact: kinematic slip and the discs' lateral
    constraint forces (along the disc's left axis)."""
    force_r, force_f = rows["rear_wheel.force"], rows["front_wheel.force"]
    out = {"Fz_rear_N": force_r[:, 2], "Fz_front_N": force_f[:, 2]}
    if tyre_states:
        x = rows["tyre_states"]
        out.update(slip_rear_rad=x[:, 0], camber_rear_rad=x[:, 1], slip_front_rad=x[:, 2], camber_front_rad=x[:, 3])
        for wheel, load in (("rear", loads[0]), ("front", loads[1])):
            t = tyre.evaluate(out[f"slip_{wheel}_rad"], out[f"camber_{wheel}_rad"])
            out[f"Fy_{wheel}_N"], out[f"Mz_{wheel}_Nm"] = load * t.fy, load * t.mz_m
        return out
    for wheel, radius in (("rear", geo.rR), ("front", geo.rF)):
        out[f"slip_{wheel}_rad"], out[f"camber_{wheel}_rad"], _, _ = wheel_kinematics(rows, f"{wheel}_wheel", radius)
        out[f"Mz_{wheel}_Nm"] = np.zeros(force_r.shape[0])
    out["Fy_rear_N"], out["Fy_front_N"] = -force_r[:, 0], -force_f[:, 0]
    return out


def lateral_acceleration_g(rows: dict, gravity_m_s2: float, channel: str = "imu") -> np.ndarray:
    """Specific force along the (right) y axis of the sensor's body, in g: "imu" (rear frame) or
    "head_tube" (the twist body's axes in "head_tube.R"; the rear frame's on a rigid bike)."""
    axes = rows.get(f"{channel}.R", rows["rear_frame.R"])
    n = axes.shape[0]
    Yb = axes.reshape(n, 3, 3)[:, :, 1]
    f_spec = rows[channel] - np.array([0.0, 0.0, -gravity_m_s2])
    return -np.einsum("ij,ij->i", f_spec, Yb) / gravity_m_s2
