"""Assembling one flexible MMET scene: bodies, connectors, the motor, then what the run observes.

Reads like the physical description: the rotor, tether mass points and payloads in their pre-stretched
state (:mod:`.bodies`); the axial spring-dampers on the commanded length, then either the root clamp
with bending and twist (pendular models) or the straight line with attitude holds (axial models)
(:mod:`.connectors`); the motor torque; and the observables, energy terms, step integrals and default
step (:mod:`.observables`, :mod:`.energy`, :mod:`.modes`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import exudyn as exu

from ...errors import ParameterError
from ...parameters import Parameters
from ...scene import BodyRecord, Scene
from ..common import add_motor, initial_frame, new_scene
from .bodies import TetherBodies, add_bodies, unstretched_spin_inertia
from .checks import check_mass_points, check_step
from .command import LengthCommand
from .connectors import Connectors
from .energy import StepIntegrals, elastic_energy
from .layout import Z, Freedoms, TetherLayout
from .modes import NUMERICAL_MODE_RAD_S, default_step
from .observables import StressMonitor, TetherObservables


def flexible_builder(model: str, freedoms: Freedoms, description: str):
    """The builder ``fn(params, torque_function=None, length_command=None, cuts=None) -> Scene`` of one flexible
    model (``cuts``: broken sub-spans, see :func:`build_tethered_mmet`)."""
    def builder(p: Parameters, torque_function=None, length_command=None, cuts=None) -> Scene:
        return build_tethered_mmet(model, description, p, freedoms, torque_function=torque_function,
                                   length_command=length_command, cuts=cuts)
    builder.__name__ = builder.__qualname__ = model
    builder.__doc__ = description
    return builder


def build_tethered_mmet(model: str, description: str, p: Parameters, freedoms: Freedoms, *,
                        torque_function=None, length_command=None, cuts: dict | None = None) -> Scene:
    """Assemble a flexible MMET: bodies, then connectors, then the motor, then observables.

    ``cuts`` {sub-span: segment (1 = at the rim)}: the scene after a break (mmet_mb.release.breaks): the same
    bodies, without the broken segment and what tied the bodies outboard of it to the rotor's side."""
    scene = new_scene(model, description, p)
    if not freedoms.pendular and p.tether.root_stiffness_Nm_rad <= 0.0:
        raise ParameterError("tether.root_stiffness_Nm_rad must be > 0 for the axial models "
                             "(it is what holds the rotor's attitude to the tether line)")
    frame = initial_frame(p)
    scene.initial_frame = frame
    layout = TetherLayout(p, freedoms, cuts)
    check_mass_points(p, layout.point_masses, model)
    command = LengthCommand(layout.L0, length_command)
    scene.length_command = command
    initial_torque = p.motor.torque_Nm if torque_function is None else float(torque_function(0.0, 0.0))
    bodies = add_bodies(scene, layout, frame, command.initial_value(), initial_torque)

    connectors = Connectors(scene, layout, bodies, command)
    connectors.add_axial_springs()
    if freedoms.pendular:
        connectors.add_root_clamps()
        connectors.add_segment_frames()
    else:
        connectors.add_straight_line()
        connectors.add_attitude_holds()
    scene.keep_alive.extend(connectors.keep)

    _add_motor(scene, layout, bodies, frame, torque_function)

    integrals = StepIntegrals(scene, layout, command)
    monitor = StressMonitor(scene)
    scene.add_stateful("length_command", command)
    scene.add_stateful("tether_step_integrals", integrals)
    scene.add_stateful("stress_monitor", monitor)
    scene.stop_checks.append(monitor.stop)
    scene.extra_observables.append(TetherObservables(scene, layout, command, integrals, monitor))
    scene.elastic_energy_terms.append(lambda states: elastic_energy(layout, command, states))
    scene.default_max_step_s, modes = default_step(layout, bodies, connectors.numerical_modes)
    check_step(p, scene.default_max_step_s, modes)
    # The explicit solver's mass-matrix solve per stage: sparse rather than one dense LU of the whole
    # system, whose cost grows ∝ n³ with the chain; per body (rigid bodies and mass points, no
    # constraints) where Exudyn can, i.e. without the straight-line element of the axial models.
    scene.solver_options["linearSolver.solverType"] = exu.LinearSolverType.EigenSparse
    if freedoms.pendular:
        scene.solver_options["timeIntegration.explicit.computeMassMatrixInversePerBody"] = True
    spin_inertia = unstretched_spin_inertia(layout, bodies)
    scene.results_attrs.update({
        "rotor_added_inertia_kgm2": float(bodies.rotor_added_J[2, 2]),
        "rotor_added_inertia_fraction": float(bodies.rotor_added_J[2, 2] / spin_inertia),
        "numerical_mode_rad_s": NUMERICAL_MODE_RAD_S,
        "initial_state": "pre-stretched to the static spin tension",
    })
    return scene


def _add_motor(scene: Scene, layout: TetherLayout, bodies: TetherBodies, frame, torque_function) -> None:
    """The motor (common.add_motor). The stator's inertia is the ratio times the rotating assembly's
    unstretched spin inertia, as the rigid models use their body's, so the rotor record passed carries it."""
    rotor = scene.node("rotor")
    proxy = replace(rotor, inertia_local=np.diag([bodies.rotor_physical_J[0, 0], rotor.inertia_local[1, 1],
                                                  unstretched_spin_inertia(layout, bodies)]))
    add_motor(scene, proxy, frame, torque_function)
    if layout.stator_mode:
        p = scene.params
        scene.bodies.append(BodyRecord("stator", "stator", np.zeros(3), np.eye(3), scene.node("stator").mass_kg,
                                       "cylinder", p.motor.radius_m, 0.5 * p.motor.length_m, Z.copy()))
