"""Where the environment acts on a scene: J2 points per node and drag pieces per body and tether segment.

* **J2 points.** A point node is its own J2 point. A rigid node's J2 set must reproduce its mass, centre
  of mass and second moments, so that the J2 force and the J2 part of the gravity-gradient torque are
  exact to quadrupole order, as the central gravity-gradient torque is. The cheapest such set is taken
  from its own gravity points, reweighted: the centre and, on each principal axis with a non-negligible
  second moment S (at least ``NEGLIGIBLE_SECOND_MOMENT`` of the largest), the outermost gravity pair ±d
  with mass S/(2d²) each; the centre takes the rest of the mass. At a gravity point J2 replaces the
  native connector by one symbolic one (install.py), a dearer law but no extra item. rigid_mmet's node
  (7 gravity points) has 3 J2 points: its centre and its outermost axis pair. Only the fourth and higher
  moments differ from the body's (a J2 torque error of order (d/r)², 1e-4, tests/test_environment_j2.py).
  A node whose gravity points lie off its principal axes falls back to its gravity points with their
  own masses, or, when they are more than twice as many, to the principal set of its mass and inertia
  (mmet_mb.gravity), whose negligible pairs join the centre.
* **Drag pieces**, each at a point fixed in a node's frame:
  - a cylinder body: its silhouette area against the wind (on a rigid node, from the node's attitude);
  - a point body that stands for a payload or the motor facility (the dumbbell models, point_mass):
    the orientation-averaged area of that cylinder;
  - in the free flight after a cut (model ``free_flight``) every other body with mass is a piece of the
    cut tether flying on alone, with no line to give it a direction: the orientation-averaged area of
    a tube of the tether's outer diameter and the length its mass stands for (m / line density);
  - a tether segment between consecutive polyline points: half of its cross-flow drag at each end,
    with the segment's direction taken fixed in that end's node frame (its direction at t = 0) and its
    length fixed at its length at t = 0. On a rigid model this is exact (both ends on one body); on the
    flexible models the end nodes' frames follow the tether line through the bending and alignment
    springs, so the direction is the node's, not the chord's. An end on a point node (discrete_axial's
    mass points) has no attitude: its half takes the chord from that node's centre to the other end's
    node centre, evaluated as the run goes (a chord half; the ends' offsets from their node centres, 2 m
    at the rotor and 1 m at a payload against 8 km segments, turn it by less than 3e-4 rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..gravity import gravity_points


@dataclass
class DragPiece:
    """Drag at one point of a node: cylinders (radius, length, axis in the node frame), areas, tether halves."""

    node_name: str
    local_position: np.ndarray
    fixed_area_m2: float = 0.0
    cylinders: list = field(default_factory=list)      # (radius_m, length_m, axis in node frame)
    tether_halves: list = field(default_factory=list)  # (diameter_m, length_m, direction in node frame)
    chord_halves: list = field(default_factory=list)   # (diameter_m, length_m, other end's node name)

    def add_tether_half(self, diameter_m: float, length_m: float, direction) -> None:
        """Add half a segment; one parallel to a half already here (either sense: cross-flow drag is even in
        the direction) only lengthens it, so a chain point's two halves cost one drag term, not two."""
        for k, (d, length, u) in enumerate(self.tether_halves):
            if d == diameter_m and abs(abs(float(np.dot(u, direction))) - 1.0) < 1e-12:
                self.tether_halves[k] = (d, length + length_m, u)
                return
        self.tether_halves.append((diameter_m, length_m, np.asarray(direction, float)))

    @property
    def needs_attitude(self) -> bool:
        return bool(self.cylinders or self.tether_halves)


# A principal axis whose second moment is below this fraction of the largest one gets no J2 pair (its mass
# joins the centre): its share of the J2 gravity-gradient torque is that fraction of the largest share
# (2e-10 for rigid_mmet's cylinders against its 100 km tether), and each pair costs two connectors.
NEGLIGIBLE_SECOND_MOMENT = 1e-6


