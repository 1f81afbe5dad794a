"""A built scene: the Exudyn system plus what the rest of mmet_mb needs to simulate and observe it.

Builders fill a :class:`Scene`; users may add their own Exudyn items to ``scene.mbs`` before
``simulate``. Node records say how to read each node's state from the system coordinate vectors;
body records are the physical bodies a user sees (a rigid model has one node carrying three bodies).

The parts a scene carries besides the Exudyn system are typed by three protocols:

* :class:`PreStepHook` — called at the start of every step (controllers, step recorders), held by
  name in ``scene.hooks`` and run in the order they were added; none may depend on another having
  run first: the clock they share (the length command's) is advanced by :meth:`Scene.pre_step`
  before any of them;
* :class:`Stateful` — Python-side state a checkpoint must carry (``get_state``/``set_state``), held by
  name in ``scene.stateful`` and saved and restored by that name;
* :class:`ObservableProvider` — more observables from the sampled states (``scene.extra_observables``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol, runtime_checkable

import exudyn as exu
import numpy as np

from .parameters import Parameters


@runtime_checkable
class PreStepHook(Protocol):
    """Called at the start of every integration step: the state is at ``t_s``, the coming step ends at
    ``t_end_s`` (both s). Hooks may read the system (``mbs.systemData``) and set the length command."""

    def __call__(self, mbs, t_s: float, t_end_s: float) -> None: ...


@runtime_checkable
class Stateful(Protocol):
    """A part with Python-side state that a checkpoint carries: ``get_state()`` returns picklable data that
    ``set_state`` puts back exactly (a resumed run then equals the uninterrupted one bit for bit)."""

    def get_state(self) -> object: ...

    def set_state(self, state) -> None: ...


class ObservableProvider(Protocol):
    """More observables from the sampled states (an observables.States): a dict of (n,) arrays."""

    def __call__(self, states) -> dict[str, np.ndarray]: ...


class ElasticEnergyTerm(Protocol):
    """An elastic energy at the sampled states (an observables.States), (n,) J; summed into ``E_elastic``."""

    def __call__(self, states) -> np.ndarray: ...


class CommandedLength(Stateful, Protocol):
    """The commanded unstretched sub-span length of the elastic-tether models (builders/tether/command.py)."""

    L0_m: float
    state_time: float            # s: the time of the state the pre-step hooks see

    def advance(self, t_state_s: float, step_s: float) -> None: ...

    def set(self, L_m: float, rate_m_s: float = 0.0, t_s: float | None = None) -> None: ...

    def sampled(self, t: np.ndarray, side: str = "right") -> tuple[np.ndarray, np.ndarray]: ...


class ControlReference(ObservableProvider, Protocol):
    """The spin-up tracking reference ψ_ref(t) (control/loop.py); as an observable it gives e and ec."""

    I_nom: float                 # kg m²: the spin inertia in τ/I_nom

    def psi_ref(self, t): ...

    def psi_ref_dot(self, t): ...


class Controller(PreStepHook, Stateful, Protocol):
    """A running spin-up controller (control/loop.py): a pre-step hook with checkpointed state and a log."""

    log: dict[str, list]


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


@dataclass(frozen=True)
class Stop:
    """A stop check's verdict on a chunk: end the run at its sample ``index`` (kept), with this status."""

    index: int                     # row of the chunk's samples: the last one kept
    status: str                    # e.g. "overstressed"
    reason: str                    # one line
    attrs: dict = field(default_factory=dict)   # into the results' attributes


