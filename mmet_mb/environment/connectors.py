"""The Exudyn items that apply J2 and drag: connectors from the Earth's centre with symbolic force laws.

A connector from the ground marker at the origin to a body's marker sees that marker's ECI position
(its displacement from the origin), its velocity and, for a rigid marker, its attitude. Its spring
force user function can therefore compute any force F(r, v, attitude) on the marker, and as an Exudyn
*symbolic* user function it runs in C++ at every stage (docs/model.md §9). Measured sign convention:
the connector applies minus the returned vector to its second marker, so the functions return −F.

* :func:`add_position_force` — ``ObjectConnectorCartesianSpringDamper`` on a position marker: F(r, v).
* :func:`add_attitude_force` — ``ObjectConnectorRigidBodySpringDamper`` on a rigid marker: F(r, v, R),
  with R rebuilt from the connector's relative rotation (intrinsic X-Y-Z Tait–Bryan angles, measured).
  Only the force is returned (torque 0); the force acts at the marker, so the body feels its moment.
"""

from __future__ import annotations

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    MarkerBodyPosition, MarkerBodyRigid, ObjectConnectorCartesianSpringDamper, ObjectConnectorRigidBodySpringDamper,
    ObjectGround, VObjectConnectorCartesianSpringDamper, VObjectConnectorRigidBodySpringDamper,
)

from .ops import SYMBOLIC, _esym

_MINUS_FORCE_NO_TORQUE = _esym.Matrix([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0],
                                       [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def rotate_xyz(angles, u, ops=SYMBOLIC):
    """R u with R = R_x(a) R_y(b) R_z(c) (intrinsic X-Y-Z Tait–Bryan angles (a, b, c)); u a constant 3-vector.

    Terms with a zero component of u are left out of the expression (fewer trigonometric calls: a
    symbolic tree evaluates every occurrence, see ops).
    """
    a, b, c = angles[0], angles[1], angles[2]

    def combine(terms):
        terms = [(coefficient, factor) for coefficient, factor in terms if not _is_zero(coefficient)]
        if not terms:
            return 0.0
        total = _scaled(*terms[0])
        for coefficient, factor in terms[1:]:
            total = total + _scaled(coefficient, factor)
        return total
    x1 = combine([(u[0], ops.cos(c)), (-u[1], ops.sin(c))])                  # R_z
    y1 = combine([(u[0], ops.sin(c)), (u[1], ops.cos(c))])
    z1 = u[2]
    x2 = combine([(x1, ops.cos(b)), (z1, ops.sin(b))])                       # R_y
    z2 = combine([(x1, -1.0 * ops.sin(b)), (z1, ops.cos(b))])
    return x2, combine([(y1, ops.cos(a)), (z2, -1.0 * ops.sin(a))]), combine([(y1, ops.sin(a)), (z2, ops.cos(a))])


def _is_zero(value) -> bool:
    return isinstance(value, (int, float)) and value == 0.0


def _scaled(coefficient, factor):
    """coefficient · factor, without the multiplication when the coefficient is the number 1."""
    if isinstance(coefficient, (int, float)) and coefficient == 1.0:
        return factor
    return coefficient * factor


def add_position_force(scene, body: int, local_position, force_law, keep: list) -> int:
    """A connector applying ``force_law(r, v)`` (a symbolic 3-vector, N) at a point of ``body``."""
    mbs = scene.mbs
    marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[float(v) for v in local_position]))
    item = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[scene.earth_marker, marker], stiffness=[0.0] * 3, damping=[0.0] * 3,
        visualization=VObjectConnectorCartesianSpringDamper(show=False)))

    def spring_force(mbs_, t, item_number, displacement, velocity, stiffness, damping, offset):
        return -1.0 * force_law(displacement, velocity)
    symbolic = CreateSymbolicUserFunction(mbs, spring_force, "springForceUserFunction", item)
    mbs.SetObjectParameter(item, "springForceUserFunction", symbolic)
    keep.append(symbolic)          # the expression tree must outlive the item
    return item


def _ground_frame_marker(scene) -> int:
    """A rigid marker at the Earth's centre with the ECI axes (created once per scene)."""
    cached = getattr(scene, "_environment_ground_rigid_marker", None)
    if cached is None:
        mbs = scene.mbs
        ground = mbs.AddObject(ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
        cached = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
        scene._environment_ground_rigid_marker = cached
    return cached


def add_attitude_force(scene, body: int, local_position, force_law, keep: list) -> int:
    """A connector applying ``force_law(r, v, rotate) -> F`` (symbolic, N) at a point of rigid ``body``.

    ``rotate(u)`` maps a constant vector of the body frame to ECI components.
    """
    mbs = scene.mbs
    earth = _ground_frame_marker(scene)
    marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[float(v) for v in local_position]))
    item = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[earth, marker], stiffness=np.zeros((6, 6)), damping=np.zeros((6, 6)),
        useIntrinsicFormulation=False, visualization=VObjectConnectorRigidBodySpringDamper(show=False)))

    def force_torque(mbs_, t, item_number, displacement, rotation, velocity, angular_velocity, stiffness, damping,
                     rot_joint0, rot_joint1, offset):
        # (−F, 0): a constant 6×3 matrix times the force vector evaluates the force once
        return _MINUS_FORCE_NO_TORQUE * force_law(displacement, velocity, lambda u: rotate_xyz(rotation, u))
    symbolic = CreateSymbolicUserFunction(mbs, force_torque, "springForceTorqueUserFunction", item)
    mbs.SetObjectParameter(item, "springForceTorqueUserFunction", symbolic)
    keep.append(symbolic)
    return item


__all__ = ["rotate_xyz", "add_position_force", "add_attitude_force"]