def j2_points(node):
    """(positions (k, 3) in the node frame, masses (k,)) at which a node feels J2 (module doc)."""
    positions, masses = np.asarray(node.gravity_points_local, float), np.asarray(node.gravity_masses_kg, float)
    if node.kind != "rigid" or len(masses) <= 1:
        return positions, masses
    reweighted = _reweighted_gravity_points(positions, masses)
    if reweighted is not None:
        return reweighted
    principal, principal_masses = gravity_points(node.mass_kg, node.inertia_local)   # the last point is the centre
    second = principal_masses * np.einsum("ki,ki->k", principal, principal)
    keep = second >= NEGLIGIBLE_SECOND_MOMENT * second.max()
    keep[-1] = True
    if len(masses) <= 2 * int(keep.sum()):
        return positions, masses
    principal_masses = principal_masses.copy()
    principal_masses[-1] += principal_masses[~keep].sum()
    return principal[keep], principal_masses[keep]


def _reweighted_gravity_points(positions: np.ndarray, masses: np.ndarray):
    """The centre and the outermost gravity pair on each principal axis that carries a second moment, with
    the masses that keep mass and second moments (module doc); None if the gravity points do not allow it
    (first or cross moments, or an axis without a mirrored pair) or it would not have fewer points."""
    total = masses.sum()
    second = np.einsum("k,ki,kj->ij", masses, positions, positions)
    extent = np.abs(positions).max()
    largest = second.diagonal().max()
    cross = second - np.diag(second.diagonal())
    if np.abs(masses @ positions).max() > 1e-12 * total * extent or np.abs(cross).max() > NEGLIGIBLE_SECOND_MOMENT * largest:
        return None
    chosen, chosen_masses = [], []
    for axis in range(3):
        if second[axis, axis] < NEGLIGIBLE_SECOND_MOMENT * largest:
            continue
        on_axis = np.abs(np.delete(positions, axis, axis=1)).max(axis=1) <= 1e-12 * extent
        offsets = positions[on_axis, axis]
        mirrored = [d for d in offsets if d > 0.0 and np.any(np.abs(offsets + d) <= 1e-12 * extent)]
        if not mirrored:
            return None
        d = max(mirrored)
        for sign in (1.0, -1.0):
            chosen.append(sign * d * np.eye(3)[axis])
            chosen_masses.append(second[axis, axis] / (2.0 * d * d))
    centre = total - sum(chosen_masses)
    if centre < -1e-12 * total:
        return None
    if centre > 1e-12 * total:
        chosen.append(np.zeros(3))
        chosen_masses.append(centre)
    if len(chosen) >= len(masses):
        return None
    return np.array(chosen), np.array(chosen_masses)


