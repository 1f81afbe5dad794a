"""The Exudyn items that apply J2 and drag: connectors from the Earth's centre with symbolic force laws.

Each item is a connector between the Earth's centre and a body, whose spring force user function computes
the force from the state it sees; as an Exudyn *symbolic* user function it runs in C++ at every stage
(docs/model.md §9).

* :func:`add_position_force` — ``ObjectConnectorCartesianSpringDamper`` from the Earth's centre to a
  position marker: it sees the marker's ECI position and velocity and returns −F (measured: the connector
  applies minus the returned vector to its second marker). At a node's centre the marker is the node's
  own (builders.common.position_marker, as for the native gravity connectors): a body-fixed marker costs
  about 0.3 µs more per evaluation, its rotation Jacobian, measured on 13 rotation-vector bodies.
* :func:`add_body_frame_force` — ``ObjectConnectorRigidBodySpringDamper`` from a body's rigid marker at
  its node (marker 0) to the Earth's centre (marker 1), non-intrinsic. It sees, in the body frame
  (measured on a rotated, moving, spinning body): displacement −Rᵀr, velocity −Rᵀv, angular velocity
  −ω_body, and the X-Y-Z Tait–Bryan angles (a, b, c) of Rᵀ; it applies the returned (f, τ) to the body
  as the force R f at the node and the body-frame torque τ. So every body-fixed direction and lever is a
  constant and the only trigonometry is the Earth's pole in the body frame, Rᵀẑ = (sin b, −sin a cos b,
  cos a cos b), the third column of R_x(a) R_y(b) R_z(c).
* :func:`add_nodes_force` — one ``ObjectGenericODE2`` over several nodes with a Python force user
  function: it sees their ECI positions and velocities (reference + coordinates) and applies forces at
  their centres (forces that depend on more than one node, such as drag along a chord between two).
  ``force_law(offsets, size)`` builds the function once, with the nodes' coordinate offsets.
"""

from __future__ import annotations

import numpy as np
import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    MarkerBodyRigid, ObjectConnectorCartesianSpringDamper, ObjectConnectorRigidBodySpringDamper,
    ObjectGenericODE2, ObjectGround, VObjectConnectorCartesianSpringDamper, VObjectConnectorRigidBodySpringDamper,
    VObjectGenericODE2,
)

from ..builders.common import position_marker
from .ops import _esym


def add_position_force(scene, node, local_position, force_law, keep: list) -> int:
    """A connector applying ``force_law(r, v)`` (a symbolic 3-vector, N) at a point of ``node`` (a
    :class:`~mmet_mb.scene.NodeRecord`; the point in its body frame, m)."""
    mbs = scene.mbs
    marker = position_marker(mbs, node.body, node.node, local_position)
    item = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[scene.earth_marker, marker], stiffness=[0.0] * 3, damping=[0.0] * 3,
        visualization=VObjectConnectorCartesianSpringDamper(show=False)))

    def spring_force(mbs_, t, item_number, displacement, velocity, stiffness, damping, offset):
        return -1.0 * force_law(displacement, velocity)
    symbolic = CreateSymbolicUserFunction(mbs, spring_force, "springForceUserFunction", item)
    mbs.SetObjectParameter(item, "springForceUserFunction", symbolic)
    keep.append(symbolic)          # the expression tree must outlive the item
    return item


def distance_from_centre(displacement, rho=None):
    """|r + ρ| (m) of the point ρ of the frame the connector's displacement d = ∓r is given in: one
    NormL2 of d (− ρ when r = −d), the cheapest tree for a distance used several times (ops)."""
    if rho is None or not np.any(rho):
        return displacement.NormL2()
    return (displacement - _esym.Vector([float(c) for c in rho])).NormL2()


