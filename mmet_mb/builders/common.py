"""Pieces every builder uses: the initial frame on the orbit, bodies with gravity, the motor."""

from __future__ import annotations

import math

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (
    LoadCoordinate, MarkerBodyPosition, MarkerNodeCoordinate, MarkerNodePosition, ObjectGround,
    ObjectConnectorCartesianSpringDamper, VObjectConnectorCartesianSpringDamper,
)
from exudyn.utilities import RigidBodyInertia

from .. import orbit as kepler
from ..gravity import add_gravity_connector, gravity_points
from ..parameters import Parameters, validate
from ..scene import InitialFrame, MotorRecord, NodeRecord, Scene


def initial_frame(p: Parameters) -> InitialFrame:
    """CoM on the orbit at the initial true anomaly; tether at ψ0, α0; spin ψ̇0 = ratio·n (docs/model.md)."""
    o = p.orbit
    r, v = kepler.state_from_elements(o.semi_major_axis_m, o.eccentricity, o.inclination_rad, o.raan_rad,
                                      o.arg_perigee_rad, o.true_anomaly_rad, o.mu)
    radial, along, normal = kepler.local_orbit_frame(r, v)
    psi0, alpha0 = p.initial.psi_rad, p.initial.alpha_rad
    x = math.cos(alpha0) * (math.cos(psi0) * radial + math.sin(psi0) * along) + math.sin(alpha0) * normal
    z = normal - (normal @ x) * x
    z /= np.linalg.norm(z)
    y = np.cross(z, x)
    theta_dot = np.linalg.norm(np.cross(r, v)) / (r @ r)
    omega = (theta_dot + p.initial.spin_rate_ratio * o.mean_motion) * normal
    return InitialFrame(r, v, np.column_stack([x, y, z]), omega, normal)


def new_scene(model: str, description: str, p: Parameters) -> Scene:
    """An empty Exudyn system with the Earth's centre as ground (ECI origin)."""
    validate(p)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    earth = mbs.AddObject(ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
    earth_marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=earth, localPosition=[0.0, 0.0, 0.0]))
    return Scene(model=model, description=description, params=p, SC=SC, mbs=mbs, earth_marker=earth_marker)


def add_rigid_node(scene: Scene, name: str, frame: InitialFrame, local_position, local_rotation,
                   mass_kg: float, inertia_local: np.ndarray, gravity_set) -> NodeRecord:
    """A rigid body (Lie-group rotation-vector node, so explicit solvers accept it) with gravity points.

    ``local_position``/``local_rotation`` place the body in the initial tether frame; ``gravity_set`` is
    (positions (k, 3) about the CoM in the body frame, masses (k,)).
    """
    mbs = scene.mbs
    rotation = frame.rotation @ np.asarray(local_rotation, float)
    body = mbs.CreateRigidBody(
        inertia=RigidBodyInertia(mass=mass_kg, inertiaTensor=inertia_local),
        referencePosition=frame.position_of(local_position),
        referenceRotationMatrix=rotation,
        initialVelocity=frame.velocity_of(local_position),
        initialAngularVelocity=frame.omega,
        nodeType=exu.NodeType.RotationRotationVector,
        create2D=False)
    node = mbs.GetObject(body)["nodeNumber"]
    positions, masses = gravity_set
    for pos, m in zip(positions, masses):
        if m <= 0.0:
            continue
        marker = position_marker(mbs, body, node, pos)
        add_gravity_connector(mbs, scene.earth_marker, marker, float(m), scene.params.orbit.mu)
    record = NodeRecord(name, node, body, "rigid", mass_kg, np.asarray(inertia_local, float),
                        np.asarray(positions, float), np.asarray(masses, float))
    scene.nodes.append(record)
    return record


def position_marker(mbs, body: int, node: int, local_position) -> int:
    """A position marker on a rigid body: the node's own position when the point is the centre of mass
    (the same point, but without the rotation part of the marker's Jacobian, which Exudyn would otherwise
    evaluate on every call), else the body-fixed point."""
    local = list(map(float, local_position))
    if not any(local):
        return mbs.AddMarker(MarkerNodePosition(nodeNumber=node))
    return mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=local))