@dataclass(frozen=True)
class StepRecord:
    """The state at the start of every step of the chunk being integrated and, last, at its end, with
    the steps' start times (mmet_mb.chunks.Recorder fills ``Scene.steps`` when ``Scene.record_steps``)."""

    t_start: np.ndarray            # (k,) s: each step's start
    q: np.ndarray                  # (k + 1, n) ODE2 coordinates at each step's start, then at the chunk's end
    q_t: np.ndarray                # (k + 1, n) their rates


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
    # Run the checks, observables and progress once per this many samples (whole chunks, at least one;
    # 0: after every chunk). For models whose chunk integrates in about the time its checks take.
    check_samples: int = 0
    # Exudyn SimulationSettings the builder chooses for its system, by dotted path
    # (e.g. {"linearSolver.solverType": exu.LinearSolverType.EigenSparse}); applied to every chunk's solve.
    solver_options: dict = field(default_factory=dict)
    # More observables (builders, the tracking reference, the controller, release summaries).
    extra_observables: list[ObservableProvider] = field(default_factory=list)
    # Pre-step hooks by name, run in insertion order after the clock has advanced (add_hook, pre_step).
    hooks: dict[str, PreStepHook] = field(default_factory=dict)
    # A part that integrates over every step (the tether's energy integrals) sets record_steps: the recorder
    # then keeps the state at every step's start, not only at the samples, in ``steps`` (one copy per step
    # serves the samples and the step integrals; no per-step hook).
    record_steps: bool = False
    steps: StepRecord | None = None
    # Parts whose Python-side state checkpoints carry, by name (add_stateful).
    stateful: dict[str, Stateful] = field(default_factory=dict)
    # Elastic energies a builder adds; summed into E_elastic.
    elastic_energy_terms: list[ElasticEnergyTerm] = field(default_factory=list)
    bearing: dict | None = None
    # Stop the run when any body goes below the Earth's surface (off for free flight after a release,
    # where a payload's impact is an outcome that release.py reports, not a failure).
    stop_below_surface: bool = True
    # Spin-up control (control/loop.py): the tracking reference and, when running, the controller.
    control_reference: ControlReference | None = None
    controller: Controller | None = None
    # Commanded unstretched tether length (flexible models): see builders/tether/command.py.
    length_command: CommandedLength | None = None
    # Checks ``check(states, observables) -> Stop | None`` on every chunk's samples; the first to return a
    # Stop ends the run there (simulation.py). E.g. the tether's strength (builders/tether/observables.py).
    stop_checks: list = field(default_factory=list)
    # Extra attributes a builder's observables put into the results (e.g. stress_warning).
    results_attrs: dict = field(default_factory=dict)
    # J2 and drag items installed on the scene (mmet_mb.environment.install); None when both are off.
    environment: dict | None = None
    assembled: bool = False
    # Python objects Exudyn calls back into (symbolic user functions, force elements): kept alive here.
    keep_alive: list = field(default_factory=list)
    # (q, q̇) read for the hooks of the present step (step_coordinates): () until read, None outside pre_step.
    _step_coordinates: tuple | None = field(default=None, repr=False, compare=False)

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

    def add_hook(self, name: str, hook: PreStepHook) -> None:
        """Run ``hook(mbs, t_s, t_end_s)`` at the start of every step, under a name no other hook has."""
        if name in self.hooks:
            raise ValueError(f"scene {self.model} already has a pre-step hook named {name!r}")
        self.hooks[name] = hook

    def add_stateful(self, name: str, part: Stateful) -> None:
        """Carry ``part``'s ``get_state()`` in checkpoints under ``name`` (restored by that name)."""
        if name in self.stateful:
            raise ValueError(f"scene {self.model} already has a stateful part named {name!r}")
        self.stateful[name] = part

    def restore_state(self, system_state, parts: dict) -> None:
        """Make ``system_state`` (from ``GetSystemState()``) the initial and the current configuration and
        give each stateful part its saved state by name: the next solve continues from exactly these numbers."""
        for configuration in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            self.mbs.systemData.SetSystemState(system_state, configuration=configuration)
        for name, state in parts.items():
            self.stateful[name].set_state(state)

    def pre_step(self, mbs, t_end_s: float, step_s: float | None = None, coordinates: tuple = ()) -> float:
        """What the simulation does at every step's start: advance the clock, then run the hooks.

        Exudyn calls its pre-step function with the *end* time of the coming step while the state is
        still at its start; the state time is therefore t_end_s − h, with h the solver's current step
        (``step_s``: looked up from the solver when not given). ``coordinates``: (q, q̇) of this state
        when the caller has copied them already (the recorder), for :meth:`step_coordinates`.
        Returns the state time t_end_s − h, s.
        """
        h = mbs.sys["dynamicSolver"].it.currentStepSize if step_s is None else step_s
        t_s = t_end_s - h
        if self.length_command is not None:
            self.length_command.advance(t_s, h)
        if self.hooks:
            self._step_coordinates = coordinates
            for hook in self.hooks.values():
                hook(mbs, t_s, t_end_s)
            self._step_coordinates = None
        return t_s

    def step_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇), the system's ODE2 coordinates and velocities (without reference values), of the state
        the pre-step hooks see: the recorder's copy of this step, or read from Exudyn once per step and
        shared by the hooks (the controller needs them at nearly every step; the two copies cost
        ~1.4 µs). Read only; outside a pre-step, read afresh at each call."""
        coordinates = self._step_coordinates
        if coordinates:
            return coordinates
        data = self.mbs.systemData
        read = (data.GetODE2Coordinates(), data.GetODE2Coordinates_t())
        if coordinates is not None:
            self._step_coordinates = read
        return read

    def set_length_command(self, L_m: float, rate_m_s: float = 0.0, t_s: float | None = None) -> None:
        """Set the commanded unstretched sub-span length L(t) = L_m + rate_m_s·(t − t_s), m (from a pre-step hook).

        ``t_s`` defaults to the time of the state the current pre-step hook sees. Only models with an
        elastic tether have a length command (see mmet_mb/builders/tether/command.py).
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
