"""Install J2 and drag on a built scene, and the observables that report them.

``install_environment(scene)`` does nothing at all when both ``environment.j2`` and ``environment.drag``
are off (no item, no observable: results stay bit-identical). Otherwise it adds, after the builder:

* J2: one symbolic Cartesian connector per J2 point of every node (:mod:`.pieces`, :mod:`.connectors`).
  Where the builder has a native point-mass connector at the same point, that one is switched off
  (``activeConnector``) and the symbolic connector applies its point-mass field and J2 together (one
  item instead of two; the point-mass part is the same formula, to round-off). The J2 points are gravity
  points wherever possible (pieces.j2_points), so J2 adds no connector, only a dearer law;
* drag: one symbolic connector per node that has drag pieces: on a rigid node a body-frame rigid-body
  connector with all its pieces as force and moment about the node (:func:`.connectors.add_body_frame_force`),
  on a point node a Cartesian one;
* observables: ``E_grav_J2`` (J2 potential energy, J, an energy-audit term), ``P_drag`` (W),
  ``drag_force_max`` (largest drag force on one piece, N) and ``density_com`` (ρ at the centre of mass,
  kg/m³); the simulation integrates ``W_drag`` = ∫ P_drag dt (J) like the motor work.

The force laws below are the only ones: the connectors evaluate them symbolically, the observables
with numpy (:mod:`.ops`).
"""

from __future__ import annotations

import numpy as np

from .atmosphere import density_at_radius, exponential_density
from .connectors import add_body_frame_force, add_nodes_force, add_position_force, distance_from_centre
from .drag import (crossflow_drag_along_chord, crossflow_drag_terms, cylinder_drag_terms, force_from_terms, norm,
                   point_drag_terms, relative_wind, times)
from .j2 import gravity_and_j2_force, j2_acceleration, j2_potential_energy
from .ops import NUMPY, SYMBOLIC
from .pieces import DragPiece, aligned_frame, drag_pieces, j2_points


def piece_kinematics(piece: DragPiece, r, v, omega):
    """(position, velocity) components of a piece's point from its node's r, v, ω (indexed by component,
    one frame: m, m/s, rad/s): r + ρ and v + ω × ρ, ρ the piece's point in the node frame."""
    rho = np.asarray(piece.local_position, float)
    if not rho.any():
        return (r[0], r[1], r[2]), (v[0], v[1], v[2])
    arm_velocity = times(-_skew(rho), (omega[0], omega[1], omega[2]))          # ω × ρ = −ρ̃ ω
    return (tuple(r[k] + float(rho[k]) for k in range(3)),
            tuple(v[k] if isinstance(arm_velocity[k], float) else v[k] + arm_velocity[k] for k in range(3)))


def piece_drag_force(piece: DragPiece, r, v, omega, pole, p, ops=NUMPY, lift=None, distance=None, others=None):
    """Drag on one piece in its node's frame, N, as an ``ops`` vector (or ``lift`` times it, see
    drag.force_from_terms): r, v, ω the node's position, velocity and angular velocity and ``pole`` the
    Earth's pole, all in the node's frame, where the piece's directions are constants (``pole`` None: ECI,
    for a point node, whose pieces sit at its centre). The parts are summed per unit density and
    multiplied by ρ once. ``distance(ρ)``: |r + ρ| where the connector has a cheaper expression for it
    (connectors.distance_from_centre). ``others``: node name → position components, for chord halves
    (point nodes, ECI).
    """
    env = p.environment
    position, velocity = piece_kinematics(piece, r, v, omega)
    wind = relative_wind(position, velocity, env.earth_rotation_rad_s, pole)
    cd = env.drag_coefficient
    terms = []
    if piece.fixed_area_m2 > 0.0:
        terms += point_drag_terms(wind, cd, piece.fixed_area_m2, ops)
    for radius, length, axis in piece.cylinders:
        terms += cylinder_drag_terms(wind, axis, cd, radius, length, ops)
    for diameter, length, direction in piece.tether_halves:
        terms += crossflow_drag_terms(wind, direction, cd, diameter, length, ops)
    force = force_from_terms(terms, wind, ops, lift) if terms else None
    for diameter, length, other in piece.chord_halves:
        chord = tuple(others[other][k] - position[k] for k in range(3))
        part = crossflow_drag_along_chord(wind, chord, cd, diameter, length, ops)
        force = part if force is None else force + part
    radius = norm(position, ops) if distance is None else distance(piece.local_position)
    return density_at_radius(radius, p.orbit.earth_radius_m, ops) * force


