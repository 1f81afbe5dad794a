"""A built scene: the Exudyn system plus what the rest of mmet_mb needs to simulate and observe it.

Builders fill a :class:`Scene`; users may add their own Exudyn items to ``scene.mbs`` before
``simulate``. Node records say how to read each node's state from the system coordinate vectors;
body records are the physical bodies a user sees (a rigid model has one node carrying three bodies).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .parameters import Parameters


@dataclass(frozen=True)
class InitialFrame:
    """Where the system starts: CoM state on the Kepler orbit and the tether frame.

    ``rotation`` has columns (x, y, z): x along the tether (hub → payload 1), z the spin axis.
    ``omega`` is the inertial angular velocity of the rigidly spinning system, rad/s.
    """

    r_com: np.ndarray
    v_com: np.ndarray
    rotation: np.ndarray
    omega: np.ndarray
    orbit_normal: np.ndarray

    def position_of(self, local) -> np.ndarray:
        return self.r_com + self.rotation @ np.asarray(local, float)

    def velocity_of(self, local) -> np.ndarray:
        return self.v_com + np.cross(self.omega, self.rotation @ np.asarray(local, float))


@dataclass
class NodeRecord:
    """One Exudyn node (rigid body or mass point) with its mass properties and gravity points."""

    name: str
    node: int
    body: int
    kind: str                      # "rigid" (RotVecLG node) or "point"
    mass_kg: float
    inertia_local: np.ndarray      # (3, 3) about the CoM, body frame, kg m^2 (zeros for a point)
    gravity_points_local: np.ndarray  # (k, 3) body frame, m
    gravity_masses_kg: np.ndarray     # (k,)
    reference: np.ndarray = field(default_factory=lambda: np.zeros(6))  # reference coordinates
    ode2_index: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # filled at assembly


@dataclass
class BodyRecord:
    """A physical body: a cylinder or a point, fixed in a node's frame."""

    name: str
    node_name: str
    local_position: np.ndarray     # (3,) CoM in the node frame, m
    local_rotation: np.ndarray     # (3, 3) body frame → node frame
    mass_kg: float
    shape: str = "point"           # "cylinder" | "point"
    radius_m: float = 0.0
    length_m: float = 0.0
    axis_local: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))


@dataclass
class TetherPoint:
    """A point of the tether polyline, fixed in a node's frame."""

    name: str
    node_name: str
    local_position: np.ndarray
    subspan: int


@dataclass
class MotorRecord:
    """How the motor torque acts. ``torque(t, omega_rel)`` returns N m; ``constant_torque_Nm`` when constant."""

    reaction: str                  # "external" or "stator"
    rotor: str                     # node name
    stator: str | None
    torque: Callable[[float, float], float]
    constant_torque_Nm: float | None


@dataclass
class Scene:
    model: str
    description: str
    params: Parameters
    SC: object
    mbs: object
    earth_marker: int
    nodes: list[NodeRecord] = field(default_factory=list)
    bodies: list[BodyRecord] = field(default_factory=list)
    tether_points: list[TetherPoint] = field(default_factory=list)
    hub: str = "motor"             # body whose centre is the tether axis origin
    payloads: tuple[str, str] = ("payload1", "payload2")
    spin_node: str = ""            # node whose local z is the spin axis
    motor: MotorRecord | None = None
    # Where the system started: the CoM on its orbit and the tether frame (builders/common.initial_frame).
    initial_frame: InitialFrame | None = None
    default_max_step_s: float = 5.0
    # Extra observables a builder provides: fn(states) -> dict of (n,) arrays (see observables.py).
    extra_observables: list[Callable] = field(default_factory=list)
    # Per-step hooks called from the pre-step function: fn(mbs, t) (controllers, length commands).
    prestep_hooks: list[Callable] = field(default_factory=list)
    # Elastic energies a builder adds: fn(states) -> (n,) J; summed into E_elastic.
    elastic_energy_terms: list[Callable] = field(default_factory=list)
    bearing: dict | None = None
    # Stop the run when any body goes below the Earth's surface (off for free flight after a release,
    # where a payload's impact is an outcome that release.py reports, not a failure).
    stop_below_surface: bool = True
    # Spin-up control (control/loop.py): the tracking reference and, when running, the controller.
    control_reference: object | None = None
    controller: object | None = None
    # Commanded unstretched tether length (flexible models): see builders/tether.py, LengthCommand.
    length_command: object | None = None
    # Extra attributes a builder's observables put into the results (e.g. stress_warning).
    results_attrs: dict = field(default_factory=dict)
    # J2 and drag items installed on the scene (mmet_mb.environment.install); None when both are off.
    environment: dict | None = None
    assembled: bool = False
    # Python objects Exudyn calls back into (symbolic user functions, force elements): kept alive here.
    keep_alive: list = field(default_factory=list)

    def node(self, name: str) -> NodeRecord:
        for n in self.nodes:
            if n.name == name:
                return n
        raise KeyError(name)

    def body(self, name: str) -> BodyRecord:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    def set_length_command(self, L_m: float, rate_m_s: float = 0.0, t_s: float | None = None) -> None:
        """Set the commanded unstretched sub-span length L(t) = L_m + rate_m_s·(t − t_s), m (from a pre-step hook).

        ``t_s`` defaults to the time of the state the current pre-step hook sees. Only models with an
        elastic tether have a length command (see mmet_mb/builders/tether.py).
        """
        if self.length_command is None:
            from .errors import ParameterError
            raise ParameterError(f"model {self.model} has no commanded tether length")
        self.length_command.set(L_m, rate_m_s, t_s)

    @property
    def total_mass_kg(self) -> float:
        return float(sum(n.mass_kg for n in self.nodes))

    def assemble(self) -> None:
        """``mbs.Assemble()`` and look up each node's coordinate indices (idempotent)."""
        self.mbs.Assemble()
        for n in self.nodes:
            n.ode2_index = np.asarray(self.mbs.systemData.GetNodeLTGODE2(n.node), int)
            n.reference = np.asarray(self.mbs.GetNode(n.node)["referenceCoordinates"], float)
        self.assembled = True
