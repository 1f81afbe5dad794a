"""The four rigid MMET models of thesis ch. 3: one rigid body spinning on the orbit.

Body frame: x along the tether (hub → payload 1), z the spin axis (orbit normal at α = 0), origin at the
hub. Payload centres sit at ±d, d = r_M + L0 + h_P/2 (the geometry of docs/model.md).

* ``dumbbell_tether`` (§3.2): two payload point masses on a massless rigid rod, no motor.
* ``dumbbell_mmet`` (§3.4): plus the motor facility's mass at the centre and the motor torque.
* ``cylindrical_mmet`` (§3.5): payload and motor cylinders with their inertias; roll angle γ.
* ``rigid_mmet`` (§3.6): plus the tether tube's mass, rigid, lumped into N mass points per sub-span.

Gravity: point masses are their own gravity points (exact); each cylinder carries seven gravity points
that reproduce its inertia about its centre (exact to quadrupole order; see gravity.py). The body's
whole set is then reduced to a few points with the same force and torque to round-off (axial_gravity.py).
"""

from __future__ import annotations

import math

import numpy as np

from ..discretisation import lump_subspan
from ..gravity import cylinder_inertia
from ..parameters import Parameters, subspan_positions
from ..scene import BodyRecord, Scene, TetherPoint
from .axial_gravity import reduce_axial_set
from .tether import RK44_STABILITY, STEP_FRACTION
from .common import (add_motor, add_rigid_node, combine_parts, initial_frame, new_scene, point_part,
                     rigid_part)

X = np.array([1.0, 0.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])

# RK44 at ≈ 10 s (T/800, set by accuracy: these models have no elastic modes): Kepler error 8 cm over
# Tn = 4.01; ψ changes 3e-7 rad at Tn = 4.01 and 0.5 rad over a Tn = 400.01 spin-up when halved
# (BENCHMARKS.md, where RK67 at T/400 is measured too and why it is not used).
RIGID_MAX_STEP_S = 10.0

# A rigid model's solve of 1/5 orbit takes ≈ 2 ms of CPU, and the checks, observables and poses after it
# ≈ 1–2 ms more, nearly all numpy's cost per call (BENCHMARKS.md): they run once per 4000 samples (10
# orbits at the default sampling, the default checkpoint interval; ≈ 0.1 s of CPU). A count of samples,
# not orbits, bounds the chunk's arrays whatever solver.samples_per_orbit is. A caller that streams
# still gets every solve (simulation.py).
RIGID_CHECK_SAMPLES = 4000

# A line of point masses has no inertia about the line; the rigid body needs a regular mass matrix.
# Nothing ever torques that axis (every mass is on it, and I_y = I_z), so this value has no effect.
DUMBBELL_AXIAL_INERTIA_FRACTION = 1e-6


def payload_arm_m(p: Parameters) -> float:
    """Distance of each payload's centre of mass from the hub axis, m."""
    return p.motor.radius_m + p.tether.length_m + 0.5 * p.payload.length_m


def dumbbell_tether(p: Parameters, torque_function=None) -> Scene:
    """Two payload point masses on a rigid massless tether (thesis §3.2); no motor."""
    return _build_rigid("dumbbell_tether", p, motor_mass=False, cylinders=False, tube=False, motor=False)


def dumbbell_mmet(p: Parameters, torque_function=None) -> Scene:
    """Dumbbell plus the motor facility as a point mass at the centre and the motor torque (§3.4)."""
    return _build_rigid("dumbbell_mmet", p, motor_mass=True, cylinders=False, tube=False, motor=True,
                        torque_function=torque_function)


def cylindrical_mmet(p: Parameters, torque_function=None) -> Scene:
    """Cylindrical payloads and motor facility with their inertias, motor torque (§3.5)."""
    return _build_rigid("cylindrical_mmet", p, motor_mass=True, cylinders=True, tube=False, motor=True,
                        torque_function=torque_function)


def rigid_mmet(p: Parameters, torque_function=None) -> Scene:
    """Cylinders plus the rigid tether tube lumped into mass points (§3.6)."""
    return _build_rigid("rigid_mmet", p, motor_mass=True, cylinders=True, tube=True, motor=True,
                        torque_function=torque_function)