def _skew(u: np.ndarray) -> np.ndarray:
    """ũ with ũ x = u × x."""
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def _point_key(body: int, position) -> tuple:
    return (int(body), tuple(np.round(np.asarray(position, float), 9)))


def _native_gravity(scene) -> dict:
    """The builder's active ``ObjectConnectorGravity`` items by (body, local position): [(item, mass)]."""
    mbs, found = scene.mbs, {}
    for item in range(mbs.systemData.NumberOfObjects()):
        data = mbs.GetObject(item)
        if data["objectType"] != "ConnectorGravity" or not data["activeConnector"]:
            continue
        marker = mbs.GetMarker(data["markerNumbers"][1])
        if marker["markerType"] == "BodyPosition":
            key = _point_key(marker["bodyNumber"], marker["localPosition"])
        elif marker["markerType"] == "NodePosition":
            node = int(marker["nodeNumber"])
            body = next((n.body for n in scene.nodes if int(n.node) == node), None)
            if body is None:
                continue
            key = _point_key(body, np.zeros(3))
        else:
            continue
        found.setdefault(key, []).append((item, float(data["mass0"]) * float(data["mass1"])))
    return found


def install_environment(scene) -> None:
    """Add J2 and drag to ``scene`` as its parameters ask (nothing when both are off)."""
    p = scene.params
    env = p.environment
    if not (env.j2 or env.drag):
        return
    keep: list = []
    record = dict(j2_sets=[], drag_pieces=[], symbolic_functions=keep)
    if env.j2:
        mu, j2, radius = p.orbit.mu, env.j2_coefficient, env.j2_reference_radius_m
        natives = _native_gravity(scene)
        for node in scene.nodes:
            positions, masses = j2_points(node)
            record["j2_sets"].append((node.name, positions, masses))
            for position, mass in zip(positions, masses):
                items = natives.get(_point_key(node.body, position), [])
                # a native point-mass connector at the same point: switched off, and one symbolic connector
                # applies its field and J2 (the masses may differ: pieces.j2_points reweights)
                for item, _ in items:
                    scene.mbs.SetObjectParameter(item, "activeConnector", False)
                gravity_mass = sum(m for _, m in items)

                def force(r, v, gravity_mass=gravity_mass, j2_mass=float(mass)):
                    if gravity_mass == 0.0:
                        return j2_mass * j2_acceleration(r, mu, j2, radius, SYMBOLIC)
                    return gravity_and_j2_force(r, gravity_mass, j2_mass, mu, j2, radius, SYMBOLIC)
                add_position_force(scene, node, position, force, keep)
    if env.drag:
        from ..simulation import current_states
        pieces = drag_pieces(scene, current_states(scene, 0.0))
        record["drag_pieces"] = pieces
        chord_pieces = [piece for piece in pieces if piece.chord_halves]
        scene.results_attrs["drag_chord_halves"] = sum(len(piece.chord_halves) for piece in chord_pieces)
        for node in scene.nodes:
            mine = [piece for piece in pieces if piece.node_name == node.name and not piece.chord_halves]
            if mine:
                _add_node_drag(scene, node, mine, keep)
        if chord_pieces:
            _add_chord_drag(scene, chord_pieces, keep)
    scene.environment = record
    scene.extra_observables.append(environment_observables)


def _add_node_drag(scene, node, pieces: list[DragPiece], keep: list) -> None:
    """All drag on one node: a rigid node's pieces in one body-frame connector (force and moment about the
    node: lift [I; ρ̃]), in a frame turned so that a tether half lies along an axis where that makes the
    law shorter (pieces.aligned_frame); a point node's (fixed areas at its centre) in one ECI connector."""
    p = scene.params
    if node.kind == "rigid":
        frame, pieces = aligned_frame(pieces)
        lifts = [np.vstack([np.eye(3), _skew(np.asarray(piece.local_position, float))]) for piece in pieces]

        def law(r, v, omega, pole, distance):
            total = piece_drag_force(pieces[0], r, v, omega, pole, p, SYMBOLIC, lifts[0], distance)
            for piece, lift in zip(pieces[1:], lifts[1:]):
                total = total + piece_drag_force(piece, r, v, omega, pole, p, SYMBOLIC, lift, distance)
            return total
        add_body_frame_force(scene, node.body, law, keep, frame)
        return
    for piece in pieces:
        if piece.needs_attitude or piece.chord_halves or np.asarray(piece.local_position, float).any():
            raise ValueError(f"drag piece on point node {node.name!r} needs an attitude")   # pieces.py never makes one

        def law(r, v, piece=piece):
            return piece_drag_force(piece, r, v, None, None, p, SYMBOLIC, distance=lambda rho: distance_from_centre(r))
        add_position_force(scene, node, piece.local_position, law, keep)