def drag_pieces(scene, states0) -> list[DragPiece]:
    """The scene's drag pieces.

    ``states0``: the scene's initial :class:`~mmet_mb.observables.States` (one sample).
    """
    p = scene.params
    by_point: dict[tuple, DragPiece] = {}

    def piece(node_name, local):
        key = (node_name, tuple(np.round(np.asarray(local, float), 9)))
        if key not in by_point:
            by_point[key] = DragPiece(node_name, np.asarray(local, float).copy())
        return by_point[key]

    stand_ins = {name: (p.payload.radius_m, p.payload.length_m) for name in ("payload1", "payload2")}
    stand_ins.update({name: (p.motor.radius_m, p.motor.length_m) for name in ("motor", "rotor")})
    from .drag import mean_cylinder_area_m2
    cut_tether = scene.model == "free_flight"
    for body in scene.bodies:
        node = scene.node(body.node_name)
        if body.mass_kg > 0.0 and cut_tether and body.name not in stand_ins and body.shape == "point":
            share_m = body.mass_kg / p.tether.line_density_kg_m
            piece(node.name, body.local_position).fixed_area_m2 += mean_cylinder_area_m2(p.tether.outer_radius_m, share_m)
        elif body.shape == "cylinder" and node.kind == "rigid":
            axis = np.asarray(body.local_rotation, float) @ np.asarray(body.axis_local, float)
            piece(node.name, body.local_position).cylinders.append((body.radius_m, body.length_m, axis))
        elif body.shape == "cylinder":
            piece(node.name, body.local_position).fixed_area_m2 += mean_cylinder_area_m2(body.radius_m, body.length_m)
        elif body.mass_kg > 0.0 and body.name in stand_ins:
            piece(node.name, body.local_position).fixed_area_m2 += mean_cylinder_area_m2(*stand_ins[body.name])
    diameter = 2.0 * p.tether.outer_radius_m
    points = scene.tether_points
    for a, b in zip(points[:-1], points[1:]):
        if a.subspan != b.subspan:
            continue
        ra, rb = (states0.point(tp.node_name, tp.local_position)[0] for tp in (a, b))
        length = float(np.linalg.norm(rb - ra))
        if length == 0.0:
            continue
        direction = (rb - ra) / length
        for end, other in ((a, b), (b, a)):
            node = scene.node(end.node_name)
            if node.kind != "rigid":
                piece(node.name, end.local_position).chord_halves.append((diameter, 0.5 * length, other.node_name))
                continue
            local_direction = states0.rotation[node.name][0].T @ direction
            # round-off components (1e-17 for a chain point aligned with the tether) would fill the
            # projector's zero row (a whole wind component more in the symbolic force, drag.py); they are
            # exactly zero in the built geometry
            local_direction = np.where(np.abs(local_direction) < 1e-12, 0.0, local_direction)
            local_direction /= np.linalg.norm(local_direction)
            piece(node.name, end.local_position).add_tether_half(diameter, 0.5 * length, local_direction)
    return list(by_point.values())


def aligned_frame(pieces: list[DragPiece]):
    """(A, pieces in the frame A) for one node's drag connector, or (None, pieces) if no turn helps.

    A tether half along a frame axis has a cross-flow projector with two nonzero entries, a tilted one
    (a mass node's line is 1e-6 rad off its frame's axis, the rotor's arm 5e-3 rad) up to nine, and the
    symbolic law evaluates the wind once per entry: measured 0.5 µs against 1.0 µs per half. A is the
    constant rotation that turns the first tilted half onto its nearest axis (about their common normal);
    it is taken if the law gets shorter (projector entries, cylinder-axis entries squared, lever entries)."""
    tilted = [u for piece in pieces for *_, u in piece.tether_halves if np.count_nonzero(u) > 1]
    if not tilted:
        return None, pieces
    u = tilted[0]
    axis = int(np.argmax(np.abs(u)))
    target = np.sign(u[axis]) * np.eye(3)[axis]
    normal = np.cross(target, u)
    angle = math.atan2(np.linalg.norm(normal), float(target @ u))
    k = normal / np.linalg.norm(normal)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    A = np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K          # A target = u

    def turned(x):
        y = A.T @ np.asarray(x, float)
        return np.where(np.abs(y) < 1e-12 * max(np.abs(y).max(), 1e-300), 0.0, y)   # round-off entries out

    def unit(x):
        y = turned(x)
        return y / np.linalg.norm(y)
    rotated = [DragPiece(piece.node_name, turned(piece.local_position), piece.fixed_area_m2,
                         [(r, length, unit(a)) for r, length, a in piece.cylinders],
                         [(d, length, unit(direction)) for d, length, direction in piece.tether_halves],
                         list(piece.chord_halves)) for piece in pieces]
    return (A, rotated) if _law_size(rotated) < _law_size(pieces) else (None, pieces)


def _law_size(pieces: list[DragPiece]) -> int:
    """Nonzero entries the drag law of these pieces works through (aligned_frame)."""
    return sum(np.count_nonzero(u) ** 2 for piece in pieces for *_, u in piece.tether_halves + piece.cylinders) + \
        sum(np.count_nonzero(piece.local_position) for piece in pieces)


__all__ = ["DragPiece", "aligned_frame", "j2_points", "drag_pieces"]
