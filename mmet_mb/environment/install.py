"""Install J2 and drag on a built scene, and the observables that report them.

``install_environment(scene)`` does nothing at all when both ``environment.j2`` and ``environment.drag``
are off (no item, no observable: results stay bit-identical). Otherwise it adds, after the builder:

* J2: one symbolic Cartesian connector per J2 point of every node (:mod:`.pieces`, :mod:`.connectors`).
  Where the builder's native point-mass connector pulls the same mass at the same point, that one is
  switched off (``activeConnector``) and the symbolic connector applies the point-mass field and J2
  together (one item instead of two; the point-mass part is the same formula, to round-off);
* drag: one symbolic connector per drag piece (a rigid connector when the piece needs the attitude);
* observables: ``E_grav_J2`` (J2 potential energy, J, an energy-audit term), ``P_drag`` (W),
  ``drag_force_max`` (largest drag force on one piece, N) and ``density_com`` (ρ at the centre of mass,
  kg/m³); the simulation integrates ``W_drag`` = ∫ P_drag dt (J) like the motor work.

The force laws below are the only ones: the connectors evaluate them symbolically, the observables
with numpy (:mod:`.ops`).
"""

from __future__ import annotations

import math

import numpy as np

from .atmosphere import density_at_radius, exponential_density
from .connectors import add_attitude_force, add_position_force
from .drag import crossflow_drag, cylinder_drag, point_drag, relative_wind
from .j2 import gravity_with_j2_acceleration, j2_acceleration, j2_potential_energy
from .ops import NUMPY, SYMBOLIC
from .pieces import DragPiece, drag_pieces, j2_points


def piece_drag_force(piece: DragPiece, r, v, rotate, p, ops=NUMPY):
    """Drag force on one piece at ECI position r and velocity v (component tuples), N, as an ``ops.vector``.

    ``rotate(u)`` maps a node-frame vector to ECI components (unused for pieces without attitude). The
    parts are summed per unit density and multiplied by ρ once (one density per piece, see ops).
    """
    env = p.environment
    wind = relative_wind(r, v, env.earth_rotation_rad_s)
    radius2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    altitude = ops.sqrt(radius2) - p.orbit.earth_radius_m
    cd = env.drag_coefficient
    parts = []
    if piece.fixed_area_m2 > 0.0:
        parts.append(point_drag(wind, 1.0, cd, piece.fixed_area_m2, ops))
    for radius, length, axis in piece.cylinders:
        parts.append(cylinder_drag(wind, rotate(axis), 1.0, cd, radius, length, ops))
    for diameter, length, direction in piece.tether_halves:
        parts.append(crossflow_drag(wind, rotate(direction), 1.0, cd, diameter, length, ops))
    total = parts[0]
    for part in parts[1:]:
        total = total + part
    return density_at_radius(altitude, radius2, p.orbit.earth_radius_m, ops) * total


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
                if items and math.isclose(sum(m for _, m in items), mass, rel_tol=1e-12):
                    # the same mass at the same point: one symbolic connector for the point-mass field and J2
                    for item, _ in items:
                        scene.mbs.SetObjectParameter(item, "activeConnector", False)
                    law = gravity_with_j2_acceleration
                else:
                    law = j2_acceleration
                def force(r, v, m=float(mass), law=law):
                    return m * law(r[0], r[1], r[2], mu, j2, radius, SYMBOLIC)
                add_position_force(scene, node.body, position, force, keep)
    if env.drag:
        from ..simulation import current_states
        pieces, left_out = drag_pieces(scene, current_states(scene, 0.0))
        record["drag_pieces"] = pieces
        scene.results_attrs["drag_tether_halves_left_out"] = left_out
        for piece in pieces:
            node = scene.node(piece.node_name)
            if piece.needs_attitude:
                law = (lambda r, v, rotate, piece=piece: piece_drag_force(piece, r, v, rotate, p, SYMBOLIC))
                add_attitude_force(scene, node.body, piece.local_position, law, keep)
            else:
                law = (lambda r, v, piece=piece: piece_drag_force(piece, r, v, None, p, SYMBOLIC))
                add_position_force(scene, node.body, piece.local_position, law, keep)
    scene.environment = record
    scene.extra_observables.append(environment_observables)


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
            r = states.point(piece.node_name, piece.local_position)
            v = states.point_velocity(piece.node_name, piece.local_position)
            R = states.rotation[piece.node_name]
            force = piece_drag_force(piece, tuple(r.T), tuple(v.T), lambda u: tuple((R @ u).T), p).T
            power += np.einsum("ni,ni->n", force, v)
            largest = np.maximum(largest, np.linalg.norm(force, axis=1))
        masses = np.array([n.mass_kg for n in scene.nodes])
        r_com = sum(m * states.position[n.name] for m, n in zip(masses, scene.nodes)) / masses.sum()
        out["P_drag"] = power
        out["drag_force_max"] = largest
        out["density_com"] = exponential_density(np.linalg.norm(r_com, axis=1) - p.orbit.earth_radius_m)
    return out


__all__ = ["install_environment", "environment_observables", "piece_drag_force"]