def add_point_node(scene: Scene, name: str, frame: InitialFrame, local_position, mass_kg: float) -> NodeRecord:
    """A mass point under exact central gravity."""
    mbs = scene.mbs
    body = mbs.CreateMassPoint(referencePosition=frame.position_of(local_position),
                               initialVelocity=frame.velocity_of(local_position), mass=mass_kg, create2D=False)
    node = mbs.GetObject(body)["nodeNumber"]
    marker = mbs.AddMarker(MarkerNodePosition(nodeNumber=node))
    add_gravity_connector(mbs, scene.earth_marker, marker, mass_kg, scene.params.orbit.mu)
    record = NodeRecord(name, node, body, "point", mass_kg, np.zeros((3, 3)), np.zeros((1, 3)), np.array([mass_kg]))
    scene.nodes.append(record)
    return record


def combine_parts(parts):
    """Mass, inertia about the common CoM and gravity points of rigidly joined parts.

    ``parts`` is a list of (mass, local CoM position, inertia about own CoM in the common frame,
    gravity points (positions about own CoM, masses)). Returns (mass, com, inertia, (positions, masses))
    with positions about the common CoM.
    """
    mass = sum(m for m, *_ in parts)
    com = sum(m * np.asarray(c, float) for m, c, *_ in parts) / mass
    inertia = np.zeros((3, 3))
    positions, masses = [], []
    for m, c, J, (gp, gm) in parts:
        d = np.asarray(c, float) - com
        inertia += np.asarray(J, float) + m * ((d @ d) * np.eye(3) - np.outer(d, d))
        positions.extend(np.asarray(gp, float) + d)
        masses.extend(gm)
    return mass, com, inertia, (np.array(positions), np.array(masses))


def rigid_part(mass_kg, position, inertia):
    """A part with its own exact-to-quadrupole gravity points."""
    return (mass_kg, position, inertia, gravity_points(mass_kg, inertia))


def point_part(mass_kg, position):
    """A point-mass part: its own gravity point."""
    return (mass_kg, position, np.zeros((3, 3)), (np.zeros((1, 3)), np.array([mass_kg])))


# The rotation-vector node's ODE2 coordinates: position x, y, z, then the rotation; its velocity
# coordinates are the velocity and the body-frame angular velocity, so index 5 is the local ω_z.
LOCAL_OMEGA_Z = 5


def add_motor(scene: Scene, rotor: NodeRecord, frame: InitialFrame, torque_function=None) -> None:
    """The motor torque about the rotor's spin axis (local z), reacted outside or by a stator body.

    ``external``: a body-fixed torque on the rotor (the torque plane follows the rotor when it tilts).
    ``stator``: a stator body on a penalty bearing (two axis points tied by Cartesian springs, so rotation
    about the spin axis stays free without angle singularities) and the torque as an internal pair,
    so the total angular momentum is conserved. Explicit solvers need penalty bearings, not joints.
    """
    p, mbs = scene.params, scene.mbs
    tau = p.motor.torque_Nm
    torque = torque_function if torque_function is not None else (lambda t, omega_rel: tau)
    constant = None if torque_function is not None else tau
    if p.motor.reaction == "external":
        # A torque about the rotor's local z is the generalised force on its node's local ω_z coordinate
        # (a Lie-group rotation-vector node's velocity coordinates are the body-frame angular velocity):
        # one coordinate load, ≈ 1 µs per RK44 step cheaper than a body-fixed torque vector on a body
        # marker, which Exudyn turns to the world frame and back (BENCHMARKS.md, rigid models' cost).
        spin = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=rotor.node, coordinate=LOCAL_OMEGA_Z))
        if constant is not None:
            mbs.AddLoad(LoadCoordinate(markerNumber=spin, load=constant))
        else:
            node = rotor.node

            def motor_torque(mbs_, t, load):
                omega_z = mbs_.GetNodeOutput(node, exu.OutputVariableType.AngularVelocityLocal)[2]
                return float(torque(t, omega_z))
            mbs.AddLoad(LoadCoordinate(markerNumber=spin, load=0.0, loadUserFunction=motor_torque))
        scene.motor = MotorRecord("external", rotor.name, None, torque, constant)
        return
    stator = _add_stator(scene, rotor, frame)
    _add_penalty_bearing(scene, rotor, stator)
    # The torque acts as an internal pair between stator and rotor, so H is conserved. The torsional
    # spring-damper applies −(torque) to its second body (measured sign convention), hence −τ.
    tsd = mbs.CreateTorsionalSpringDamper(itemNumbers=[stator.body, rotor.body], position=frame.r_com,
                                          axis=frame.rotation[:, 2], stiffness=0.0, damping=0.0,
                                          torque=-(constant if constant is not None else 0.0), show=False)
    if constant is None:
        def pair_torque(mbs_, t, item, rotation, angular_velocity, stiffness, damping, offset):
            return -float(torque(t, angular_velocity))
        mbs.SetObjectParameter(tsd, "springTorqueUserFunction", pair_torque)
    scene.motor = MotorRecord("stator", rotor.name, stator.name, torque, constant)


