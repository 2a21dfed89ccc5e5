"""The Exudyn multibody bicycle: rigid bodies, revolute joints, rolling discs, tyre loads.

Bodies (inertia at the mass centre): rear wheel, rear frame + rider B, the light twist body T (only
with a finite k_beta), front frame H, front wheel. The frames are on Euler-parameter nodes; each wheel
is on a Tait-Bryan (Rxyz) node whose last rotation is the spin about the axle, so that no Jacobian entry
depends on the spin angle (with Euler parameters modified Newton had to renew its Jacobian every
~7 steps and took 6.7 iterations per step; now one Jacobian per run and 3.5 iterations per step). The chain is the one of
`bikes.derivation` (see `bikes.multibody.kinematics`):

    rear wheel -(hub)- B -(beta joint, torsional spring-damper k_beta, c_beta)- T
        -(steer joint, steering damper c_delta)- H -(hub)- front wheel

Contact, both wheels on the road z = 0 (`CreateRollingDisc`):

* ``contact="ideal"``: constrainedAxes [1, 1, 1], no slip at all (the Whipple/Meijaard bicycle);
* ``contact="tyre"``: constrainedAxes [0, 1, 1], the lateral direction is free and carries the tyre
  lateral force Fy = Fz fy(alpha, gamma) at the contact point and the aligning torque Mz = Fz mz about
  the road normal. alpha and gamma are first-order relaxation states, the velocities of a generic
  ODE2 node (`bikes.multibody._tyre_loads`: all tyre loads of both wheels are the generalised forces of
  one ObjectGenericODE2, one compiled call per residual):  alpha' = (V/sigma_alpha)(alpha_hat - alpha), same for
  gamma, V the wheel centre's forward speed; alpha_hat = -atan(V_lat/V_long) from the material
  velocity of the contact point, gamma_hat = asin(z component of the axle). The normal load Fz:

  - ``normal_load="compliant"`` (the default): constrainedAxes [0, 1, 0], the disc is free normal to
    the road too and each tyre is a radial spring-damper (`TYRE_VERTICAL_STIFFNESS_N_M`,
    `TYRE_VERTICAL_DAMPING_NS_M`) acting at the contact point, preloaded with the static load so that
    the nominal geometry is the equilibrium. Fz is a function of the state: no Lagrange multiplier in
    the tyre law, no filtering.
  - ``normal_load="constraint"``: rigid contact; Fz is the rolling disc's normal constraint force,
    updated once per step in a PreStepUserFunction (the mean of the two previous steps' multipliers,
    which the trapezoidal rule leaves alternating, through a first-order lag of `normal_load_lag_s`).
    Measured: this feedback of a multiplier into the tyre forces makes a 25-31 Hz front-load
    oscillation that lifts the front wheel at 13.5 and 14.1 m/s and doubles the 15 m/s wobble cycle
    (docs/cross-check.md); kept for that comparison.
  - ``normal_load="static"``: `Bike.static_normal_loads_N()` throughout, as the reduced model does.

Initial state: roll, steer and beta angles and rates are free (`INITIAL_NAMES`); the pitch follows
from the front contact and all other speeds from rolling without slip (also in tyre mode, unless a
yaw rate or lateral velocity is given), so the tyres see no spurious slip at t = 0; the relaxation
states start at the kinematic slip and camber unless given. (The reduced model starts with zero yaw
rate and lateral velocity instead: pass ``yaw_rate_rad_s=0, lateral_velocity_m_s=0`` and zero tyre
states to start both models alike.)

A fall (|roll| > `roll_limit_rad`, a negative normal load, or a solver failing at a large roll) ends
a run with status "fell" and its time; another solver failure gives "failed" with Exudyn's message.

Forward speed: a velocity-level coordinate constraint holds the rear wheel's spin relative to the
rear frame at v(t)/r_R (offsetUserFunction_t for a varying profile; a constant needs no user
function). Exudyn axes: x forward, y left, z up (gravity -z); outputs are converted to the benchmark
axes of `bikes.result.OUTPUT_DOC` (x forward, y right, z down).

Solver: implicit trapezoidal rule with index-2 constraints (`TrapezoidalIndex2`, no numerical
damping), modified Newton, fixed step `step_s`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from bikes.linear import Sensor
from bikes.multibody import kinematics as kin
from bikes.parameters import Bike
from bikes.result import COMPLETED, FAILED, FELL, OUTPUT_DOC, SimulationResult
from bikes.speed import ConstantSpeed, as_profile

CONTACTS = ("ideal", "tyre")
NORMAL_LOADS = ("constraint", "static", "compliant")
# Radial tyre stiffness for normal_load="compliant". Estimate from the "15 % tyre drop" inflation
# rule for road tyres (F. Berto, Bicycle Quarterly 2006): a 25 mm tyre deflecting 15 % (3.75 mm)
# under its static wheel load of ~380-510 N gives 100-140 kN/m; 120 kN/m for both tyres.
TYRE_VERTICAL_STIFFNESS_N_M = 1.2e5
# Radial damping: pneumatic bicycle tyres are lightly damped; 200 N s/m gives a damping ratio of
# about 0.05 on the front wheel's ~40 kg share of the bicycle.
TYRE_VERTICAL_DAMPING_NS_M = 200.0
STATE_NAMES = ("roll_rad", "steer_rad", "beta_rad", "roll_rate_rad_s", "steer_rate_rad_s", "beta_rate_rad_s",
               "yaw_rad", "yaw_rate_rad_s", "lateral_velocity_m_s", "pitch_rad",
               "slip_rear_rad", "slip_front_rad", "camber_rear_rad", "camber_front_rad")
# A run can start from any of its states (e.g. the end of a previous run): the pitch is checked
# against the front contact; with ideal contact yaw rate and lateral velocity are checked against
# the rolling constraints, with tyres they are free.
INITIAL_NAMES = STATE_NAMES
DEFAULT_PERTURBATION = {"roll_rate_rad_s": 0.05, "steer_rate_rad_s": 0.2}  # as the reduced model
ROLL_LIMIT_RAD = 1.0
# Fixed solver step. Not 2 ms: the near-zero small-amplitude weave growth rate at 14.1 m/s moves by -2.5 %
# (1 ms: -0.60 % from the reduced model), although the 15 m/s wobble cycle changes by < 0.1 %.
DEFAULT_STEP_S = 1e-3
# The light body between the beta and the steer joint (the reduced model has none). 1e-3 kg / 1e-6 kg m^2
# raised the small-amplitude wobble growth rate at 13.5 m/s by +1.6 % (1e-2 kg: +17 %); 1e-5 kg leaves
# -0.10 % and 1e-6 kg -0.12 % (0.5 ms steps, measured): converged, at no cost in speed.
TWIST_BODY_MASS_KG = 1e-5
TWIST_BODY_INERTIA_KG_M2 = 1e-8
WHEELS = ("rear_wheel", "front_wheel")
# body axes of a wheel node in the wheel's nominal axes (Exudyn x forward, y left, z up): x, -z, y,
# so that the body's z axis is the axle (rotation by -90 deg about x)
WHEEL_FRAME = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
WHEEL_ANGLES_RAD = (-0.5 * math.pi, 0.0, 0.0)  # its Tait-Bryan angles

_C = kin.C


def _exu():
    import exudyn as exu

    return exu


class _StateViews:
    """numpy views (no copy) of Exudyn's current and start-of-step coordinate vectors, taken once after
    Assemble: fetching them in every user-function call cost ~2 us of ~20 us per Newton iteration.
    Their memory stays put during a run (a fixed system is never resized); `moved` checks it afterwards."""

    def bind(self, mbs, exu):
        sd = mbs.systemData
        Current, Start = exu.ConfigurationType.Current, exu.ConfigurationType.StartOfStep
        self._fetch = lambda: (sd.GetODE2Coordinates(Current, False), sd.GetODE2Coordinates_t(Current, False),
                               sd.GetODE2Coordinates(Start, False))
        self.q, self.qt, self.q_start = self._fetch()

    def moved(self) -> bool:
        return any(a.ctypes.data != b.ctypes.data for a, b in zip(self._fetch(), (self.q, self.qt, self.q_start)))


@dataclass
class _Handles:
    """Item numbers of one built system."""

    nodes: dict
    bodies: dict
    joints: dict
    discs: dict
    sensors: dict
    ode1_node: object = None
    speed_constraint: object = None


class MultibodyBicycle:
    """The Exudyn model of a `Bike`; `simulate` builds a fresh system per run (a few ms)."""

    name = "exudyn multibody"

    def __init__(self, bike: Bike, contact: str = "ideal", sensor: Sensor | None = None,
                 normal_load: str = "compliant", camber_torque: bool = True, tyre=None,
                 tyre_vertical_stiffness_N_m: float = TYRE_VERTICAL_STIFFNESS_N_M,
                 tyre_vertical_damping_Ns_m: float = TYRE_VERTICAL_DAMPING_NS_M):
        if contact not in CONTACTS:
            raise ValueError(f"contact must be one of {CONTACTS}, got {contact!r}")
        if normal_load not in NORMAL_LOADS:
            raise ValueError(f"normal_load must be one of {NORMAL_LOADS}, got {normal_load!r}")
        for name, value in (("tyre_vertical_stiffness_N_m", tyre_vertical_stiffness_N_m),
                            ("tyre_vertical_damping_Ns_m", tyre_vertical_damping_Ns_m)):
            if not (math.isfinite(value) and value >= 0) or (name.endswith("N_m") and value <= 0):
                raise ValueError(f"{name} must be a finite number > 0 (stiffness) or >= 0 (damping), got {value!r}")
        self.k_z_N_m = float(tyre_vertical_stiffness_N_m)
        self.c_z_Ns_m = float(tyre_vertical_damping_Ns_m)
        self.bike = bike
        self.contact = contact
        self.normal_load = normal_load
        self.sensor = sensor or Sensor.default_for(bike)
        self.geo = kin.Geometry.of(bike)
        self.tyre = tyre if tyre is not None else bike.tyres.make(camber_torque=camber_torque)
        self.name = f"exudyn multibody ({contact} contact)"

    # ------------------------------------------------------------------------------------------
    @property
    def rigid(self) -> bool:
        return self.bike.rigid

    @property
    def frames(self):
        """(rear frame, front frame) bodies; with a hands-on rider the handlebar-carried arm mass is
        part of the front frame (`Bike.effective_bodies`), as in the reduced model."""
        effective = getattr(self.bike, "effective_bodies", None)
        return effective() if effective is not None else (self.bike.rear_frame, self.bike.front_frame)

    @property
    def steer_spring_damper(self) -> tuple[float, float]:
        """(stiffness, damping) about the steer axis: the steering damper c_delta plus the rider's arms
        (equivalent torsional spring-damper on delta, `Bike.rider_arms`)."""
        arms = getattr(self.bike, "rider_arms", None)
        k = float(arms.steer_stiffness_Nm_rad) if arms is not None else 0.0
        c = float(self.bike.steering.damper_Nms_rad) + (float(arms.steer_damping_Nms_rad) if arms is not None else 0.0)
        return k, c

    def sensor_description(self) -> str:
        sn = self.sensor
        return (f"IMU on the {sn.body} at x = {sn.x_m:.3f} m, height {-sn.z_m:.3f} m (benchmark axes); "
                "lateral specific force along the rear-frame y axis, gravity included")

    # ------------------------------------------------------------------------------------------
    def initial_configuration(self, speed_m_s: float, initial: dict) -> tuple[np.ndarray, np.ndarray]:
        """(q, q') of `kinematics` consistent with the road contact and rolling (benchmark axes)."""
        values = {name: 0.0 for name in INITIAL_NAMES}
        for name, value in initial.items():
            if name not in INITIAL_NAMES:
                raise ValueError(f"initial condition {name!r} is not known to the multibody model; "
                                 f"known: {list(INITIAL_NAMES)}")
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f"initial condition {name} = {value!r} must be finite")
            values[name] = value
        if self.rigid and (values["beta_rad"] or values["beta_rate_rad_s"]):
            raise ValueError(f"bike {self.bike.name!r} has a rigid frame (k_beta = inf): beta must start at 0")
        geo = self.geo
        q = np.zeros(kin.N_Q)
        q[kin.PHI], q[kin.DELTA], q[kin.BETA] = values["roll_rad"], values["steer_rad"], values["beta_rad"]
        q[kin.PSI] = values["yaw_rad"]
        q[kin.THETA] = kin.solve_pitch(geo, q[kin.PHI], q[kin.DELTA], q[kin.BETA])
        if "pitch_rad" in initial and abs(values["pitch_rad"] - q[kin.THETA]) > 1e-3:
            raise ValueError(f"initial pitch_rad = {values['pitch_rad']:.6g} rad does not put the front wheel on the "
                             f"road (the contact needs {q[kin.THETA]:.6g} rad); leave it out")
        # the rear contact starts at the origin
        kw = {}
        tyres = self.contact == "tyre"
        if tyres and "yaw_rate_rad_s" in initial:
            kw.update(yaw_rate=values["yaw_rate_rad_s"], lateral_front=None)
        if tyres and "lateral_velocity_m_s" in initial:
            kw.update(lateral_velocity=values["lateral_velocity_m_s"], lateral_rear=None)
        u = kin.consistent_speeds(geo, q, speed_m_s, values["roll_rate_rad_s"], values["steer_rate_rad_s"],
                                  values["beta_rate_rad_s"], **kw)
        if not tyres:  # dependent speeds: accept them only when they agree with rolling
            psi = q[kin.PSI]
            follows = {"yaw_rate_rad_s": u[kin.PSI],
                       "lateral_velocity_m_s": -math.sin(psi) * u[kin.X] + math.cos(psi) * u[kin.Y]}
            for name, value in follows.items():
                if name in initial and abs(values[name] - value) > 1e-6 + 1e-3 * abs(value):
                    raise ValueError(f"with ideal contact {name} follows from the rolling constraints "
                                     f"({value:.6g}), got {values[name]:.6g}; leave it out or use contact='tyre'")
        self._initial_values = values
        return q, u

    # ------------------------------------------------------------------------------------------
    def _build(self, profile, q0: np.ndarray, u0: np.ndarray, tyre_initial: tuple[float, float, float, float]):
        exu = _exu()
        import exudyn.itemInterface as eii
        from exudyn.rigidBodyUtilities import (AngularVelocity2EulerParameters_t, RigidBodyInertia,
                                               RotationMatrix2EulerParameters)

        bike, geo = self.bike, self.geo
        self._views = _StateViews()
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        g = bike.geometry.gravity_m_s2
        gravity = [0.0, 0.0, -g]

        ref = kin.poses(geo, np.zeros(kin.N_Q))
        now = kin.poses(geo, q0)
        vel = kin.body_velocities(geo, q0, u0)

        def inertia_frame(body) -> np.ndarray:
            ib = np.array([[body.inertia_xx_kg_m2, 0, body.inertia_xz_kg_m2], [0, body.inertia_yy_kg_m2, 0],
                           [body.inertia_xz_kg_m2, 0, body.inertia_zz_kg_m2]])
            return _C @ ib @ _C

        def inertia_wheel(wheel) -> np.ndarray:
            return np.diag([wheel.inertia_xx_kg_m2, wheel.inertia_yy_kg_m2, wheel.inertia_xx_kg_m2])

        rear_frame, front_frame = self.frames
        specs = {
            "rear_wheel": (bike.rear_wheel.mass_kg, inertia_wheel(bike.rear_wheel)),
            "rear_frame": (rear_frame.mass_kg, inertia_frame(rear_frame)),
            "front_frame": (front_frame.mass_kg, inertia_frame(front_frame)),
            "front_wheel": (bike.front_wheel.mass_kg, inertia_wheel(bike.front_wheel)),
        }
        if not self.rigid:
            specs["twist"] = (TWIST_BODY_MASS_KG, np.eye(3) * TWIST_BODY_INERTIA_KG_M2)
        nodes, bodies = {}, {}
        for name, (mass, inertia) in specs.items():
            p_ref = _C @ ref[name][0]
            p_now = _C @ now[name][0]
            R_now = _C @ now[name][1] @ _C
            v_now = _C @ vel[name][0]
            w_now = _C @ vel[name][1]
            if name in WHEELS:
                d = self._wheel_body(mbs, name, mass, inertia, p_ref, p_now, R_now, v_now, w_now, gravity)
            else:
                d = mbs.CreateRigidBody(
                    name=name, referencePosition=p_ref.tolist(), referenceRotationMatrix=np.eye(3),
                    inertia=RigidBodyInertia(mass=mass, inertiaTensor=inertia, com=[0.0, 0.0, 0.0],
                                             inertiaTensorAtCOM=True),
                    gravity=gravity, show=False, returnDict=True)
                node = d["nodeNumber"]
                ep0 = np.array([1.0, 0.0, 0.0, 0.0])
                ep = np.asarray(RotationMatrix2EulerParameters(R_now), float)
                if ep[0] < 0:
                    ep = -ep
                ep_t = np.asarray(AngularVelocity2EulerParameters_t(w_now, ep), float)  # at the actual orientation
                mbs.SetNodeParameter(node, "initialCoordinates", list(p_now - p_ref) + list(ep - ep0))
                mbs.SetNodeParameter(node, "initialVelocities", list(v_now) + list(ep_t))
            nodes[name] = d["nodeNumber"]
            bodies[name] = d["bodyNumber"]
        ground = mbs.CreateGround(show=False)

        # ---- joints ------------------------------------------------------------------------
        joints = {}
        y_axis = [0.0, 1.0, 0.0]
        joints["rear_hub"] = mbs.CreateRevoluteJoint(itemNumbers=[bodies["rear_wheel"], bodies["rear_frame"]],
                                                     position=(_C @ ref["rear_wheel"][0]).tolist(), axis=y_axis,
                                                     show=False)
        p_beta = (_C @ ref["twist"][0]).tolist()
        steer_axis = (_C @ geo.steer_axis).tolist()
        beta_axis = (_C @ geo.beta_axis).tolist()
        if self.rigid:
            carrier = bodies["rear_frame"]
        else:
            carrier = bodies["twist"]
            joints["beta"] = mbs.CreateRevoluteJoint(itemNumbers=[bodies["rear_frame"], carrier], position=p_beta,
                                                     axis=beta_axis, show=False)
            mbs.CreateTorsionalSpringDamper(itemNumbers=[bodies["rear_frame"], carrier], position=p_beta,
                                            axis=beta_axis, stiffness=float(bike.frame_twist.stiffness_Nm_rad),
                                            damping=float(bike.frame_twist.damping_Nms_rad),
                                            unlimitedRotations=False, show=False)
        joints["steer"] = mbs.CreateRevoluteJoint(itemNumbers=[carrier, bodies["front_frame"]], position=p_beta,
                                                  axis=steer_axis, show=False)
        k_steer, c_steer = self.steer_spring_damper
        if k_steer > 0 or c_steer > 0:
            mbs.CreateTorsionalSpringDamper(itemNumbers=[carrier, bodies["front_frame"]], position=p_beta,
                                            axis=steer_axis, stiffness=k_steer, damping=c_steer,
                                            unlimitedRotations=False, show=False)
        joints["front_hub"] = mbs.CreateRevoluteJoint(itemNumbers=[bodies["front_wheel"], bodies["front_frame"]],
                                                      position=(_C @ ref["front_wheel"][0]).tolist(), axis=y_axis,
                                                      show=False)

        # ---- road contact ------------------------------------------------------------------
        if self.contact == "ideal":
            axes = [1, 1, 1]
        else:  # a compliant tyre carries the normal load itself: only the rolling constraint stays
            axes = [0, 1, 0] if self.normal_load == "compliant" else [0, 1, 1]
        discs = {}
        for wheel, radius in (("rear_wheel", geo.rR), ("front_wheel", geo.rF)):
            discs[wheel] = mbs.CreateRollingDisc(bodyNumbers=[ground, bodies[wheel]], axisPosition=[0.0, 0.0, 0.0],
                                                 axisVector=[0.0, 0.0, 1.0], discRadius=radius, planePosition=[0.0, 0.0, 0.0],
                                                 planeNormal=[0.0, 0.0, 1.0], constrainedAxes=axes, show=False)

        # ---- forward speed: rear wheel spin relative to the rear frame = v(t)/rR -----------------
        n_angle = mbs.AddNode(eii.NodeGenericData(initialCoordinates=[0.0], numberOfDataCoordinates=1))
        m_rel = mbs.AddMarker(eii.MarkerBodiesRelativeRotationCoordinate(
            bodyNumbers=[bodies["rear_frame"], bodies["rear_wheel"]], nodeNumber=n_angle, axis0=y_axis))
        n_fixed = mbs.AddNode(eii.NodePointGround(visualization=eii.VNodePointGround(show=False)))
        m_fixed = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n_fixed, coordinate=0))
        rR = geo.rR
        speed_kw = {}
        v0 = profile.speed_m_s(0.0)
        if not isinstance(profile, ConstantSpeed):
            speed_of = profile.speed_m_s
            speed_kw["offsetUserFunction_t"] = lambda mbs_, t, item, offset: speed_of(t) / rR
        speed_constraint = mbs.AddObject(eii.ObjectConnectorCoordinate(
            markerNumbers=[m_fixed, m_rel], offset=v0 / rR, velocityLevel=True,
            visualization=eii.VObjectConnectorCoordinate(show=False), **speed_kw))

        # ---- sensors -----------------------------------------------------------------------
        OV = exu.OutputVariableType
        sensors = {}

        def node_sensor(key, node, var):
            sensors[key] = mbs.AddSensor(eii.SensorNode(nodeNumber=node, outputVariableType=var, storeInternal=True,
                                                        writeToFile=False))

        def object_sensor(key, obj, var):
            sensors[key] = mbs.AddSensor(eii.SensorObject(objectNumber=obj, outputVariableType=var,
                                                          storeInternal=True, writeToFile=False))

        for name in ("rear_frame", "rear_wheel", "front_wheel"):
            node_sensor(f"{name}.R", nodes[name], OV.RotationMatrix)
            node_sensor(f"{name}.w", nodes[name], OV.AngularVelocity)
        for name in ("rear_wheel", "front_wheel"):
            node_sensor(f"{name}.v", nodes[name], OV.Velocity)
        for name, joint in joints.items():
            if name in ("steer", "beta"):
                object_sensor(f"{name}.angle", joint, OV.Rotation)
                object_sensor(f"{name}.rate", joint, OV.AngularVelocityLocal)
        imu_bench = np.array([self.sensor.x_m, 0.0, self.sensor.z_m]) - ref["rear_frame"][0]
        sensors["imu"] = mbs.AddSensor(eii.SensorBody(bodyNumber=bodies["rear_frame"],
                                                      localPosition=(_C @ imu_bench).tolist(),
                                                      outputVariableType=OV.Acceleration, storeInternal=True,
                                                      writeToFile=False))
        handles = _Handles(nodes=nodes, bodies=bodies, joints=joints, discs=discs, sensors=sensors,
                           speed_constraint=speed_constraint)

        if self.contact == "tyre":
            handles.ode1_node = self._add_tyres(mbs, eii, exu, nodes, bodies, discs, tyre_initial, sensors)
        return SC, mbs, handles

    @staticmethod
    def _wheel_body(mbs, name, mass, inertia, p_ref, p_now, R_now, v_now, w_now, gravity):
        """A wheel on a Tait-Bryan (Rxyz) node whose LAST rotation, about the body's z axis, is the spin
        (the axle): the spin angle enters no Jacobian entry, which Euler parameters of a spinning wheel
        age by the spin angle per step."""
        import exudyn as exu
        from exudyn.rigidBodyUtilities import RigidBodyInertia, RotationMatrix2RotXYZ, RotXYZ2G

        exudyn_axes = WHEEL_FRAME  # body x, y, z = wheel x, -z, y (the axle)
        inertia_local = exudyn_axes.T @ inertia @ exudyn_axes
        d = mbs.CreateRigidBody(
            name=name, referencePosition=p_ref.tolist(), referenceRotationMatrix=exudyn_axes,
            nodeType=exu.NodeType.RotationRxyz,
            inertia=RigidBodyInertia(mass=mass, inertiaTensor=inertia_local, com=[0.0, 0.0, 0.0],
                                     inertiaTensorAtCOM=True),
            gravity=gravity, show=False, returnDict=True)
        node = d["nodeNumber"]
        ref_angles = np.asarray(RotationMatrix2RotXYZ(exudyn_axes), float)
        angles = np.asarray(RotationMatrix2RotXYZ(R_now @ exudyn_axes), float)
        rates = np.linalg.solve(np.asarray(RotXYZ2G(angles), float), w_now)
        mbs.SetNodeParameter(node, "initialCoordinates", list(p_now - p_ref) + list(angles - ref_angles))
        mbs.SetNodeParameter(node, "initialVelocities", list(v_now) + list(rates))
        return d

    # ------------------------------------------------------------------------------------------
    def _add_tyres(self, mbs, eii, exu, nodes, bodies, discs, tyre_initial, sensors):
        """Tyre loads and relaxation states as one `ObjectGenericODE2` on the two wheel nodes and a
        relaxation node (`bikes.multibody._tyre_loads`): one Python call per residual, one per Jacobian."""
        from bikes._tyre_kernel import component_table
        from bikes.multibody import _tyre_loads as tl

        bike, geo = self.bike, self.geo
        static = bike.static_normal_loads_N()
        ref = kin.poses(geo, np.zeros(kin.N_Q))
        params = tl.parameters(
            (geo.rR, geo.rF), (float((_C @ ref["rear_wheel"][0])[2]), float((_C @ ref["front_wheel"][0])[2])), static,
            self.k_z_N_m, self.c_z_Ns_m, self.normal_load == "compliant",
            bike.tyres.relaxation_length_alpha_m, bike.tyres.relaxation_length_gamma_m, WHEEL_ANGLES_RAD[:2])
        table = component_table(self.tyre)
        # the relaxation node: its velocities are the tyre states alpha_r, gamma_r, alpha_f, gamma_f
        n_relax = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * 4, initialCoordinates=[0.0] * 4,
                                                  initialCoordinates_t=list(tyre_initial), numberOfODE2Coordinates=4))
        mass = np.zeros((tl.N_COORDINATES, tl.N_COORDINATES))
        mass[tl.I_RELAX:, tl.I_RELAX:] = np.eye(4)
        work = tl.workspace(params, table, static)
        f = work[tl.W_F:tl.W_F + tl.N_COORDINATES]
        jac = np.zeros((tl.N_COORDINATES, tl.N_COORDINATES))
        forces, jacobian = tl.system_forces, tl.system_jacobian
        # views of Exudyn's current state vectors (`_StateViews`): their memory stays put during a run
        views = self._views

        def force_uf(mbs_, t, item, q, qt):
            forces(views.q, views.qt, work)
            return f

        def jacobian_uf(mbs_, t, item, q, qt, f_q, f_qt):
            jacobian(views.q, views.qt, work, f_q, f_qt, jac)
            return jac

        self._tyre_work = work
        self._tyre_object = mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[nodes["rear_wheel"], nodes["front_wheel"], n_relax],
                                            massMatrix=mass, forceUserFunction=force_uf,
                                            jacobianUserFunction=jacobian_uf,
                                            visualization=eii.VObjectGenericODE2(show=False)))
        self._tyre_params = work[tl.W_P:tl.W_P + tl.N_PARAMETERS]
        self._tyre_aux = work[tl.W_AUX:tl.W_AUX + tl.N_AUX]
        sensors["tyre_states"] = mbs.AddSensor(eii.SensorNode(nodeNumber=n_relax,
                                                               outputVariableType=exu.OutputVariableType.Coordinates_t,
                                                               storeInternal=True, writeToFile=False))
        return n_relax

    # ------------------------------------------------------------------------------------------
    def simulate(self, speed, duration_s: float, initial: dict | None = None, step_s: float = DEFAULT_STEP_S,
                 output_step_s: float = 0.002, roll_limit_rad: float = ROLL_LIMIT_RAD,
                 max_wall_time_s: float | None = None, newton_tolerance: float = 1e-7,
                 newton_contractivity: float = 0.3, lift_off_is_fall: bool = True,
                 normal_load_lag_s: float = 0.005) -> SimulationResult:
        """Simulate `duration_s` s at `speed` (m/s or a speed profile) from `initial` ({name: value},
        names in `INITIAL_NAMES`; default a small roll- and steer-rate kick as the reduced model).

        step_s: fixed solver step (`DEFAULT_STEP_S`, 1 ms);
        output_step_s: sampling of the outputs; newton_tolerance: relative Newton tolerance (1e-7:
        with 1e-6 the unconverged residuals drove a wobble of ~0.01-0.03 deg on the 14.0-14.1 m/s weave
        cycle that grew over minutes, a torus the reduced model does not have; 1e-7, 1e-8 and 1e-10
        agree: the wobble decays at -0.121 1/s at 14.0 m/s as in the reduced model; the identification
        uses 1e-10);
        newton_contractivity: Jacobian update threshold of modified Newton (0.3: fewest Jacobians and
        iterations together, measured on the 15 m/s wobble cycle: 0.1 updates the Jacobian every 2nd step);
        lift_off_is_fall: a negative normal load ends the run as a fall;
        normal_load_lag_s: time constant of the first-order lag on the normal loads the tyres use
        (``normal_load="constraint"``): a lag-free feedback of the constraint force can go unstable
        numerically; 5 ms (32 Hz) keeps it stable at a 14 deg phase lag at an 8 Hz wobble.

        A fall (|roll| > `roll_limit_rad`, a negative normal load, or a solver failing at a large
        roll) ends the run with status "fell" and its time; any other solver failure gives "failed"
        with Exudyn's message; `max_wall_time_s` (default 60 s + 20x the simulated time) stops a run
        that takes too long (status "failed"). The outputs run up to the fall or failure."""
        exu = _exu()
        duration_s = float(duration_s)
        if not math.isfinite(duration_s) or duration_s <= 0:
            raise ValueError(f"duration_s must be a finite time > 0 s, got {duration_s!r}")
        if not (0 < step_s <= duration_s):
            raise ValueError(f"step_s must lie in (0, duration_s], got {step_s!r}")
        if not (step_s <= output_step_s <= duration_s):
            raise ValueError(f"output_step_s must lie in [step_s, duration_s], got {output_step_s!r}")
        if abs(output_step_s / step_s - round(output_step_s / step_s)) > 1e-9:
            # the sensors would sample at uneven times (e.g. 5 ms of 2 ms steps): a least-squares map
            # fitted to such samples gave a wobble growth rate of -0.06 instead of +0.19 1/s
            raise ValueError(f"output_step_s = {output_step_s!r} s must be a whole multiple of step_s = {step_s!r} s")
        for name, value in (("roll_limit_rad", roll_limit_rad), ("newton_tolerance", newton_tolerance),
                            ("newton_contractivity", newton_contractivity)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(normal_load_lag_s) and normal_load_lag_s >= 0):
            raise ValueError(f"normal_load_lag_s must be a finite time >= 0 s, got {normal_load_lag_s!r}")
        profile = as_profile(speed)
        v0 = float(profile.speed_m_s(0.0))
        if not (math.isfinite(v0) and v0 > 0):
            raise ValueError(f"the speed profile must start at a finite speed > 0 m/s, got {v0!r}")
        initial = dict(DEFAULT_PERTURBATION if initial is None else initial)
        q0, u0 = self.initial_configuration(v0, initial)
        values = self._initial_values
        tyre0 = self._initial_tyre_states(q0, u0, values, initial)

        try:
            SC, mbs, h = self._build(profile, q0, u0, tyre0)
        except Exception as exc:  # an Exudyn modelling error: report it as a failed run
            return self._empty_result(f"building the Exudyn model failed: {type(exc).__name__}: {exc}", initial)
        if max_wall_time_s is None:
            max_wall_time_s = 60.0 + 20.0 * duration_s
        # ---- pre-step: normal loads, fall and wall-clock checks -------------------------------
        watch = {"fell": None, "why": "", "timeout": False, "deadline": 0.0}
        i_frame = 0  # the rear frame's Euler parameters in the ODE2 coordinates, known after Assemble
        views = self._views
        OV = exu.OutputVariableType
        disc_r, disc_f = h.discs["rear_wheel"], h.discs["front_wheel"]
        tyre_params = self._tyre_params if self.contact == "tyre" else None
        tyre_out = self._tyre_aux if self.contact == "tyre" else None
        use_constraint_loads = self.normal_load == "constraint"
        compliant = self.contact == "tyre" and self.normal_load == "compliant"
        from bikes.multibody._tyre_loads import A_FZ as O_FZ, A_FZ_SPRING as O_FZ_SPRING, P_FZ
        sin_limit = math.sin(min(roll_limit_rad, 1.5))
        get_time = mbs.systemData.GetTime
        Start = exu.ConfigurationType.StartOfStep
        # contact forces of every step. The trapezoidal rule with index-2 constraints leaves the
        # Lagrange multipliers alternating from step to step about their true value (by hundreds of
        # newtons after a kink in the speed profile); the mean of two consecutive steps is smooth.
        forces = {"t": [], "r": [], "f": []}
        fz_used = {"t": [], "v": []}
        last = [None, None]

        def pre_step(mbs_, t):
            t_state = get_time(Start)  # the state is that at the start of the coming step
            d0, e1, e2, e3 = views.q_start[i_frame:i_frame + 4].tolist()
            # z component of the rear frame's y axis = sin(roll), from its Euler parameters (reference 1, 0, 0, 0)
            if abs(2.0 * (e2 * e3 + (1.0 + d0) * e1)) > sin_limit:
                watch["fell"] = t_state
                watch["why"] = f"|roll| exceeded {roll_limit_rad:.3g} rad"
                return False
            if compliant:  # the tyre springs carry the normal loads: no multipliers to read
                fzr, fzf = tyre_out[O_FZ_SPRING:O_FZ_SPRING + 2].tolist()
                forces["t"].append(t_state)
                forces["r"].append((0.0, 0.0, fzr))
                forces["f"].append((0.0, 0.0, fzf))
                if lift_off_is_fall and (fzr < 0.0 or fzf < 0.0):
                    watch["fell"] = t_state
                    watch["why"] = (f"negative normal load (rear {fzr:.1f} N, front {fzf:.1f} N): "
                                    "a wheel lifts off")
                    return False
                fz_used["t"].append(t_state)
                fz_used["v"].append(tuple(tyre_out[O_FZ:O_FZ + 2].tolist()))
            elif t_state > 0.0:  # multipliers exist from the first step on
                fr = mbs_.GetObjectOutput(disc_r, OV.ForceLocal)
                ff = mbs_.GetObjectOutput(disc_f, OV.ForceLocal)
                pr, pf = last
                last[0], last[1] = fr, ff
                if pr is not None:
                    ar = [0.5 * (a + b) for a, b in zip(fr, pr)]
                    af = [0.5 * (a + b) for a, b in zip(ff, pf)]
                    forces["t"].append(t_state)
                    forces["r"].append(ar)
                    forces["f"].append(af)
                    if lift_off_is_fall and (ar[2] < 0.0 or af[2] < 0.0):
                        watch["fell"] = t_state
                        watch["why"] = (f"negative normal load (rear {ar[2]:.1f} N, front {af[2]:.1f} N): "
                                        "a wheel lifts off")
                        return False
                    if tyre_params is not None and use_constraint_loads:
                        # first-order lag (time constant normal_load_lag_s), never below zero
                        dt = t - t_state
                        k = dt / (normal_load_lag_s + dt) if normal_load_lag_s > 0 else 1.0
                        for w, f in ((0, ar[2]), (1, af[2])):
                            old = tyre_params[P_FZ + w]
                            tyre_params[P_FZ + w] = max(0.0, old + k * (f - old))
                    fz_used["t"].append(t_state)
                    fz_used["v"].append(tuple(tyre_params[P_FZ:P_FZ + 2].tolist()) if tyre_params is not None
                                        else (ar[2], af[2]))
            if time.perf_counter() > watch["deadline"]:
                watch["timeout"] = True
                return False
            return True

        mbs.SetPreStepUserFunction(pre_step)
        try:
            mbs.Assemble()
        except Exception as exc:
            return self._empty_result(f"Exudyn Assemble failed: {type(exc).__name__}: {exc}", initial)
        i_frame = int(list(mbs.systemData.GetNodeLTGODE2(h.nodes["rear_frame"]))[3])
        views.bind(mbs, exu)
        if self.contact == "tyre":
            from bikes.multibody import _tyre_loads as tl

            ltg = list(mbs.systemData.GetObjectLTGODE2(self._tyre_object))
            self._tyre_work[tl.W_LTG:tl.W_LTG + tl.N_COORDINATES] = ltg
        settings = self._settings(exu, duration_s, step_s, output_step_s, newton_tolerance, newton_contractivity)
        solver = exu.MainSolverImplicitSecondOrder()
        status, message = COMPLETED, ""
        watch["deadline"] = time.perf_counter() + max_wall_time_s
        t_start = time.perf_counter()
        try:
            ok = solver.SolveSystem(mbs, settings)
        except Exception as exc:  # Exudyn raises on a failing Newton or a Python error in a user function
            ok = False
            message = f"{type(exc).__name__}: {exc}"
        wall = time.perf_counter() - t_start
        if views.moved():  # never seen; the user functions would have read stale memory
            ok, message = False, "Exudyn moved its state vectors during the run; the tyre loads are invalid"
        if not ok:
            from exudyn.solver import SolverErrorMessage

            try:
                text = SolverErrorMessage(solver, mbs, isStatic=False, showCausingObjects=False,
                                          showCausingNodes=False, showHints=False).strip()
            except Exception:  # pragma: no cover - diagnostics only
                text = ""
            message = "; ".join(s for s in (message, " ".join(text.split())) if s)
            status = FAILED
        t_fail = float(solver.it.currentTime) if not ok else None

        data = {key: mbs.GetSensorStoredData(s) for key, s in h.sensors.items()}
        data["contact_forces"] = forces
        data["tyre_loads"] = fz_used
        result = self._result(data, profile, settings, watch, status, message, t_fail, initial, wall, roll_limit_rad)
        return result

    def _empty_result(self, message: str, initial: dict) -> SimulationResult:
        """A failed run that produced no samples."""
        empty = np.zeros(0)
        outputs = {name: empty for name in OUTPUT_DOC}
        return SimulationResult(t_s=empty, outputs=outputs, status=FAILED, message=message, model=self.name,
                                states=np.zeros((len(STATE_NAMES), 0)), state_names=STATE_NAMES,
                                sensor=self.sensor_description(),
                                parameters={"bike": self.bike.name, "contact": self.contact, "initial": dict(initial)})

    # ------------------------------------------------------------------------------------------
    def _initial_tyre_states(self, q0, u0, values, initial):
        """Relaxation states at t = 0: the kinematic slip and camber unless given."""
        if self.contact != "tyre":
            return (0.0, 0.0, 0.0, 0.0)
        out = []
        for wheel, slip_key, camber_key in (("rear_wheel", "slip_rear_rad", "camber_rear_rad"),
                                            ("front_wheel", "slip_front_rad", "camber_front_rad")):
            v_c, heading, lateral = kin.contact_velocity(self.geo, q0, u0, wheel)
            centre_v = kin.body_velocities(self.geo, q0, u0)[wheel][0]
            alpha_hat = -math.atan((v_c @ lateral) / (centre_v @ heading))
            axle = kin.poses(self.geo, q0)[wheel][1][:, 1]
            gamma_hat = math.asin(axle[2])
            out += [values[slip_key] if slip_key in initial else alpha_hat,
                    values[camber_key] if camber_key in initial else gamma_hat]
        return tuple(out)

    @staticmethod
    def _settings(exu, duration_s, step_s, output_step_s, newton_tolerance, newton_contractivity):
        s = exu.SimulationSettings()
        ti = s.timeIntegration
        ti.endTime = duration_s
        ti.numberOfSteps = int(round(duration_s / step_s))
        ti.solverType = exu.DynamicSolverType.TrapezoidalIndex2
        ti.generalizedAlpha.useNewmark = True
        ti.generalizedAlpha.useIndex2Constraints = True
        ti.generalizedAlpha.computeInitialAccelerations = True
        ti.newton.useModifiedNewton = True
        ti.newton.relativeTolerance = newton_tolerance
        # update the Jacobian as soon as modified Newton contracts worse than this per iteration (the
        # spinning wheels age the Jacobian quickly); Exudyn's default 0.5 costs more iterations
        ti.newton.modifiedNewtonContractivity = newton_contractivity
        ti.newton.absoluteTolerance = 1e-12
        ti.adaptiveStep = True
        ti.minimumStepSize = step_s * 1e-3
        ti.verboseMode = 0
        s.solution.file.write = False
        s.solution.sensors.writePeriod = output_step_s
        s.solution.sensors.active = True
        return s

    # ------------------------------------------------------------------------------------------
    def _result(self, data, profile, settings, watch, status, message, t_fail, initial, wall, roll_limit_rad):
        forces = data.pop("contact_forces")
        tyre_loads = data.pop("tyre_loads")
        t = data["rear_frame.R"][:, 0]
        fall_time = None
        if watch["fell"] is not None:
            status, fall_time = FELL, float(watch["fell"])
            message = watch["why"]
        elif watch["timeout"]:
            status = FAILED
            message = f"stopped at t = {t[-1]:.3f} s: wall-clock limit reached"
        elif status == FAILED:
            # a solver giving up after a large roll is a fall
            R_last = data["rear_frame.R"][-1, 1:]
            phi_last = math.asin(max(-1.0, min(1.0, R_last[7])))
            if abs(phi_last) > 0.5 * roll_limit_rad:
                status, fall_time = FELL, float(t[-1])
                message = f"solver diverged at roll {phi_last:.2f} rad ({message})"
            else:
                message = f"solver failed near t = {t_fail if t_fail is not None else t[-1]:.4f} s: {message}"
        # drop duplicate times (a stopped run may store the last row twice)
        _, unique = np.unique(t, return_index=True)
        keep = np.zeros(t.size, bool)
        keep[unique] = True
        if fall_time is not None:
            keep &= t <= fall_time + 1e-12
        rows = {k: v[keep, 1:] for k, v in data.items()}
        t = t[keep]
        # contact forces (two-step means recorded by the pre-step function) at the sample times
        zr, zf = self.bike.static_normal_loads_N()
        for wheel, key, fz in (("rear_wheel", "r", zr), ("front_wheel", "f", zf)):
            if forces["t"]:
                f = np.asarray(forces[key], float)
                rows[f"{wheel}.force"] = np.stack([np.interp(t, forces["t"], f[:, c]) for c in range(3)], axis=1)
            else:  # stopped before the second step: the static loads
                rows[f"{wheel}.force"] = np.tile([0.0, 0.0, fz], (t.size, 1))
        if tyre_loads["t"]:
            v = np.asarray(tyre_loads["v"], float)
            rows["tyre_load"] = np.stack([np.interp(t, tyre_loads["t"], v[:, c]) for c in range(2)], axis=1)
        else:
            rows["tyre_load"] = np.tile([zr, zf], (t.size, 1))
        outputs, states = self._outputs(t, rows, profile)
        return SimulationResult(
            t_s=t, outputs=outputs, status=status, message=message, model=self.name, states=states,
            state_names=STATE_NAMES, fall_time_s=fall_time, sensor=self.sensor_description(),
            parameters={"bike": self.bike.name, "contact": self.contact, "normal_load": self.normal_load,
                        "k_beta_Nm_rad": self.bike.frame_twist.stiffness_Nm_rad,
                        "c_delta_Nms_rad": self.bike.steering.damper_Nms_rad,
                        "tyre_model": self.bike.tyres.model, "initial": dict(initial),
                        "step_s": settings.timeIntegration.endTime / settings.timeIntegration.numberOfSteps,
                        "wall_time_s": wall})

    def _outputs(self, t, rows, profile):
        g = self.bike.geometry.gravity_m_s2
        geo = self.geo
        n = t.size
        RB = rows["rear_frame.R"].reshape(n, 3, 3)
        wB = rows["rear_frame.w"]
        Yb = RB[:, :, 1]  # left axle of the rear frame, Exudyn axes
        sin_phi = np.clip(Yb[:, 2], -1, 1)
        phi = np.arcsin(sin_phi)
        psi = np.arctan2(Yb[:, 0], Yb[:, 1])
        dY = np.cross(wB, Yb)
        phi_d = dY[:, 2] / np.cos(phi)
        psi_d = (dY[:, 0] * Yb[:, 1] - Yb[:, 0] * dY[:, 1]) / (Yb[:, 0] ** 2 + Yb[:, 1] ** 2)
        # pitch: angle of the rear frame x axis below the lean frame's horizontal forward axis
        Xb = RB[:, :, 0]
        heading = np.stack([np.cos(psi), -np.sin(psi), np.zeros(n)], axis=1)  # Exudyn axes
        lean_z = np.stack([np.sin(psi) * sin_phi, np.cos(psi) * sin_phi, -np.cos(phi)], axis=1)  # L.z (down)
        theta = np.arctan2(-np.einsum("ij,ij->i", Xb, lean_z), np.einsum("ij,ij->i", Xb, heading))
        delta = rows["steer.angle"][:, 2]
        delta_d = rows["steer.rate"][:, 2]
        if "beta.angle" in rows:
            beta = rows["beta.angle"][:, 2]
            beta_d = rows["beta.rate"][:, 2]
        else:
            beta = np.zeros(n)
            beta_d = np.zeros(n)

        def wheel(name, radius):
            R = rows[f"{name}.R"].reshape(n, 3, 3)
            a = R[:, :, 2]  # the axle: body z of a wheel node
            w = rows[f"{name}.w"]
            v = rows[f"{name}.v"]
            h = np.stack([a[:, 1], -a[:, 0], np.zeros(n)], axis=1)
            h /= np.linalg.norm(h, axis=1)[:, None]
            w3 = np.cross(a, h)
            vc = v + np.cross(w, radius * w3)
            left = np.stack([-h[:, 1], h[:, 0], np.zeros(n)], axis=1)
            v_long = np.einsum("ij,ij->i", v, h)
            v_left = np.einsum("ij,ij->i", vc, left)
            alpha_hat = np.arctan2(v_left, v_long)
            gamma_hat = np.arcsin(np.clip(a[:, 2], -1, 1))
            spin = np.einsum("ij,ij->i", w - wB, a)  # about the left axle: + when rolling forward
            return alpha_hat, gamma_hat, vc, spin

        a_r, g_r, vc_r, spin_r = wheel("rear_wheel", geo.rR)
        a_f, g_f, _, _ = wheel("front_wheel", geo.rF)
        lateral_heading = np.stack([-np.sin(psi), -np.cos(psi), np.zeros(n)], axis=1)  # bench right, Exudyn axes
        v_lat = np.einsum("ij,ij->i", vc_r, lateral_heading)
        force_r = rows["rear_wheel.force"]
        force_f = rows["front_wheel.force"]
        Fz_r, Fz_f = force_r[:, 2], force_f[:, 2]
        if self.contact == "tyre":
            x = rows["tyre_states"]
            alpha_r, gamma_r, alpha_f, gamma_f = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
            if self.normal_load == "static":
                zr, zf = self.bike.static_normal_loads_N()
                load_r, load_f = np.full(n, zr), np.full(n, zf)
            else:  # the (lagged) constraint forces the tyres used
                load_r, load_f = rows["tyre_load"][:, 0], rows["tyre_load"][:, 1]
            tr = self.tyre.evaluate(alpha_r, gamma_r)
            tf = self.tyre.evaluate(alpha_f, gamma_f)
            Fy_r, Mz_r = load_r * tr.fy, load_r * tr.mz_m
            Fy_f, Mz_f = load_f * tf.fy, load_f * tf.mz_m
        else:
            alpha_r, gamma_r, alpha_f, gamma_f = a_r, g_r, a_f, g_f
            # the lateral constraint force on the disc acts along the disc's lateral (left) axis
            Fy_r, Fy_f = -force_r[:, 0], -force_f[:, 0]
            Mz_r = Mz_f = np.zeros(n)
        # IMU: specific force along the rear frame's (right) y axis, in g
        acc = rows["imu"]
        f_spec = acc - np.array([0.0, 0.0, -g])
        lat_acc = -np.einsum("ij,ij->i", f_spec, Yb) / g
        speed = spin_r * geo.rR
        outputs = {
            "speed_m_s": speed,
            "lateral_velocity_m_s": v_lat,
            "yaw_rate_rad_s": psi_d,
            "roll_rad": phi, "roll_rate_rad_s": phi_d,
            "steer_rad": delta, "steer_rate_rad_s": delta_d,
            "beta_rad": beta, "beta_rate_rad_s": beta_d,
            "slip_rear_rad": alpha_r, "slip_front_rad": alpha_f,
            "camber_rear_rad": gamma_r, "camber_front_rad": gamma_f,
            "Fy_rear_N": Fy_r, "Fy_front_N": Fy_f, "Mz_rear_Nm": Mz_r, "Mz_front_Nm": Mz_f,
            "Fz_rear_N": Fz_r, "Fz_front_N": Fz_f,
            "lateral_acceleration_g": lat_acc,
            "yaw_rad": psi, "pitch_rad": theta,
        }
        states = np.vstack([phi, delta, beta, phi_d, delta_d, beta_d, psi, psi_d, v_lat, theta,
                            alpha_r, alpha_f, gamma_r, gamma_f])
        return outputs, states


__all__ = ["MultibodyBicycle", "CONTACTS", "INITIAL_NAMES", "STATE_NAMES", "DEFAULT_PERTURBATION"]