def _ground_frame_marker(scene) -> int:
    """A rigid marker at the Earth's centre with the ECI axes (created once per scene)."""
    cached = getattr(scene, "_environment_ground_rigid_marker", None)
    if cached is None:
        mbs = scene.mbs
        ground = mbs.AddObject(ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
        cached = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
        scene._environment_ground_rigid_marker = cached
    return cached


def add_body_frame_force(scene, body: int, force_law, keep: list, frame=None) -> int:
    """A connector applying ``force_law(r, v, omega, pole, distance)`` -> (f, τ) (a symbolic 6-vector in
    the body frame: N, N m) to rigid ``body`` at its node; the arguments are the body-frame position,
    velocity and angular velocity (m, m/s, rad/s) and the Earth's pole Rᵀẑ, each as three symbolic
    components, and ``distance(rho)``, |r + ρ| of a point ρ of the body frame (m).

    ``frame``: a constant rotation A of the body frame (3×3), the marker's own: then "the body frame" above
    is the frame R A, in which the connector sees and applies everything (measured: displacement −(RA)ᵀr,
    the angles of (RA)ᵀ, angular velocity −Aᵀω_body)."""
    mbs = scene.mbs
    if frame is None:
        marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    else:
        marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localHT=exu.HT(rotation=np.asarray(frame, float),
                                                                              translation=[0.0, 0.0, 0.0])))
    item = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[marker, _ground_frame_marker(scene)], stiffness=np.zeros((6, 6)), damping=np.zeros((6, 6)),
        useIntrinsicFormulation=False, visualization=VObjectConnectorRigidBodySpringDamper(show=False)))

    def force_torque(mbs_, t, item_number, displacement, rotation, velocity, angular_velocity, stiffness, damping,
                     rot_joint0, rot_joint1, offset):
        a, b = rotation[0], rotation[1]
        pole = (_esym.sin(b), -1.0 * _esym.sin(a) * _esym.cos(b), _esym.cos(a) * _esym.cos(b))
        r, v, omega = ([-1.0 * vector[k] for k in range(3)] for vector in (displacement, velocity, angular_velocity))
        return force_law(r, v, omega, pole, lambda rho: distance_from_centre(displacement, rho))
    symbolic = CreateSymbolicUserFunction(mbs, force_torque, "springForceTorqueUserFunction", item)
    mbs.SetObjectParameter(item, "springForceTorqueUserFunction", symbolic)
    keep.append(symbolic)
    return item


def add_nodes_force(scene, node_names: list[str], force_law, keep: list) -> int:
    """An ``ObjectGenericODE2`` over ``node_names`` with a Python (numpy) force user function:
    ``force_law(q, q_t)`` gets the nodes' coordinates with their reference values added (ECI positions
    and velocities of node k at ``offsets[k]`` … + 3, m and m/s) and returns the generalized force
    vector (forces at the nodes' centres, N; a rigid node's rotation entries 0). Returns (item, offsets).
    Python, not symbolic: a symbolic ObjectGenericODE2 force crashed Exudyn 1.13.6 in these scenes
    (named q vectors), so this is for the few forces that need several nodes' states."""
    mbs = scene.mbs
    nodes = [scene.node(name) for name in node_names]
    offsets, total = [], 0
    for node in nodes:
        offsets.append(total)
        total += 6 if node.kind == "rigid" else 3
    reference = np.zeros(total)
    for node, k in zip(nodes, offsets):
        reference[k:k + 3] = np.asarray(mbs.GetNode(node.node)["referenceCoordinates"], float)[:3]
    law = force_law(offsets, total)

    def generalized_force(mbs_, t, item_number, q, q_t):
        return law(np.asarray(q) + reference, np.asarray(q_t))
    item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node.node for node in nodes], massMatrix=np.zeros((total, total)),
                                           forceUserFunction=generalized_force, visualization=VObjectGenericODE2(show=False)))
    keep.append(generalized_force)
    return item


__all__ = ["add_position_force", "add_body_frame_force", "add_nodes_force", "distance_from_centre"]