def _add_stator(scene: Scene, rotor: NodeRecord, frame: InitialFrame) -> NodeRecord:
    """Stator: half the motor facility's mass plus an outrigger whose spin inertia is a multiple of the rotor's."""
    p = scene.params
    spin_inertia = float(rotor.inertia_local[2, 2])
    J_spin = p.motor.stator_inertia_ratio * spin_inertia
    inertia = np.diag([0.5 * J_spin, 0.5 * J_spin, J_spin])   # a flat ring: J_x = J_y = J_z/2
    mass = 0.5 * p.motor.mass_kg
    record = add_rigid_node(scene, "stator", _non_spinning(frame), np.zeros(3), np.eye(3), mass, inertia,
                            gravity_points(mass, inertia))
    return record


def _non_spinning(frame: InitialFrame) -> InitialFrame:
    """The stator starts at rest relative to the orbiting frame (it spins up opposite to the rotor)."""
    theta_dot = np.linalg.norm(np.cross(frame.r_com, frame.v_com)) / (frame.r_com @ frame.r_com)
    return InitialFrame(frame.r_com, frame.v_com, frame.rotation, theta_dot * frame.orbit_normal, frame.orbit_normal)


def _add_penalty_bearing(scene: Scene, rotor: NodeRecord, stator: NodeRecord) -> None:
    """Two Cartesian springs tie the rotor's and the stator's spin-axis points at ±a along local z.

    With a = sqrt(J_red/m_red) (reduced transverse inertia over reduced mass) translation and tilt have
    the same natural frequency, ``motor.bearing_frequency_Hz``; keep it well below the explicit
    stability limit. Undamped, so the bearing stores but does not dissipate energy.
    """
    p, mbs = scene.params, scene.mbs
    omega_b = 2.0 * math.pi * p.motor.bearing_frequency_Hz
    m_red = rotor.mass_kg * stator.mass_kg / (rotor.mass_kg + stator.mass_kg)
    J_r, J_s = rotor.inertia_local[0, 0], stator.inertia_local[0, 0]
    J_red = J_r * J_s / (J_r + J_s)
    arm_m = math.sqrt(J_red / m_red)
    k = 0.5 * m_red * omega_b**2           # two springs in parallel
    for z in (arm_m, -arm_m):
        m0 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=stator.body, localPosition=[0.0, 0.0, z]))
        m1 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rotor.body, localPosition=[0.0, 0.0, z]))
        mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[m0, m1], stiffness=[k, k, k], damping=[0.0, 0.0, 0.0],
            visualization=VObjectConnectorCartesianSpringDamper(show=False)))
    scene.bearing = dict(stiffness_N_m=k, arm_m=arm_m)

    def bearing_energy(states):
        energy = 0.0
        for z in (arm_m, -arm_m):
            gap = states.point(rotor.name, [0.0, 0.0, z]) - states.point(stator.name, [0.0, 0.0, z])
            energy = energy + 0.5 * k * np.einsum("ni,ni->n", gap, gap)
        return energy
    scene.elastic_energy_terms.append(bearing_energy)
