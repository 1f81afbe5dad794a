"""A single point mass on the Kepler orbit: the reference the orbit integration is checked against."""

from __future__ import annotations

import numpy as np

from ..parameters import Parameters
from ..scene import BodyRecord, Scene
from .common import add_point_node, initial_frame, new_scene


def point_mass(p: Parameters, torque_function=None) -> Scene:
    """One payload-mass point under central gravity, started on the parameters' Kepler orbit."""
    scene = new_scene("point_mass", point_mass.__doc__, p)
    frame = initial_frame(p)
    scene.initial_frame = frame
    add_point_node(scene, "payload1", frame, np.zeros(3), p.payload.mass_kg)
    scene.bodies.append(BodyRecord("payload1", "payload1", np.zeros(3), np.eye(3), p.payload.mass_kg))
    scene.hub = "payload1"
    scene.payloads = ()
    # RK44 at ≈ 10 s (T/800): Kepler error 8 cm over Tn = 4.01; ψ changes 3e-7 rad when halved.
    scene.default_max_step_s = 10.0
    return scene
