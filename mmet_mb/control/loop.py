"""The spin-up control loop inside the Exudyn simulation (docs/model.md, thesis ch. 8–9): reference, error, reel, hold.

A :class:`SpinUpController` is a pre-step hook. At each control instant t_k = k·Δt_c (or every step when
``control.period_s = 0``) it measures the inertial spin angle ψ_in and rate of the tether line
(hub → payload 1, projected on the orbital plane), forms

    e = ψ_ref(t) − ψ_in,   ec = ψ̇_ref(t) − ψ̇_in,   ψ_ref = ψ_in(0) + ω0·t + ½·κ·(τ/I_nom)·t²,

asks the control law (β-weighted FLC / SkyhookSMC, :class:`~mmet_mb.control.fsmc.HybridFSMC`) for a
length change ΔL (bounded by ±fraction·L0), and drives the reel towards L0 + ΔL at a rate limited to
``rate_limit_m_s``, holding that rate until the next instant (zero-order hold). The commanded length is
set through ``scene.set_length_command`` (builders/tether/command.py). The instant's arithmetic, from
the gather of the coordinates to the rate limit, is one numba kernel (control/kernels.py, ``instant``),
which runs the laws' own kernels; numba is imported when a controller is built, never otherwise.

:class:`TrackingReference` is the same reference as an observable (``e``, ``ec`` on the results grid),
installed for every model with a motor so the uncontrolled baseline has a tracking error too.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from ..observables import plane_angle_and_rate
from ..orbit import perifocal_to_eci
from ..parameters import ControlParams
from ..simulation import current_states
from .flc import FuzzyController
from .fsmc import HybridFSMC
from .smc import SkyhookSMC

LAW_BETA = {"flc": 1.0, "smc": 0.0}


class TrackingReference:
    """ψ_ref(t) of docs/model.md from the scene's initial state; also an observable giving e and ec."""

    def __init__(self, scene, kappa: float, offset_rad: float = 0.0):
        p = scene.params
        self.scene = scene
        rot = perifocal_to_eci(p.orbit.inclination_rad, p.orbit.raan_rad, p.orbit.arg_perigee_rad)
        self.P, self.Q, self.normal = rot[:, 0], rot[:, 1], rot[:, 2]
        states = current_states(scene, 0.0)
        psi_in, omega0 = self.measure_states(states)
        self.psi_in0, self.omega0 = float(psi_in[0]) + offset_rad, float(omega0[0])
        self.I_nom = initial_spin_inertia(states, self.normal)
        tau = scene.motor.constant_torque_Nm if scene.motor and scene.motor.constant_torque_Nm is not None else 0.0
        self.spin_acceleration = kappa * tau / self.I_nom   # rad/s²

    def at(self, t):
        """(ψ_ref, ψ̇_ref) at t (s; a float or an array), rad and rad/s: one call for the control instant."""
        return (self.psi_in0 + self.omega0 * t + 0.5 * self.spin_acceleration * t * t,
                self.omega0 + self.spin_acceleration * t)

    def psi_ref(self, t):
        return self.at(t)[0]

    def psi_ref_dot(self, t):
        return self.at(t)[1]

    def measure_states(self, states):
        """Inertial spin angle (wrapped) and rate of the hub → payload 1 line at the samples of ``states``."""
        hub, payload = self.scene.hub, self.scene.payloads[0]
        d = states.body_position(payload) - states.body_position(hub)
        d_dot = states.body_velocity(payload) - states.body_velocity(hub)
        return plane_angle_and_rate(d, d_dot, self.P, self.Q, self.normal)

    def __call__(self, states) -> dict:
        """Observable: e (wrapped here; unwrapped over the run with the other angles) and ec."""
        psi_in, rate = self.measure_states(states)
        e = np.angle(np.exp(1j * (self.psi_ref(states.t) - psi_in)))
        return {"e": e, "ec": self.psi_ref_dot(states.t) - rate}


def initial_spin_inertia(states, axis) -> float:
    """Spin inertia of the built scene in its first sampled state about ``axis`` through the hub, kg m²:
    Σ m·(distance from the axis)² + each node's own inertia about it.

    I_nom of the tracking reference. Unlike the flexible builders' unstretched spin inertia (which
    sizes the stator) it is measured on the scene as built: pre-stretched tether, every node (a stator
    too), the rotor's mass-scaled inertia.
    """
    scene = states.scene
    hub = states.body_position(scene.hub)[0]
    total = 0.0
    for n in scene.nodes:
        arm = np.cross(states.position[n.name][0] - hub, axis)
        R = states.rotation[n.name][0]
        total += n.mass_kg * float(arm @ arm) + float(axis @ R @ n.inertia_local @ R.T @ axis)
    return total


