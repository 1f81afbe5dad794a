"""Free flight after a payload release: every body on its own under central gravity, nothing joining them.

When both tether sub-spans are cut, the payloads, the motor facility (rotor, and stator in stator mode)
and every tether mass point move independently. Each becomes its own Exudyn item, started with the
state it had at the cut:

* a body that was alone on a rigid node at the node's origin (a stator, or a payload of a flexible
  model) keeps that node's inertia and gravity points exactly;
* any other cylinder becomes a rigid body (Lie-group rotation-vector node) with the solid-cylinder
  inertia of its mass, radius, length and axis, and seven gravity points (gravity-gradient torque to
  quadrupole order, as everywhere in mmet_mb);
* a point body becomes a mass point (its own gravity point: exact);
* massless bodies (the dumbbell's hub marker) have nothing to fly and are left out.

No motor, no tether, no connectors between bodies: the scene has no ψ, so the observables of docs/model.md
that need a tether (``psi``, ``alpha``, …) are absent.

Surface check: ``simulate`` stops a run when a body goes below the Earth's surface. After a release
a payload's impact is an outcome, not a failure, so the free-flight scene turns that stop off
(``scene.stop_below_surface``) and :mod:`mmet_mb.release` reports each body's surface crossings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..gravity import gravity_points
from ..parameters import Parameters
from ..scene import BodyRecord, InitialFrame, Scene
from .common import add_point_node, add_rigid_node, new_scene

# RK44 on Kepler orbits with perigee ≥ 6.5e6 m: at h = 5 s a payload's specific energy and angular
# momentum drift ≤ 2e-12 relative per orbit (measured in tests/test_release.py, bound 1e-9).
FREE_FLIGHT_MAX_STEP_S = 5.0


@dataclass
class FreeBody:
    """One body's mass properties and state at the release, all in ECI (SI units)."""

    name: str
    mass_kg: float
    shape: str                        # "cylinder" | "point"
    position: np.ndarray              # (3,) CoM, m
    velocity: np.ndarray              # (3,) CoM velocity, m/s
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))    # (3, 3) body frame → ECI
    omega: np.ndarray = field(default_factory=lambda: np.zeros(3))     # (3,) angular velocity, ECI, rad/s
    inertia_local: np.ndarray | None = None   # (3, 3) about the CoM in the body frame; None: a point
    gravity_set: tuple | None = None          # (positions (k, 3) body frame, masses (k,)); None: derived
    radius_m: float = 0.0
    length_m: float = 0.0
    axis_local: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))

    @property
    def rigid(self) -> bool:
        return self.inertia_local is not None


def free_flight(p: Parameters, bodies: list[FreeBody], model: str = "free_flight") -> Scene:
    """A scene of independent bodies under central gravity, started from their release states."""
    scene = new_scene(model, free_flight.__doc__ or "", p)
    scene.description = "free flight of the released bodies under central gravity (no tether, no motor)"
    normal = np.array([0.0, 0.0, 1.0])
    flying = [b for b in bodies if b.mass_kg > 0.0]
    if not flying:
        raise ValueError("free_flight needs at least one body with mass")
    for b in flying:
        frame = InitialFrame(np.asarray(b.position, float), np.asarray(b.velocity, float),
                             np.asarray(b.rotation, float), np.asarray(b.omega, float), normal)
        if b.rigid:
            gravity_set = b.gravity_set if b.gravity_set is not None else gravity_points(b.mass_kg, b.inertia_local)
            add_rigid_node(scene, b.name, frame, np.zeros(3), np.eye(3), b.mass_kg, b.inertia_local, gravity_set)
        else:
            add_point_node(scene, b.name, frame, np.zeros(3), b.mass_kg)
        scene.bodies.append(BodyRecord(b.name, b.name, np.zeros(3), np.eye(3), b.mass_kg, b.shape, b.radius_m,
                                       b.length_m, np.asarray(b.axis_local, float).copy()))
    scene.hub = flying[0].name
    scene.payloads = ()           # no tether: no ψ, α, γ
    scene.default_max_step_s = FREE_FLIGHT_MAX_STEP_S
    scene.stop_below_surface = False   # an impact is reported by release.py, not a failure (module doc)
    return scene