def _add_chord_drag(scene, pieces: list[DragPiece], keep: list) -> None:
    """The point nodes whose pieces have chord halves: their drag in one ObjectGenericODE2 over them and
    the chords' other ends (connectors.add_nodes_force), ECI: piece_drag_force's formulas, evaluated for
    all these pieces at once with numpy arrays (a Python user function: one call per stage)."""
    p = scene.params
    env = p.environment
    names = list(dict.fromkeys([piece.node_name for piece in pieces]
                               + [other for piece in pieces for *_, other in piece.chord_halves]))
    if any(piece.cylinders or piece.tether_halves or piece.local_position.any() for piece in pieces):
        raise ValueError("a chord-half piece is at a point node's centre only")     # pieces.py never makes one
    own = [piece.node_name for piece in pieces]
    halves = [(k, d, length, other) for k, piece in enumerate(pieces) for d, length, other in piece.chord_halves]
    half_piece = np.array([k for k, *_ in halves])
    diameter, length = np.array([d for _, d, _, _ in halves]), np.array([ell for _, _, ell, _ in halves])
    area = np.array([piece.fixed_area_m2 for piece in pieces])

    def build_law(offsets, size):
        start = dict(zip(names, offsets))
        rows = np.arange(3)[:, None]
        own_index = rows + np.array([start[name] for name in own])                       # (3, pieces)
        other_index = rows + np.array([start[other] for *_, other in halves])            # (3, halves)

        def law(q, q_t):
            r, v = q[own_index], q_t[own_index]
            wind = np.stack(relative_wind(r, v, env.earth_rotation_rad_s))
            chord = q[other_index] - r[:, half_piece]
            parts = crossflow_drag_along_chord(wind[:, half_piece], chord, env.drag_coefficient, diameter, length)
            force = np.zeros_like(r)
            np.add.at(force.T, half_piece, parts.T)
            if area.any():
                force += force_from_terms(point_drag_terms(wind, env.drag_coefficient, area), wind)
            force *= density_at_radius(norm(r), p.orbit.earth_radius_m)
            out = np.zeros(size)
            out[own_index] = force
            return out
        return law
    add_nodes_force(scene, names, build_law, keep)


def environment_observables(states) -> dict[str, np.ndarray]:
    """E_grav_J2 (J2 on), P_drag, drag_force_max, density_com (drag on), at the samples of ``states``."""
    scene = states.scene
    p, record, env = scene.params, scene.environment, scene.params.environment
    out: dict[str, np.ndarray] = {}
    if env.j2:
        energy = np.zeros(len(states.t))
        for name, positions, masses in record["j2_sets"]:
            for position, mass in zip(positions, masses):
                r = states.point(name, position)
                energy += j2_potential_energy(r[:, 0], r[:, 1], r[:, 2], mass, p.orbit.mu, env.j2_coefficient,
                                              env.j2_reference_radius_m)
        out["E_grav_J2"] = energy
    if env.drag:
        power = np.zeros(len(states.t))
        largest = np.zeros(len(states.t))
        for piece in record["drag_pieces"]:
            name = piece.node_name
            R = states.rotation[name]
            # the node's state in its own frame, (3, n), where the solver's connector evaluates the force
            r, v = np.einsum("nji,nj->in", R, states.position[name]), np.einsum("nji,nj->in", R, states.velocity[name])
            omega, pole = states.omega_local[name].T, R[:, 2, :].T
            others = {other: states.position[other].T for *_, other in piece.chord_halves}   # point nodes: ECI
            force = piece_drag_force(piece, r, v, omega, pole, p, others=others)
            velocity = np.stack(piece_kinematics(piece, r, v, omega)[1])
            power += np.sum(force * velocity, axis=0)            # frame-independent: F·v of the piece's point
            largest = np.maximum(largest, np.sqrt(np.sum(force * force, axis=0)))
        masses = np.array([n.mass_kg for n in scene.nodes])
        r_com = sum(m * states.position[n.name] for m, n in zip(masses, scene.nodes)) / masses.sum()
        out["P_drag"] = power
        out["drag_force_max"] = largest
        out["density_com"] = exponential_density(np.linalg.norm(r_com, axis=1) - p.orbit.earth_radius_m)
    return out


__all__ = ["install_environment", "environment_observables", "piece_drag_force", "piece_kinematics"]