def _build_rigid(model, p: Parameters, *, motor_mass, cylinders, tube, motor, torque_function=None) -> Scene:
    scene = new_scene(model, globals()[model].__doc__.strip(), p)
    frame = initial_frame(p)
    scene.initial_frame = frame
    d = payload_arm_m(p)
    r_M, L0 = p.motor.radius_m, p.tether.length_m
    stator_mode = motor and p.motor.reaction == "stator"
    # In stator mode the motor facility's mass is split between rotor and stator.
    motor_kg = p.motor.mass_kg * (0.5 if stator_mode else 1.0)

    # -- the parts of the one rigid body ------------------------------------------------------------
    parts, lumped = [], None
    payload_kg = p.payload.mass_kg
    hub_extra_kg = 0.0
    if tube:
        lumped = lump_subspan(p.tether.line_density_kg_m, L0, subspan_positions(p))
        payload_kg += lumped.payload_end_mass_kg
        hub_extra_kg = 2.0 * lumped.rim_end_mass_kg
    for sign in (1.0, -1.0):
        at = sign * d * X
        if cylinders:
            J = cylinder_inertia(p.payload.mass_kg, p.payload.radius_m, p.payload.length_m, axis=0)
            parts.append(rigid_part(p.payload.mass_kg, at, J))
            if payload_kg > p.payload.mass_kg:
                parts.append(point_part(payload_kg - p.payload.mass_kg, at))
        else:
            parts.append(point_part(payload_kg, at))
        if tube:
            for f, m in zip(lumped.fractions, lumped.point_masses_kg):
                parts.append(point_part(m, sign * (r_M + f * L0) * X))
    if motor_mass or cylinders:
        if cylinders:
            parts.append(rigid_part(motor_kg, np.zeros(3),
                                    cylinder_inertia(motor_kg, r_M, p.motor.length_m, axis=2)))
        else:
            parts.append(point_part(motor_kg, np.zeros(3)))
    if hub_extra_kg:
        parts.append(point_part(hub_extra_kg, np.zeros(3)))
    mass, com, inertia, gravity_set = combine_parts(parts)
    if not cylinders:
        inertia[0, 0] = DUMBBELL_AXIAL_INERTIA_FRACTION * inertia[1, 1]
    # Same force and torque to round-off from 7 instead of 34 points (rigid_mmet): axial_gravity.py.
    gravity_set = reduce_axial_set(*gravity_set, r_min_m=p.orbit.earth_radius_m)

    name = "rotor" if stator_mode else "tether"
    rotor = add_rigid_node(scene, name, frame, com, np.eye(3), mass, inertia, gravity_set)
    scene.spin_node = rotor.name

    # -- bodies and tether polyline, as seen by a user --------------------------------------------
    hub_name = "rotor" if stator_mode else "motor"
    if motor_mass or cylinders:
        scene.bodies.append(BodyRecord(hub_name, rotor.name, np.zeros(3), np.eye(3), motor_kg + hub_extra_kg,
                                       "cylinder" if cylinders else "point", r_M if cylinders else 0.0,
                                       p.motor.length_m if cylinders else 0.0, Z.copy()))
    else:
        scene.bodies.append(BodyRecord("hub", rotor.name, np.zeros(3), np.eye(3), 0.0, "point"))
        hub_name = "hub"
    for k, sign in ((1, 1.0), (2, -1.0)):
        scene.bodies.append(BodyRecord(f"payload{k}", rotor.name, sign * d * X, np.eye(3), payload_kg,
                                       "cylinder" if cylinders else "point",
                                       p.payload.radius_m if cylinders else 0.0,
                                       p.payload.length_m if cylinders else 0.0, X.copy()))
    if tube:
        N = len(lumped.fractions)
        for k, sign in ((1, 1.0), (2, -1.0)):
            for i, (f, m) in enumerate(zip(lumped.fractions, lumped.point_masses_kg)):
                scene.bodies.append(BodyRecord(f"m{(k - 1) * N + i + 1}", rotor.name, sign * (r_M + f * L0) * X,
                                               np.eye(3), m, "point"))
    scene.hub = hub_name
    _add_tether_polyline(scene, rotor.name, lumped.fractions if tube else [], r_M, L0)
    if motor:
        add_motor(scene, rotor, frame, torque_function)
        if stator_mode:
            scene.bodies.append(BodyRecord("stator", "stator", np.zeros(3), np.eye(3), scene.node("stator").mass_kg,
                                           "cylinder", r_M, 0.5 * p.motor.length_m, Z.copy()))
    scene.default_max_step_s = RIGID_MAX_STEP_S
    scene.check_samples = RIGID_CHECK_SAMPLES
    if stator_mode:   # the penalty bearing is the models' one oscillator: keep it at ≤ 0.8 of RK44's limit
        omega_bearing = 2.0 * math.pi * p.motor.bearing_frequency_Hz
        scene.default_max_step_s = min(RIGID_MAX_STEP_S, STEP_FRACTION * RK44_STABILITY / omega_bearing)
    return scene


def _add_tether_polyline(scene: Scene, node_name: str, fractions, r_M: float, L0: float) -> None:
    for k, sign in ((1, 1.0), (2, -1.0)):
        along = [0.0, *fractions, 1.0]
        labels = ["rim", *[f"m{(k - 1) * len(fractions) + i + 1}" for i in range(len(fractions))], "payload"]
        for f, label in zip(along, labels):
            scene.tether_points.append(TetherPoint(f"{k}:{label}", node_name, sign * (r_M + f * L0) * X, k))