def make_law(control: ControlParams, axial_stiffness_N_m: float) -> HybridFSMC:
    """The β-weighted law: β = 1 for flc, 0 for smc, control.beta for fsmc."""
    beta = LAW_BETA.get(control.controller, control.beta)
    flc = FuzzyController(K_e=control.K_e, K_ec=control.K_ec, K_u=control.K_u)
    smc = SkyhookSMC(lam=control.smc_lambda, phi=control.smc_phi, K=control.smc_K, c0=control.skyhook_c0,
                     k_axial=axial_stiffness_N_m, dt=control.period_s or 1.0)
    return HybridFSMC(flc, smc, beta)


class SpinUpController:
    """Pre-step hook running the control law with zero-order hold; keeps a log of every control instant."""

    LOG_FIELDS = ("t", "e", "ec", "u_ctrl", "s", "V", "V_dot", "L_cmd", "reel_rate")

    def __init__(self, scene, reference: TrackingReference, control: ControlParams):
        if scene.length_command is None:
            raise ParameterError(f"control.controller = {control.controller} needs a model with a commanded "
                                 f"tether length (massless_* or discrete_*), not {scene.model}")
        p = scene.params
        self.scene, self.reference, self.control = scene, reference, control
        self.law = make_law(control, p.tether.axial_stiffness_N_m)
        self.L0 = p.tether.length_m
        self.dL_max = control.length_bound_fraction * self.L0
        if not scene.assembled:
            scene.assemble()
        # The hub's and the two payloads' positions are their nodes' (every model with a commanded length):
        # one gather of their coordinates per instant, hub first.
        if len(scene.payloads) != 2:
            raise ParameterError(f"control.controller = {control.controller} needs a model with two payloads, "
                                 f"not {scene.model} ({len(scene.payloads)})")
        nodes = []
        for name in (scene.hub, *scene.payloads):
            body = scene.body(name)
            if np.any(body.local_position):
                raise ParameterError(f"control.controller = {control.controller} needs the hub and payloads at "
                                     f"their nodes' centres; {name} of {scene.model} is off its node's centre")
            nodes.append(scene.node(body.node_name))
        self._index = np.concatenate([node.ode2_index[:3] for node in nodes])
        self._reference = np.concatenate([node.reference[:3] for node in nodes])
        self.command = scene.length_command
        self._axes = tuple(float(x) for axis in (reference.P, reference.Q, reference.normal) for x in axis)
        # The instant runs as one numba kernel (control/kernels.py) on one float64 store: its state (error,
        # hold, the SMC's previous s), the reel's limits, the law's numbers and the measurement's geometry.
        from . import kernels              # imports numba: only a controlled run gets here
        self._kernels, self._instant = kernels, kernels.instant
        self._table = self.law.flc._table
        self._store = np.zeros(kernels.STORE_SIZE)
        self._store[kernels.GEOMETRY:] = (*self._reference, *self._axes)
        self.reset()

    def _load_law(self) -> None:
        """Copy the law's numbers and the SMC's memory into the store (the kernel reads them there): at
        the start and after a checkpoint is restored. The law's gains are read here, not at every instant."""
        k, law, store = self._kernels, self.law, self._store
        flc, smc = law.flc, law.smc
        store[k.DL_MAX], store[k.L0], store[k.RATE_LIMIT] = self.dL_max, self.L0, self.control.rate_limit_m_s
        store[k.K_E:k.BETA + 1] = (flc.K_e, flc.K_ec, flc.K_u, flc._inv_step, flc._last_cell,
                                   smc.lam, smc.phi, smc.K, smc.c0, smc.k_axial, law.beta)
        has_s_prev = smc._s_prev is not None
        store[k.S_PREV], store[k.HAS_S_PREV] = (smc._s_prev if has_s_prev else math.nan), float(has_s_prev)

    def _save_law(self) -> None:
        """The SMC's memory back from the store into the law (its checkpointed state)."""
        k, store = self._kernels, self._store
        self.law.smc._s_prev = float(store[k.S_PREV]) if store[k.HAS_S_PREV] else None

    def reset(self) -> None:
        k, store = self._kernels, self._store
        self.next_time = 0.0
        store[k.L_HOLD], store[k.RATE_HOLD], store[k.T_HOLD] = self.L0, 0.0, 0.0
        store[k.E_PREV] = self.control.reference_offset_rad      # the error at t = 0, by definition
        self._rows: list[tuple] = []     # one tuple per control instant, in LOG_FIELDS order
        self._load_law()

    @property
    def log(self) -> dict[str, list]:
        """The log since the last chunk's end, one list per LOG_FIELDS entry."""
        return {name: [row[k] for row in self._rows] for k, name in enumerate(self.LOG_FIELDS)}

    # -- checkpointing -------------------------------------------------------------------------------
    def get_state(self) -> dict:
        k, store = self._kernels, self._store
        self._save_law()
        return {"next_time": self.next_time,
                "hold": (float(store[k.L_HOLD]), float(store[k.RATE_HOLD]), float(store[k.T_HOLD])),
                "e_prev": float(store[k.E_PREV]), "log": self.log, "law": self.law.get_state()}

    def set_state(self, state: dict) -> None:
        k, store = self._kernels, self._store
        self.next_time = state["next_time"]
        store[k.L_HOLD], store[k.RATE_HOLD], store[k.T_HOLD] = state["hold"]
        store[k.E_PREV] = state["e_prev"]
        self._rows = list(zip(*(state["log"][name] for name in self.LOG_FIELDS)))
        self.law.set_state(state["law"])
        self._load_law()

    # -- the hook ------------------------------------------------------------------------------------
    def __call__(self, mbs, t: float, t_end_of_step: float) -> None:
        """Pre-step hook: the state is at t (s); the coming step ends at t_end_of_step."""
        if t + 1e-9 < self.next_time:
            return
        period = self.control.period_s
        # Control instants on the grid k·Δt_c: the first step at or after each (jitter ≤ one step).
        self.next_time = (math.floor(t / period + 1e-9) + 1) * period if period > 0 else t
        self._control(mbs, t, period if period > 0 else max(t_end_of_step - t, 1e-12))

    def _control(self, mbs, t: float, dt: float) -> None:
        # Measurement, error, law, bound and rate limit in one kernel call (control/kernels.py, instant);
        # the SMC differences s over the actual hold interval dt. The step's coordinates are shared with
        # the recorder (Scene.step_coordinates).
        q, q_t = self.scene.step_coordinates()
        psi_ref, psi_ref_dot = self.reference.at(t)
        row = self._instant(q, q_t, self._index, self._table, self._store, t, dt, psi_ref, psi_ref_dot)
        self.command.set(row[7], row[8], t)      # L_now, rate_cmd
        self._rows.append(row)

    def observable(self, states) -> dict:
        """Controller signals on the results grid: the values of the last control instant (ZOH).

        Called once per chunk; afterwards the log keeps only what the next chunk's hold still needs,
        so a 400-orbit run does not pile up millions of entries.
        """
        rows = self._rows
        if not rows:
            return {}
        table = np.array(rows, float)
        k = np.clip(np.searchsorted(table[:, 0], states.t + 1e-9, side="right") - 1, 0, len(rows) - 1)
        column = {name: i for i, name in enumerate(self.LOG_FIELDS)}
        out = {name: table[k, column[name]] for name in ("u_ctrl", "s", "V", "V_dot", "reel_rate")}
        self._rows = rows[int(k[-1]):]
        return out


def install(scene) -> None:
    """Add the tracking reference (every model with a motor and payloads) and the controller (if asked)."""
    control = scene.params.control
    if scene.motor is None or not scene.payloads:
        if control.controller != "none":
            raise ParameterError(f"control.controller = {control.controller} needs a model with a motor "
                                 f"and a commanded tether length, not {scene.model}")
        return
    reference = TrackingReference(scene, control.kappa, control.reference_offset_rad)
    scene.extra_observables.append(reference)
    scene.control_reference = reference
    if control.controller == "none":
        return
    controller = SpinUpController(scene, reference, control)
    scene.add_hook("controller", controller)
    scene.add_stateful("controller", controller)
    scene.extra_observables.append(controller.observable)
    scene.controller = controller
    scene.results_attrs["controller"] = control.controller
    scene.results_attrs["beta"] = LAW_BETA.get(control.controller, control.beta)
