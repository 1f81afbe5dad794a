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
    """R u with R = R_x(a) R_y(b) R_z(c) (intrinsic X-Y-Z Tait–Bryan angles (a, b, c)); u a constant 3-vector."""
    a, b, c = angles[0], angles[1], angles[2]
    ca, sa, cb, sb, cc, sc = ops.cos(a), ops.sin(a), ops.cos(b), ops.sin(b), ops.cos(c), ops.sin(c)
    x1, y1, z1 = cc * u[0] - sc * u[1], sc * u[0] + cc * u[1], u[2]          # R_z
    x2, y2, z2 = cb * x1 + sb * z1, y1, -sb * x1 + cb * z1                   # R_y
    return x2, ca * y2 - sa * z2, sa * y2 + ca * z2                           # R_x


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
