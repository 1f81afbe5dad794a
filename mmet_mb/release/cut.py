"""The cut: every body of the tethered scene becomes a :class:`FreeBody` with its state at the release."""

from __future__ import annotations

import math

import numpy as np

from ..builders.free_flight import FreeBody
from ..gravity import cylinder_inertia, gravity_points
from ..observables import States
from ..scene import Scene


def release_bodies(scene: Scene, states: States) -> list[FreeBody]:
    """Every body of ``scene`` as a :class:`FreeBody` with its state at the (single) sample of ``states``.

    Inertia: a body alone at the origin of a rigid node keeps the node's inertia and gravity points;
    other cylinders get the solid-cylinder inertia of their mass, radius, length and axis; points are
    mass points. Massless bodies are returned with mass 0 (free_flight leaves them out).
    """
    out = []
    for b in scene.bodies:
        node = scene.node(b.node_name)
        on_node = [x for x in scene.bodies if x.node_name == b.node_name and x.mass_kg > 0.0]
        rotation = states.body_rotation(b.name)[0]
        common = dict(name=b.name, mass_kg=float(b.mass_kg), shape=b.shape,
                      position=states.body_position(b.name)[0].copy(), velocity=states.body_velocity(b.name)[0].copy(),
                      rotation=np.array(rotation), omega=states.omega_global(node.name)[0].copy(),
                      radius_m=float(b.radius_m), length_m=float(b.length_m), axis_local=np.asarray(b.axis_local, float))
        if node.kind == "rigid" and on_node == [b] and np.allclose(b.local_position, 0.0, atol=1e-12) \
                and math.isclose(node.mass_kg, b.mass_kg, rel_tol=1e-12):
            R = np.asarray(b.local_rotation, float)          # body frame → node frame
            inertia = R.T @ node.inertia_local @ R
            gravity_set = (node.gravity_points_local @ R, node.gravity_masses_kg.copy())
            out.append(FreeBody(**common, inertia_local=inertia, gravity_set=gravity_set))
        elif b.shape == "cylinder" and b.mass_kg > 0.0:
            inertia = cylinder_inertia(b.mass_kg, b.radius_m, b.length_m, b.axis_local)
            out.append(FreeBody(**common, inertia_local=inertia, gravity_set=gravity_points(b.mass_kg, inertia)))
        else:
            out.append(FreeBody(**common))
    return out
