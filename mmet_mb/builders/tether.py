"""The elastic tether of the flexible MMET models (thesis ch. 4–7): one place for each piece.

The six flexible builders (``massless.py``, ``discrete.py``) share everything here: the commanded
length, the spring-damper groups, the numerical choices that keep the explicit RK44 step practical,
the pre-stretched initial state and the tether observables.

Length command (the controllers' input)
---------------------------------------
Every flexible scene has ``scene.length_command``, a :class:`LengthCommand`. The commanded
unstretched length of *each* sub-span is a linear function of time between set-points::

    L_cmd(t) = L_m + rate_m_s · (t − t_s)

and every segment's unstretched length follows it uniformly: ℓ_i(t) = f_i · L_cmd(t), with f_i the
segment's fraction of the sub-span (Σ f_i = 1). Inside Exudyn this is exact at every Runge–Kutta
stage: the axial springs' symbolic user functions read three named symbolic variables (``L_ref``,
``L_rate``, ``t_ref``) and the stage time, so a rate-limited reel (a ramp) is integrated without
error, and the dampers' velocity offset is f_i·rate (the damper does not fight the reel).

* ``build(model, params, length_command=fn)``: ``fn(t) -> L`` (m) or ``fn(t) -> (L, rate)``. It is
  evaluated at every step's start; without a returned rate the command is interpolated linearly to
  the step's end (the secant), so a ramp is exact and a jump becomes a one-step ramp.
* From a controller: ``scene.set_length_command(L_m, rate_m_s=0.0, t_s=None)`` inside a pre-step
  hook (``scene.prestep_hooks``), for a zero-order hold ``rate_m_s = 0``, for a reel moving at a
  limited speed the speed. ``t_s`` defaults to ``scene.length_command.state_time``: the time of the
  state the current hook sees. (Exudyn calls pre-step functions with ``t`` = the *end* of the coming
  step while the state is still at its start, ``t − h``; this class keeps track of that.)
* ``scene.length_command.value`` / ``.rate`` give the present command; ``.L0_m`` the nominal length.

The observable ``L_cmd`` is the command at each sample; ``W_reel`` is the work the reel does on the
tether (−∫ Σ T_i ℓ̇_i dt), so the audit with a length command reads
E_kin + E_grav + E_elastic − W_motor − W_reel + E_dissipated = const.

Realisation (why it looks like this)
------------------------------------
*The rotor is light.* Its spin inertia (1.2e4 kg m²) is 1e-9 of the system's (≈1e13 kg m²). A rotor
joined to the tether by the root clamp k_root = 1e7 N m/rad (SPEC §2) has a wobble mode at
sqrt(2 k_root/J_rotor) ≈ 41 rad/s, which caps the RK44 step at 0.07 s; and any penalty that ties a
payload 50 km away to the rotor's arm axis has the effective mass J_rotor/L² = 4e-6 kg, so no
explicit penalty can make that arm rigid. Two choices follow:

1. *Rotor mass scaling* (standard for explicit codes): the rotor's inertia about its two axes
   normal to the arm is raised to J' = Σ k_root,eff / ω_num², putting the wobble at ω_num
   (:data:`NUMERICAL_MODE_RAD_S`). The added inertia is ≈ 2e7 kg m², 2–4e-6 of the spin inertia:
   the spin-up ψ̈ = τ/I changes by that fraction (1e-5 rad over Tn = 4.01). Gravity still acts on
   the physical inertia (the gravity points are those of the real cylinder). The rotor starts at its
   static lead τ/Σk over the tether, so the wobble is not excited.
2. *Root clamp and arm straightness without rotor-referenced penalties.* The root clamp is a
   transverse spring in the rotor frame on the first body, k_root/ℓ1² (ℓ1 = f_1·L_cmd), realised by
   two RigidBodySpringDampers at the rim and at the nominal first point whose weights (linear in the
   body's position along the arm) make the rotor's reaction act exactly at the body: this is the
   exact gradient of ½ k_root/ℓ1² (y² + z²), so momentum and energy are conserved (a single
   RigidBodySpringDamper 50 km from its marker would miss the lever moment; the intrinsic
   formulation would put half of it on the far body). In the *axial* models the tether line is kept
   straight through the hub by a penalty on the angles between consecutive segments
   (½ K |u_{i+1} − u_i|², a three-point potential with exact gradients, in one ObjectGenericODE2), whose
   effective inertia is the segments' m ℓ², so K can be stiff at an explicit step; the rotor is
   aligned with the line by the same root stiffness. Axial forces, gravity and bending/twist are
   native Exudyn items.

*Bodies.* Rotor and payloads are RotVecLG rigid bodies; mass points are rigid bodies (tube pieces:
axial inertia ½m(r_o² + r_i²), transverse inertia_factor·m ℓ²/12) where torsion needs their
orientation, else point masses (``discrete_axial``). The transverse inertia only carries the numerical
alignment springs, whose stiffness is chosen as J_t·ω_num², so the step does not depend on the factor;
it adds Σ J_t to the spin inertia, which is why the default 1e-6 stays (measured over Tn = 0.3: ψ moves
by 2e-9 rad between 1e-9 and 1e-6, by 1.7e-6 rad at 1e-3 and 1.7e-4 rad at 0.1). In the flexible models every body after the rim
is aligned with the segment arriving at it by a soft transverse spring in its own frame at the
previous point (alignment frequency ω_num); so relative rotations between neighbours *are* the
bending (E·I/ℓ) and twist (G·J/ℓ) of the tether, realised by one RigidBodySpringDamper per segment.
In the axial models every rigid body points at the hub (a transverse spring of the hub's position in
the body's frame at ω_num; unlike a Tait–Bryan tilt spring it does not couple with the twist, which
was measured to pump energy into the tilt), the twist free with G·J/ℓ in the torsional models and held
at ω_num in the others. The tether meets each payload at its inner face; the last spring acts at the
payload's centre with h_P/2 as a rigid extension, so the tension puts no torque on the payload (that
torque would make a payload tilt mode of up to 6 rad/s at Tn = 400, beyond the explicit step).

*Damping* (SPEC §2): c = 2ζ sqrt(k m_eff) with m_eff the reduced mass (axial) or reduced inertia
about the spring's axis (torsion, bending) of the two bodies joined. The numerical springs
(alignment, tilt hold, straightness, root clamp) are undamped: the root clamp's damper would damp
only the rotor's (numerical) wobble, its ζ on the pendular modes being ζ·sqrt(J'/I) ≈ 1e-5.

*Tension only* (``tether.tension_only``): the axial user function returns 0 when the segment is
shorter than its unstretched length and clips a net compressive spring+damper force to 0. The
switch is inside the user function, which is safe with the explicit solver (no Newton iteration).

*Initial state*: elastic coordinates pre-stretched to the static spin tension: each segment carries
T_i = Σ_{outer bodies} m κ x with κ = Ω² + μ/R³ (3 cos²ψ0 cos²α0 − 1) (inertial spin rate Ω plus the
tidal term along the tether), solved by fixed-point iteration; velocities are the rigid spin.

*Dissipated energy, reel and motor work* are integrated at every step: the pre-step hook keeps the
system's coordinates and velocities at the start of every step of a chunk (≈5 µs per step; 40
per-step Exudyn sensors cost ≈50 µs; the sample grid of 400 per orbit would alias the 0.06–0.4 Hz
modes and the rotor's wobble). At the end of each chunk the powers are integrated on the step grid
with the per-step command known exactly (see :meth:`TetherModel._integrated_powers`: cubic Hermite
for ∫L dt, Simpson for ∫L̇² dt, exact terms for the reel's linear motion, the elastic-energy jump for a
zero-order-hold set-point). ``W_motor`` from these per-step values replaces simulate()'s
Simpson-of-samples estimate, which the rotor's wobble would alias.

Axial frequency with spin (docstring formula, the test uses free space): in the arm frame rotating at
Ω a payload's axial equation is M ξ̈ = −k ξ + M (Ω² + μ/R³ (3cos²ψ − 1)) ξ + …, so the symmetric
axial mode is ω² = k/M − Ω² − μ/R³(3cos²ψ − 1) (antisymmetric: k(1/M + 2/m_hub) − …): a relative
correction of Ω²M/k ≈ 2e-4 at the initial spin, 1e-2 at Tn = 400.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    MarkerBodyPosition, MarkerBodyRigid, MarkerNodePosition, ObjectConnectorRigidBodySpringDamper,
    ObjectConnectorSpringDamper, ObjectGenericODE2, VObjectConnectorRigidBodySpringDamper,
    VObjectConnectorSpringDamper, VObjectGenericODE2,
)
from scipy.spatial.transform import Rotation

from ..discretisation import lump_subspan
from ..errors import ParameterError
from ..gravity import cylinder_inertia
from ..parameters import Parameters, subspan_positions
from ..observables import States, motor_power
from ..scene import BodyRecord, NodeRecord, Scene, TetherPoint
from .common import (add_motor, add_point_node, add_rigid_node, combine_parts, initial_frame, new_scene,
                     point_part, rigid_part)

esym = exu.symbolic
OVT = exu.OutputVariableType
X = np.array([1.0, 0.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])

# Target frequency of every numerical mode (rotor wobble after mass scaling, alignment, tilt hold,
# straightness): above the slow dynamics (spin 5e-3 rad/s, libration, pendular ≈2e-3 rad/s, the
# lowest axial modes 0.3–0.4 rad/s) and below the explicit limit of the physical axial chain.
NUMERICAL_MODE_RAD_S = 1.0
RK44_STABILITY = 2.8           # RK44 is stable for ω_max·h below ≈ 2.8
STEP_FRACTION = 0.8            # default step = STEP_FRACTION · 2.8/ω_max (stable up to ≈ 1)
MAX_STEP_S = 5.0               # the rigid models' orbit accuracy step


# ---------------------------------------------------------------------------------------------------
# Length command
# ---------------------------------------------------------------------------------------------------
class LengthCommand:
    """The commanded unstretched sub-span length, shared by every axial spring (see module docstring)."""

    def __init__(self, L0_m: float, function=None):
        self.L0_m = float(L0_m)
        self.function = function
        self._L = esym.Real("L_ref", self.L0_m)
        self._rate = esym.Real("L_rate", 0.0)
        self._t = esym.Real("t_ref", 0.0)
        self.state_time = 0.0
        self.history: list[tuple[float, float, float]] = []   # (t_ref, L_ref, rate) set-points
        if function is not None:
            L, rate = self._evaluate(0.0)
            self.set(L, rate, 0.0)
        else:
            self.set(self.L0_m, 0.0, 0.0)

    # -- symbolic pieces the user functions use ------------------------------------------------
    def symbolic_length(self, t):
        """L_cmd at the (symbolic) stage time t."""
        return self._L + self._rate * (t - self._t)

    @property
    def symbolic_rate(self):
        return self._rate

    # -- API ------------------------------------------------------------------------------------------
    def set(self, L_m: float, rate_m_s: float = 0.0, t_s: float | None = None) -> None:
        """L_cmd(t) = L_m + rate_m_s·(t − t_s) from now on (t_s: default the present state time)."""
        L_m, rate_m_s = float(L_m), float(rate_m_s)
        if not (math.isfinite(L_m) and L_m > 0.0 and math.isfinite(rate_m_s)):
            raise ParameterError(f"length command L = {L_m!r} m, rate = {rate_m_s!r} m/s is not a positive length")
        t_s = self.state_time if t_s is None else float(t_s)
        self._L.SetValue(L_m)
        self._rate.SetValue(rate_m_s)
        self._t.SetValue(t_s)
        if self.history and self.history[-1][0] >= t_s:
            while self.history and self.history[-1][0] >= t_s:
                self.history.pop()
        self.history.append((t_s, L_m, rate_m_s))

    @property
    def value(self) -> float:
        return self.at(self.state_time)

    @property
    def rate(self) -> float:
        return float(self._rate.Evaluate())

    def at(self, t: float) -> float:
        return float(self._L.Evaluate() + self._rate.Evaluate() * (t - self._t.Evaluate()))

    def initial_value(self) -> float:
        return self.history[0][1] if self.history else self.L0_m

    def _evaluate(self, t: float, h: float = 0.0) -> tuple[float, float]:
        """(L, rate) of the user's function at a step's start: its own rate if it returns one, else the
        secant to the step's end (linear interpolation between steps: exact for ramps, and a jump of a
        zero-order-hold function becomes a one-step ramp)."""
        out = self.function(t)
        if isinstance(out, (tuple, list)):
            return float(out[0]), float(out[1])
        if h <= 0.0:
            return float(out), 0.0
        return float(out), (float(self.function(t + h)) - float(out)) / h

    def step_hook(self, t_state: float, h: float) -> None:
        """Called at the start of every step (state time t_state, step h) before any controller hook."""
        self.state_time = t_state
        if self.function is not None:
            L, rate = self._evaluate(t_state, h)
            self.set(L, rate, t_state)

    def sampled(self, t: np.ndarray, side: str = "right"):
        """(L_cmd, rate) at the times t from the set-point history, (n,) each.

        ``side="right"``: the set-point in force from t on (what a sample at t sees); ``"left"``: the one
        in force just before t (the step that ends at t).
        """
        t = np.asarray(t, float)
        times = np.array([h[0] for h in self.history])
        Ls = np.array([h[1] for h in self.history])
        rates = np.array([h[2] for h in self.history])
        tol = 1e-9 * (1.0 + np.abs(t))
        if side == "right":
            k = np.searchsorted(times, t + tol, side="right") - 1
        else:
            k = np.searchsorted(times, t - tol, side="right") - 1
        k = np.clip(k, 0, None)
        return Ls[k] + rates[k] * (t - times[k]), rates[k]

    def prune(self, before_t: float) -> None:
        """Forget set-points that no time ≥ before_t needs."""
        keep = 0
        for i, h in enumerate(self.history):
            if h[0] <= before_t + 1e-9 * (1 + abs(before_t)):
                keep = i
        del self.history[:keep]

    def get_state(self):
        return dict(history=list(self.history), state_time=self.state_time,
                    values=(float(self._L.Evaluate()), float(self._rate.Evaluate()), float(self._t.Evaluate())))

    def set_state(self, state) -> None:
        self.history = list(state["history"])
        self.state_time = state["state_time"]
        L, rate, t = state["values"]
        self._L.SetValue(L)
        self._rate.SetValue(rate)
        self._t.SetValue(t)


# ---------------------------------------------------------------------------------------------------
# Records of the connectors (what the observables recompute)
# ---------------------------------------------------------------------------------------------------
@dataclass
class AttachPoint:
    node: str
    local: np.ndarray


@dataclass
class AxialSegment:
    """One axial spring-damper between two attach points; unstretched length fraction·L_cmd."""

    subspan: int
    index: int                 # 1 … N+1 from the rim
    start: AttachPoint
    end: AttachPoint
    fraction: float
    stiffness: float           # N/m: EA/ℓ_i with the nominal ℓ_i = f_i L0
    damping: float
    extension_m: float = 0.0   # rigid part between the attach point and the connector's end (payload: h_P/2)


@dataclass
class RotarySpring:
    """A RigidBodySpringDamper between two bodies: rotational stiffness/damping (x, y, z of frame 0) and
    an optional transverse (y, z) spring of body 1's marker point in frame 0 (the alignment spring)."""

    node0: str
    local0: np.ndarray
    node1: str
    local1: np.ndarray
    rotational_stiffness: np.ndarray    # (3,) N m/rad
    rotational_damping: np.ndarray      # (3,) N m s/rad
    transverse_stiffness: float = 0.0   # N/m on y, z of frame 0


@dataclass
class RootClamp:
    """½ k_root/ℓ1(t)² (y² + z²) of the first body's attach point in the rotor frame (two weighted RBSDs)."""

    subspan: int
    target: AttachPoint
    fraction: float            # ℓ1 = fraction·L_cmd
    extra_m: float             # distance added to ℓ1 (0: the target is on the segment's end)
    stiffness_Nm_rad: float


@dataclass
class Straightness:
    """Penalty ½ K_k |u_{k+1} − u_k|² at the interior points of the straight line of the axial models,
    and ½ k_align |u_root − e_x| at the hub for each sub-span (rotor attitude)."""

    nodes: list                 # chain node names, from payload 2 through the hub (index hub) to payload 1
    hub: int
    stiffness: np.ndarray       # (n,) K at each chain point (0 at the ends)
    align_stiffness: float


# ---------------------------------------------------------------------------------------------------
# The model assembly
# ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Freedoms:
    discrete: bool      # mass points along each sub-span
    torsion: bool       # twist about the tether axis
    pendular: bool      # free 3D motion of the tether (else straight along the arm)


def build_tethered_mmet(model: str, description: str, p: Parameters, freedoms: Freedoms, *,
                        torque_function=None, length_command=None) -> Scene:
    """Assemble a flexible MMET: bodies, then connectors, then loads, then observables."""
    scene = new_scene(model, description, p)
    tether = TetherModel(scene, freedoms, length_command, torque_function)
    tether.add_bodies()
    tether.add_axial_springs()
    if freedoms.pendular:
        tether.add_root_clamps()
        tether.add_segment_frames()
    else:
        tether.add_straightness()
        tether.add_attitude_holds()
    tether.add_motor()
    tether.add_observables()
    return scene


class TetherModel:
    """Builds one flexible scene and then serves as its pre-step hook and observable provider."""

    def __init__(self, scene: Scene, freedoms: Freedoms, length_command, torque_function=None):
        self.scene, self.f = scene, freedoms
        self.torque_function = torque_function
        p = self.p = scene.params
        t = p.tether
        if not freedoms.pendular and t.root_stiffness_Nm_rad <= 0.0:
            raise ParameterError("tether.root_stiffness_Nm_rad must be > 0 for the axial models "
                                 "(it is what holds the rotor's attitude to the tether line)")
        self.frame = initial_frame(p)
        self.L0 = t.length_m
        self.command = LengthCommand(self.L0, length_command)
        scene.length_command = self.command
        self.stator_mode = p.motor.reaction == "stator"
        fractions = subspan_positions(p) if freedoms.discrete else []
        if freedoms.discrete:
            self.lump = lump_subspan(t.line_density_kg_m, self.L0, fractions)
            self.seg_fractions = self.lump.segment_fractions
            self.point_masses = np.asarray(self.lump.point_masses_kg, float)
            self.rim_end_kg, self.payload_end_kg = self.lump.rim_end_mass_kg, self.lump.payload_end_mass_kg
        else:
            self.lump = None
            self.seg_fractions = np.array([1.0])
            self.point_masses = np.zeros(0)
            self.rim_end_kg = self.payload_end_kg = 0.0
        self.N = len(self.point_masses)
        self.EA = t.youngs_modulus_Pa * t.area_m2
        self.segments: list[AxialSegment] = []
        self.rotary: list[RotarySpring] = []
        self.clamps: list[RootClamp] = []
        self.straightness: Straightness | None = None
        self.keep: list = []                      # symbolic functions must stay alive
        self.markers: dict = {}
        self.nodes: dict[str, NodeRecord] = {}
        self._E_diss = 0.0
        self._W_reel = 0.0
        self._W_motor = 0.0
        self._steps: list = []                    # (t, q, q_t) at the start of every step of the chunk
        self._stress_warned = False
        self.modes: dict[str, float] = {}
        scene.prestep_hooks.append(self)

    # -- names ------------------------------------------------------------------------------------------
    def point_name(self, k: int, i: int) -> str:
        """Mass point i (0-based) of sub-span k (1, 2): m1 … mN on sub-span 1, m{N+1} … m{2N} on 2."""
        return f"m{(k - 1) * self.N + i + 1}"

    def chain(self, k: int) -> list[str]:
        return [self.point_name(k, i) for i in range(self.N)] + [f"payload{k}"]

    # -- bodies -----------------------------------------------------------------------------------------
    def add_bodies(self) -> None:
        p, t, scene = self.p, self.p.tether, self.scene
        rM, hP = p.motor.radius_m, p.payload.length_m
        motor_kg = p.motor.mass_kg * (0.5 if self.stator_mode else 1.0)
        # Payload: cylinder plus the half-segment end mass at its centre (as in rigid_mmet).
        J_cyl = cylinder_inertia(p.payload.mass_kg, p.payload.radius_m, hP, axis=0)
        pay_parts = [rigid_part(p.payload.mass_kg, np.zeros(3), J_cyl)]
        if self.payload_end_kg > 0:
            pay_parts.append(point_part(self.payload_end_kg, np.zeros(3)))
        self.payload_mass, _, self.payload_inertia, _ = combine_parts(pay_parts)
        # One gravity point at the payload's centre: its attitude is slaved to the tether line (alignment
        # spring), the gravity-gradient torque about its symmetry axis vanishes and the one about its
        # transverse axes (≤ 2e-4 N m) is negligible against the alignment stiffness (≈ 600 N m/rad);
        # 6 fewer gravity connectors per payload (≈ 10 % of a step). The rotor keeps its 7 points: its
        # gravity-gradient torque about the arm axis drives the (very soft) twist.
        pay_gravity = (np.zeros((1, 3)), np.array([self.payload_mass]))
        # Mass points: tube pieces.
        ell = self.seg_fractions * self.L0
        r_o, r_i = t.outer_radius_m, t.inner_radius_m
        self.point_axial_J = 0.5 * self.point_masses * (r_o**2 + r_i**2)
        piece = 0.5 * (ell[:-1] + ell[1:]) if self.N else np.zeros(0)
        self.point_transverse_J = p.discretisation.inertia_factor * self.point_masses * piece**2 / 12.0
        # Static stretch of each sub-span.
        L_init = self.command.initial_value()
        self.stretch = self._prestretch(L_init)
        # Rotor: motor cylinder plus the rim end masses; inertia scaled about y and z (module docstring).
        rotor_parts = [rigid_part(motor_kg, np.zeros(3), cylinder_inertia(motor_kg, rM, p.motor.length_m, axis=2))]
        if self.rim_end_kg > 0:
            for s in (1.0, -1.0):
                rotor_parts.append(point_part(self.rim_end_kg, s * rM * X))
        m_rot, _, J_rot, rot_gravity = combine_parts(rotor_parts)
        self.rotor_physical_J = J_rot.copy()
        k_eff = self._root_stiffness_effective(L_init)
        J_num = J_rot.copy()
        J_needed = 2.0 * k_eff / NUMERICAL_MODE_RAD_S**2
        for axis in (1, 2):
            J_num[axis, axis] = max(J_num[axis, axis], J_needed)
        self.rotor_added_J = J_num - J_rot
        self.lead_rad = self._initial_lead(k_eff)
        c, s_ = math.cos(self.lead_rad), math.sin(self.lead_rad)
        lead = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
        rotor = add_rigid_node(scene, "rotor", self.frame, np.zeros(3), lead, m_rot, J_num, rot_gravity)
        self.nodes["rotor"] = rotor
        scene.spin_node = "rotor"
        hub_name = "rotor" if self.stator_mode else "motor"
        scene.hub = hub_name
        scene.bodies.append(BodyRecord(hub_name, "rotor", np.zeros(3), np.eye(3), m_rot, "cylinder", rM,
                                       p.motor.length_m, Z.copy()))
        # Chain bodies; all start with the initial frame's attitude (sub-span 2 points outward along −x).
        for k, sign in ((1, 1.0), (2, -1.0)):
            x = self.stretch["positions"]
            for i in range(self.N):
                name = self.point_name(k, i)
                at = sign * x[i] * X
                m = float(self.point_masses[i])
                if self.f.torsion or self.f.pendular:
                    J = np.diag([self.point_axial_J[i], self.point_transverse_J[i], self.point_transverse_J[i]])
                    node = add_rigid_node(scene, name, self.frame, at, np.eye(3), m, J,
                                          (np.zeros((1, 3)), np.array([m])))
                else:
                    node = add_point_node(scene, name, self.frame, at, m)
                self.nodes[name] = node
                scene.bodies.append(BodyRecord(name, name, np.zeros(3), np.eye(3), m, "point"))
            name = f"payload{k}"
            node = add_rigid_node(scene, name, self.frame, sign * (x[-1] + 0.5 * hP) * X, np.eye(3),
                                  self.payload_mass, self.payload_inertia, pay_gravity)
            self.nodes[name] = node
            scene.bodies.append(BodyRecord(name, name, np.zeros(3), np.eye(3), self.payload_mass, "cylinder",
                                           p.payload.radius_m, hP, X.copy()))
        # Tether polyline for the viewer.
        for k, sign in ((1, 1.0), (2, -1.0)):
            scene.tether_points.append(TetherPoint(f"{k}:rim", "rotor", sign * rM * X, k))
            for i in range(self.N):
                name = self.point_name(k, i)
                scene.tether_points.append(TetherPoint(f"{k}:{name}", name, np.zeros(3), k))
            scene.tether_points.append(TetherPoint(f"{k}:payload", f"payload{k}", -sign * 0.5 * hP * X, k))

    def _prestretch(self, L_cmd: float) -> dict:
        """Static stretch under spin + tidal acceleration κ x along the tether (fixed point)."""
        p, fr = self.p, self.frame
        r = np.linalg.norm(fr.r_com)
        spin = np.linalg.norm(fr.omega)
        u = fr.rotation[:, 0]
        cos_vertical = float(u @ (fr.r_com / r))
        kappa = spin**2 + p.orbit.mu / r**3 * (3.0 * cos_vertical**2 - 1.0)
        rM, hP = p.motor.radius_m, p.payload.length_m
        ell = self.seg_fractions * L_cmd
        k_seg = self.EA / ell
        masses = np.append(self.point_masses, self.payload_mass)
        offsets = np.zeros(len(masses))
        offsets[-1] = 0.5 * hP                       # payload centre beyond its face
        stretch = np.zeros(len(ell))
        for _ in range(50):
            ends = rM + np.cumsum(ell + stretch)       # attach points from the hub
            x_mass = ends + offsets
            tension = np.cumsum((masses * kappa * x_mass)[::-1])[::-1]
            new = tension / k_seg
            if np.max(np.abs(new - stretch)) < 1e-9:
                stretch = new
                break
            stretch = new
        if kappa <= 0.0:
            stretch = np.zeros(len(ell))
            tension = np.zeros(len(ell))
        ends = rM + np.cumsum(ell + stretch)
        return {"positions": ends, "stretch": stretch, "tension": tension, "kappa": kappa}

    def _root_stiffness_effective(self, L_cmd: float) -> float:
        """Torsional stiffness the root clamp (or the line alignment) gives the rotor, per sub-span, N m/rad."""
        k = self.p.tether.root_stiffness_Nm_rad
        if k <= 0.0:
            return 0.0
        if self.f.pendular:   # transverse k/ℓ1² at the first attach point, a distance x1 from the hub
            extra = 0.0 if self.N else 0.5 * self.p.payload.length_m
            x1, ell1 = self.stretch["positions"][0] + extra, self.seg_fractions[0] * L_cmd + extra
            return k * (x1 / ell1) ** 2
        return k

    def _initial_lead(self, k_eff: float) -> float:
        """The rotor's static lead over the tether under the motor torque, rad (so its wobble is not excited)."""
        if k_eff <= 0.0:
            return 0.0
        tau = (self.p.motor.torque_Nm if self.torque_function is None
               else float(self.torque_function(0.0, 0.0)))
        return tau / (2.0 * k_eff)

    # -- connectors -------------------------------------------------------------------------------------
    def _marker(self, node_name: str, local, rigid: bool) -> int:
        key = (node_name, tuple(np.round(np.asarray(local, float), 9)), rigid)
        if key not in self.markers:
            node = self.scene.node(node_name)
            mbs = self.scene.mbs
            if node.kind == "point":
                self.markers[key] = mbs.AddMarker(MarkerNodePosition(nodeNumber=node.node))
            elif rigid:
                self.markers[key] = mbs.AddMarker(MarkerBodyRigid(bodyNumber=node.body,
                                                                  localPosition=list(map(float, local))))
            else:
                self.markers[key] = mbs.AddMarker(MarkerBodyPosition(bodyNumber=node.body,
                                                                     localPosition=list(map(float, local))))
        return self.markers[key]

    def attach_points(self, k: int) -> list[AttachPoint]:
        """Where the axial forces act on sub-span k: rim, mass points, payload centre.

        The tether meets the payload at its inner face; the last spring acts on the payload's centre
        with the half-length h_P/2 as a rigid extension (``AxialSegment.extension_m``), so the tension
        passes through the centre and puts no torque T·h_P/2·θ on the payload, whose tilt mode would
        otherwise stiffen with the spin (6 rad/s at Tn = 400) beyond the explicit step.
        """
        sign = 1.0 if k == 1 else -1.0
        rM = self.p.motor.radius_m
        pts = [AttachPoint("rotor", sign * rM * X)]
        pts += [AttachPoint(self.point_name(k, i), np.zeros(3)) for i in range(self.N)]
        pts.append(AttachPoint(f"payload{k}", np.zeros(3)))
        return pts

    def add_axial_springs(self) -> None:
        """Axial spring-dampers EA/ℓ_i, unstretched length f_i·L_cmd(t), optionally tension only."""
        p, mbs = self.p, self.scene.mbs
        zeta = p.tether.damping_ratio
        tension_only = p.tether.tension_only
        L0 = self.L0
        command = self.command

        def axial_force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
            fraction = force                           # the segment's fraction rides in 'force'
            dl = deltaL + fraction * (esym.Real(L0) - command.symbolic_length(t))
            f = stiffness * dl + damping * (deltaL_t - fraction * command.symbolic_rate)
            if tension_only:
                return esym.IfThenElse(dl > esym.Real(0.0), esym.max(f, esym.Real(0.0)), esym.Real(0.0))
            return f

        for k in (1, 2):
            pts = self.attach_points(k)
            for i in range(len(pts) - 1):
                a, b = pts[i], pts[i + 1]
                fraction = float(self.seg_fractions[i])
                k_ax = self.EA / (fraction * L0)
                m_a, m_b = self.scene.node(a.node).mass_kg, self.scene.node(b.node).mass_kg
                c_ax = 2.0 * zeta * math.sqrt(k_ax * m_a * m_b / (m_a + m_b))
                extension = 0.5 * p.payload.length_m if b.node.startswith("payload") else 0.0
                co = mbs.AddObject(ObjectConnectorSpringDamper(
                    markerNumbers=[self._marker(a.node, a.local, False), self._marker(b.node, b.local, False)],
                    referenceLength=fraction * L0 + extension, stiffness=k_ax, damping=c_ax, force=fraction,
                    visualization=VObjectConnectorSpringDamper(show=False)))
                uf = CreateSymbolicUserFunction(mbs, axial_force, "springForceUserFunction", co)
                mbs.SetObjectParameter(co, "springForceUserFunction", uf)
                self.keep.append(uf)
                self.segments.append(AxialSegment(k, i + 1, a, b, fraction, k_ax, c_ax, extension))
                self.segments[-1].connector = co

    def _rbsd(self, spring: RotarySpring) -> int:
        mbs = self.scene.mbs
        K = np.diag([0.0, spring.transverse_stiffness, spring.transverse_stiffness, *spring.rotational_stiffness])
        D = np.diag([0.0, 0.0, 0.0, *spring.rotational_damping])
        co = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
            markerNumbers=[self._marker(spring.node0, spring.local0, True),
                           self._marker(spring.node1, spring.local1, True)],
            stiffness=K.tolist(), damping=D.tolist(), useIntrinsicFormulation=False,
            visualization=VObjectConnectorRigidBodySpringDamper(show=False)))
        self.rotary.append(spring)
        spring.connector = co
        return co

    def add_root_clamps(self) -> None:
        """Root clamp k_root as the rotor-frame transverse spring k_root/ℓ1² on the first body (flexible)."""
        k_root = self.p.tether.root_stiffness_Nm_rad
        if k_root <= 0.0:
            return
        mbs, command, L0 = self.scene.mbs, self.command, self.L0
        rM = self.p.motor.radius_m
        for k in (1, 2):
            sign = 1.0 if k == 1 else -1.0
            target = self.attach_points(k)[1]
            fraction = float(self.seg_fractions[0])
            a_x, b_x = rM, rM + fraction * L0             # outward coordinates of the two rotor markers
            span = b_x - a_x
            extra = 0.5 * self.p.payload.length_m if target.node.startswith("payload") else 0.0
            clamp = RootClamp(k, target, fraction, extra, k_root)
            self.clamps.append(clamp)
            for at, weight_sign in ((a_x, -1.0), (b_x, 1.0)):
                co = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
                    markerNumbers=[self._marker("rotor", sign * at * X, True),
                                   self._marker(target.node, target.local, True)],
                    useIntrinsicFormulation=False, visualization=VObjectConnectorRigidBodySpringDamper(show=False)))
                force = _clamp_force_function(command, k_root, fraction, extra, weight_sign * sign / span)
                uf = CreateSymbolicUserFunction(mbs, force, "springForceTorqueUserFunction", co)
                mbs.SetObjectParameter(co, "springForceTorqueUserFunction", uf)
                self.keep.append(uf)

    def add_segment_frames(self) -> None:
        """Flexible models: each body aligned with its arriving segment; bending E·I/ℓ and twist G·J/ℓ between
        neighbours (root: twist only, the clamp does the bending), one RigidBodySpringDamper per segment."""
        t = self.p.tether
        zeta = t.damping_ratio
        GJ = t.shear_modulus_Pa * t.polar_moment_m4
        EI = t.youngs_modulus_Pa * t.area_moment_m4
        hP = self.p.payload.length_m
        for k in (1, 2):
            sign = 1.0 if k == 1 else -1.0
            pts = self.attach_points(k)
            names = ["rotor"] + self.chain(k)
            for i in range(1, len(names)):
                ell = float(self.seg_fractions[i - 1] * self.L0)
                body, prev = names[i], names[i - 1]
                node_b, node_p = self.scene.node(body), self.scene.node(prev)
                is_payload = body.startswith("payload")
                # marker 0: body's frame at the previous attach point's nominal place
                d = ell + (0.5 * hP if is_payload else 0.0)
                J_b = node_b.inertia_local
                k_align = J_b[1, 1] * NUMERICAL_MODE_RAD_S**2 / d**2
                k_tw = GJ / ell
                k_b = 0.0 if prev == "rotor" else EI / ell
                J_p = node_p.inertia_local if prev != "rotor" else self.rotor_physical_J
                c_tw = 2 * zeta * math.sqrt(k_tw * _reduced(J_b[0, 0], J_p[0, 0]))
                c_b = 2 * zeta * math.sqrt(k_b * _reduced(J_b[1, 1], J_p[1, 1])) if k_b else 0.0
                spring = RotarySpring(body, -sign * d * X, prev, pts[i - 1].local,
                                      np.array([k_tw if self.f.torsion else 0.0, k_b, k_b]),
                                      np.array([c_tw if self.f.torsion else 0.0, c_b, c_b]), k_align)
                if not self.f.torsion:      # (every flexible model has torsion; kept for completeness)
                    spring.rotational_stiffness[0] = J_b[0, 0] * NUMERICAL_MODE_RAD_S**2
                self._rbsd(spring)

    def add_attitude_holds(self) -> None:
        """Axial models: every rigid body points at the hub (a transverse spring of the hub's position in
        the body's frame, J_t·ω_num²/x², invariant under twist, so it does not couple with the twist as a
        Tait–Bryan tilt spring would); twist G·J/ℓ between neighbours (torsional models) or held to the
        rotor at ω_num (the others). Numerical springs are undamped."""
        t = self.p.tether
        zeta = t.damping_ratio
        GJ = t.shear_modulus_Pa * t.polar_moment_m4
        w2 = NUMERICAL_MODE_RAD_S**2
        x = self.stretch["positions"]
        hP = self.p.payload.length_m
        for k in (1, 2):
            sign = 1.0 if k == 1 else -1.0
            prev = "rotor"
            for i, body in enumerate(self.chain(k)):
                node = self.scene.node(body)
                if node.kind != "rigid":
                    continue
                J_b = node.inertia_local
                to_hub = x[i] + (0.5 * hP if body.startswith("payload") else 0.0)
                hold = RotarySpring(body, -sign * to_hub * X, "rotor", np.zeros(3), np.zeros(3), np.zeros(3),
                                    J_b[1, 1] * w2 / to_hub**2)
                if self.f.torsion:
                    k_tw = GJ / (float(self.seg_fractions[i]) * self.L0)
                    J_p = self.scene.node(prev).inertia_local if prev != "rotor" else self.rotor_physical_J
                    c_tw = 2 * zeta * math.sqrt(k_tw * _reduced(J_b[0, 0], J_p[0, 0]))
                    self._rbsd(RotarySpring(body, np.zeros(3), prev, np.zeros(3),
                                            np.array([k_tw, 0.0, 0.0]), np.array([c_tw, 0.0, 0.0])))
                else:
                    hold.rotational_stiffness = np.array([J_b[0, 0] * w2, 0.0, 0.0])
                self._rbsd(hold)
                prev = body

    def add_straightness(self) -> None:
        """Axial models: the tether line stays straight through the hub (three-point penalty, exact gradient)."""
        chain2 = self.chain(2)[::-1]
        nodes = chain2 + ["rotor"] + self.chain(1)
        hub = len(chain2)
        x = self.stretch["positions"]
        hP = self.p.payload.length_m
        centres = np.append(x[:-1], x[-1] + 0.5 * hP)                 # chain body centres from the hub
        coord = np.concatenate([-centres[::-1], [0.0], centres])
        masses = np.array([self.scene.node(n).mass_kg for n in nodes])
        K = np.zeros(len(nodes))
        G = np.zeros((len(nodes), len(nodes)))
        for j in range(1, len(nodes) - 1):
            l_in, l_out = coord[j] - coord[j - 1], coord[j + 1] - coord[j]
            # each of the three points alone (the others held) at most at ω_num
            K[j] = NUMERICAL_MODE_RAD_S**2 * min(masses[j] / (1.0 / l_in + 1.0 / l_out) ** 2,
                                                 masses[j - 1] * l_in**2, masses[j + 1] * l_out**2)
            g = np.zeros(len(nodes))
            g[j - 1:j + 2] = 1.0 / l_in, -(1.0 / l_in + 1.0 / l_out), 1.0 / l_out
            G += K[j] * np.outer(g, g)
        s_m = 1.0 / np.sqrt(masses)
        w2_max = np.linalg.eigvalsh(s_m[:, None] * G * s_m[None, :]).max()
        self.modes["straightness"] = float(np.sqrt(max(w2_max, 0.0)))
        self.straightness = Straightness(nodes, hub, K, self.p.tether.root_stiffness_Nm_rad)
        element = StraightLineElement(self.scene, self.straightness)
        mbs = self.scene.mbs
        node_numbers = [self.scene.node(n).node for n in ["rotor"] + [n for n in nodes if n != "rotor"]]
        n = element.n_coordinates
        og = mbs.AddObject(ObjectGenericODE2(nodeNumbers=node_numbers, massMatrix=np.zeros((n, n)),
                                             forceUserFunction=element, visualization=VObjectGenericODE2(show=False)))
        self.keep.append(element)
        self.straightness_object = og

    def add_motor(self) -> None:
        """The motor (common.add_motor). The stator's inertia is the ratio times the whole rotating
        assembly's spin inertia, as in the rigid models, so the rotor record passed carries I_nom."""
        torque_function = self.torque_function
        rotor = self.scene.node("rotor")
        proxy = replace(rotor, inertia_local=np.diag([self.rotor_physical_J[0, 0], rotor.inertia_local[1, 1],
                                                      self.nominal_spin_inertia()]))
        add_motor(self.scene, proxy, self.frame, torque_function)
        if self.stator_mode:
            p = self.p
            self.scene.bodies.append(BodyRecord("stator", "stator", np.zeros(3), np.eye(3),
                                                self.scene.node("stator").mass_kg, "cylinder", p.motor.radius_m,
                                                0.5 * p.motor.length_m, Z.copy()))

    def nominal_spin_inertia(self) -> float:
        """Spin inertia of rotor + tether + payloads about the hub axis at L = L0 (physical), kg m²."""
        p = self.p
        rM, hP = p.motor.radius_m, p.payload.length_m
        x = rM + np.cumsum(self.seg_fractions * self.L0)
        I = self.rotor_physical_J[2, 2]
        I += 2 * np.sum(self.point_masses * x[:-1] ** 2)
        I += 2 * (self.payload_mass * (x[-1] + 0.5 * hP) ** 2 + self.payload_inertia[2, 2])
        return float(I)

    # -- observables ----------------------------------------------------------------------------
    def add_observables(self) -> None:
        """Observables, elastic energy and the default step. No Exudyn sensors: the pre-step hook keeps
        the state of every step of a chunk (two vector reads, ≈5 µs per step; 40 per-step sensors
        measured ≈50 µs), from which the chunk's integrals are computed afterwards."""
        scene = self.scene
        scene.extra_observables.append(self.observables)
        scene.elastic_energy_terms.append(self.elastic_energy)
        self._set_default_step()
        scene.results_attrs.update({
            "rotor_added_inertia_kgm2": float(self.rotor_added_J[2, 2]),
            "rotor_added_inertia_fraction": float(self.rotor_added_J[2, 2] / self.nominal_spin_inertia()),
            "numerical_mode_rad_s": NUMERICAL_MODE_RAD_S,
            "initial_state": "pre-stretched to the static spin tension",
        })

    def _set_default_step(self) -> None:
        """Default step from the highest mode: axial chain, twist chain, numerical modes (≤ 2 ω_num)."""
        w_axial = _chain_max_frequency(self._axial_chain_masses(), self._axial_chain_stiffness())
        modes = {**self.modes, "axial": w_axial, "numerical": 2.0 * NUMERICAL_MODE_RAD_S}
        if self.f.torsion:
            modes["twist"] = _chain_max_frequency(*self._twist_chain())
        self.modes = modes
        w_max = max(modes.values())
        self.scene.default_max_step_s = min(MAX_STEP_S, STEP_FRACTION * RK44_STABILITY / w_max)

    def _axial_chain_masses(self):
        m = [self.payload_mass, *self.point_masses[::-1], self.scene.node("rotor").mass_kg, *self.point_masses,
             self.payload_mass]
        return np.array(m)

    def _axial_chain_stiffness(self):
        k = self.EA / (self.seg_fractions * self.L0)
        return np.concatenate([k[::-1], k])

    def _twist_chain(self):
        J = [self.payload_inertia[0, 0], *self.point_axial_J[::-1], self.rotor_physical_J[0, 0],
             *self.point_axial_J, self.payload_inertia[0, 0]]
        t = self.p.tether
        k = t.shear_modulus_Pa * t.polar_moment_m4 / (self.seg_fractions * self.L0)
        return np.array(J), np.concatenate([k[::-1], k])

    # -- the pre-step hook ---------------------------------------------------------------------------------
    def __call__(self, mbs, t) -> None:
        h = mbs.sys["dynamicSolver"].it.currentStepSize
        self.command.step_hook(t - h, h)
        data = mbs.systemData
        self._steps.append((t - h, data.GetODE2Coordinates(), data.GetODE2Coordinates_t()))

    def get_state(self):
        return dict(command=self.command.get_state(), E_diss=self._E_diss, W_reel=self._W_reel,
                    W_motor=self._W_motor, warned=self._stress_warned, attrs=dict(self.scene.results_attrs))

    def set_state(self, state) -> None:
        self.command.set_state(state["command"])
        self._E_diss, self._W_reel, self._W_motor = state["E_diss"], state["W_reel"], state["W_motor"]
        self._stress_warned = state["warned"]
        self.scene.results_attrs.update(state["attrs"])

    # -- observables -----------------------------------------------------------------------------------
    def observables(self, states) -> dict:
        """L1, L2, L_cmd, axial_*, torsion_*, pendular_*, tension_max, stress_max, E_dissipated, W_reel."""
        scene, p = self.scene, self.p
        t = states.t
        n = len(t)
        if n and t[0] == 0.0:                       # a new run starts
            self._E_diss = self._W_reel = self._W_motor = 0.0
            self._stress_warned = False
            scene.results_attrs.pop("stress_warning", None)
            scene.results_attrs["stress_peak_Pa"] = 0.0
        out: dict[str, np.ndarray] = {}
        L_cmd, rate = self.command.sampled(t)
        out["L_cmd"] = L_cmd
        tension = np.zeros((n, len(self.segments)))
        for j, seg in enumerate(self.segments):
            tension[:, j] = self._segment_force(states, seg, L_cmd, rate)
        for k in (1, 2):
            segs = [s for s in self.segments if s.subspan == k]
            lengths = np.stack([self._segment_length(states, s) for s in segs], axis=1)
            along = np.cumsum(lengths, axis=1)
            unstretched = np.cumsum([s.fraction for s in segs])[None, :] * L_cmd[:, None]
            out[f"L{k}"] = along[:, -1]
            names = self.chain(k)
            for j, name in enumerate(names):
                label = f"P{k}" if name.startswith("payload") else name
                out[f"axial_{label}"] = along[:, j] - unstretched[:, j]
        if self.f.torsion:
            R_rot = states.rotation["rotor"]
            for k in (1, 2):
                for name in self.chain(k):
                    label = f"P{k}" if name.startswith("payload") else name
                    out[f"torsion_{label}"] = _twist_about_x(np.einsum("nji,njk->nik", R_rot, states.rotation[name]))
        if self.f.pendular:
            R_rot = states.rotation["rotor"]
            for k in (1, 2):
                sign = 1.0 if k == 1 else -1.0
                pts = self.attach_points(k)
                for j, name in enumerate(self.chain(k)):
                    label = f"P{k}" if name.startswith("payload") else name
                    d = states.point(pts[j + 1].node, pts[j + 1].local) - states.point(pts[j].node, pts[j].local)
                    local = np.einsum("nji,nj->ni", R_rot, d) * np.array([sign, sign, 1.0])
                    out[f"pendular_xy_{label}"] = np.arctan2(local[:, 1], local[:, 0])
                    out[f"pendular_zy_{label}"] = np.arctan2(local[:, 2], local[:, 0])
        out["tension_max"] = tension.max(axis=1)
        out["stress_max"] = out["tension_max"] / p.tether.area_m2
        self._check_stress(t, out["stress_max"])
        E_diss, W_reel, W_motor = self._integrated_powers(t)
        out["E_dissipated"], out["W_reel"], out["W_motor"] = E_diss, W_reel, W_motor
        return out

    def _check_stress(self, t, stress) -> None:
        if not len(stress):
            return
        peak = float(np.max(stress))
        attrs = self.scene.results_attrs
        attrs["stress_peak_Pa"] = max(attrs.get("stress_peak_Pa", 0.0), peak)
        strength = self.p.tether.tensile_strength_Pa
        if peak > strength:
            attrs["stress_warning"] = (f"tether stress {peak:.4g} Pa exceeds the tensile strength "
                                       f"{strength:.4g} Pa at t = {t[int(np.argmax(stress))]:.6g} s")
            if not self._stress_warned:
                self._stress_warned = True
                warnings.warn(attrs["stress_warning"], RuntimeWarning, stacklevel=2)

    def _segment_vectors(self, states, seg):
        d = states.point(seg.end.node, seg.end.local) - states.point(seg.start.node, seg.start.local)
        v = states.point_velocity(seg.end.node, seg.end.local) - states.point_velocity(seg.start.node, seg.start.local)
        return d, v

    def _segment_length(self, states, seg) -> np.ndarray:
        """Length of the tether segment (to the payload's face for the last one), m."""
        d, _ = self._segment_vectors(states, seg)
        return np.linalg.norm(d, axis=1) - seg.extension_m

    def _axial_law(self, seg, L, L_dot, L_cmd, rate):
        """Connector force (tension > 0), dl, w: the same law as the symbolic user function."""
        dl = L - seg.fraction * L_cmd
        w = L_dot - seg.fraction * rate
        F = seg.stiffness * dl + seg.damping * w
        if self.p.tether.tension_only:
            F = np.where(dl > 0.0, np.maximum(F, 0.0), 0.0)
        return F, dl, w

    def _segment_force(self, states, seg, L_cmd, rate) -> np.ndarray:
        d, v = self._segment_vectors(states, seg)
        L = np.linalg.norm(d, axis=1)
        F, _, _ = self._axial_law(seg, L - seg.extension_m, np.einsum("ni,ni->n", d, v) / L, L_cmd, rate)
        return F

    def _integrated_powers(self, t: np.ndarray):
        """E_dissipated, W_reel and W_motor at the sample times t, integrated over this chunk's steps.

        Within a step the command is linear in time (one set-point per step: rate r, ℓ = f·L_cmd linear),
        so per segment and step, with F = k(L − ℓ) + c(L̇ − f r):
        ∫F dt = k(∫L dt − ∫ℓ dt) + c(ΔL − f r h), ∫L dt by the cubic Hermite rule (L and L̇ at both ends,
        4th order), ∫ℓ dt exact; reel work −f r ∫F dt; dissipation c(∫L̇² dt − 2 f r ΔL + f² r² h) with
        ∫L̇² dt by Simpson over pairs of steps (L̇ is smooth across set-point changes). A jump of the
        set-point between steps (a zero-order hold) changes the elastic energy instantly: that jump is
        the reel's work. Steps where a tension-only segment is slack or clipped use the trapezoid.
        """
        n = len(t)
        steps = self._step_states(t)
        if steps is None or n == 0:
            return np.zeros(n), np.zeros(n), np.zeros(n)
        ts = steps.t
        h = np.diff(ts)
        Lm, rate_m = self.command.sampled(ts, "left")       # the set-point of the step ending at ts
        Lp, rate_p = self.command.sampled(ts, "right")      # the set-point of the step starting at ts
        r = rate_p[:-1]                                     # each step's rate
        diss = np.zeros(len(h))
        reel = np.zeros(len(h))
        jump = np.zeros(len(ts))
        tension_only = self.p.tether.tension_only
        for seg in self.segments:
            d, v = self._segment_vectors(steps, seg)
            L_full = np.linalg.norm(d, axis=1)
            Ld = np.einsum("ni,ni->n", d, v) / L_full
            L = L_full - seg.extension_m
            f, k, c = seg.fraction, seg.stiffness, seg.damping
            ell_s, ell_e = f * Lp[:-1], f * Lm[1:]
            dL = np.diff(L)
            int_L = 0.5 * h * (L[:-1] + L[1:]) + h**2 / 12.0 * (Ld[:-1] - Ld[1:])
            int_F = k * (int_L - 0.5 * h * (ell_s + ell_e)) + c * (dL - f * r * h)
            step_reel = -f * r * int_F
            step_diss = c * (_step_integrals(Ld**2, Ld**2, ts) - 2.0 * f * r * dL + (f * r) ** 2 * h)
            if tension_only:
                F_s, dl_s, w_s = self._axial_law(seg, L, Ld, Lp, rate_p)
                F_e, dl_e, w_e = self._axial_law(seg, L, Ld, Lm, rate_m)
                linear_s = (dl_s > 0) & (k * dl_s + c * w_s >= 0)
                linear_e = (dl_e > 0) & (k * dl_e + c * w_e >= 0)
                odd = ~(linear_s[:-1] & linear_e[1:])
                if odd.any():
                    Pd_s = np.where(dl_s > 0, (F_s - k * dl_s) * w_s, 0.0)
                    Pd_e = np.where(dl_e > 0, (F_e - k * dl_e) * w_e, 0.0)
                    step_diss[odd] = (0.5 * h * (Pd_s[:-1] + Pd_e[1:]))[odd]
                    step_reel[odd] = (-0.5 * h * f * r * (F_s[:-1] + F_e[1:]))[odd]
            diss += step_diss
            reel += step_reel
            jump += self._segment_energy(seg, L, Lp) - self._segment_energy(seg, L, Lm)
        for clamp in self.clamps:
            u = self._clamp_local(steps, clamp)
            rho2 = u[:, 1] ** 2 + u[:, 2] ** 2
            ell_p, ell_m = clamp.fraction * Lp + clamp.extra_m, clamp.fraction * Lm + clamp.extra_m
            dVdt_s = -clamp.stiffness_Nm_rad * rho2 * clamp.fraction * rate_p / ell_p**3
            dVdt_e = -clamp.stiffness_Nm_rad * rho2 * clamp.fraction * rate_m / ell_m**3
            reel += 0.5 * h * (dVdt_s[:-1] + dVdt_e[1:])                      # ∂V/∂t of the clamp
            jump += 0.5 * clamp.stiffness_Nm_rad * rho2 * (1.0 / ell_p**2 - 1.0 / ell_m**2)
        for spring in self.rotary:
            if np.any(spring.rotational_damping > 0.0):
                # what the RigidBodySpringDamper's damper sees: A0ᵀ(ω1 − ω0), global ω of both bodies
                w = np.einsum("nji,nj->ni", steps.rotation[spring.node0],
                              steps.omega_global(spring.node1) - steps.omega_global(spring.node0))
                P = np.einsum("ni,i->n", w * w, spring.rotational_damping)
                diss += _step_integrals(P, P, ts)
        P_motor = motor_power(steps)
        jump[-1] = 0.0                       # the set-point at the chunk's end belongs to the next chunk
        E = np.concatenate([[0.0], np.cumsum(diss)]) + self._E_diss
        W = np.concatenate([[0.0], np.cumsum(reel)]) + np.cumsum(jump) + self._W_reel
        Wm = np.concatenate([[0.0], np.cumsum(_step_integrals(P_motor, P_motor, ts))]) + self._W_motor
        rows = np.clip(np.searchsorted(ts, t - 1e-9 * (1.0 + np.abs(t))), 0, len(ts) - 1)
        if np.max(np.abs(ts[rows] - t)) > 1e-6 * (1.0 + np.max(np.abs(t))):
            raise RuntimeError("the recorded steps do not match the sample times")
        self._E_diss, self._W_reel, self._W_motor = float(E[-1]), float(W[-1]), float(Wm[-1])
        self.command.prune(float(ts[-1]))
        return E[rows], W[rows], Wm[rows]

    def _segment_energy(self, seg, L, L_cmd):
        dl = L - seg.fraction * L_cmd
        e = 0.5 * seg.stiffness * dl**2
        return np.where(dl > 0.0, e, 0.0) if self.p.tether.tension_only else e

    def _step_states(self, t: np.ndarray):
        """States at every step of the chunk that ends at t[-1] (the steps the hook recorded, plus the
        current state, which is the chunk's end), or None when nothing was recorded."""
        if not self._steps:
            return None
        data = self.scene.mbs.systemData
        rows = self._steps + [(float(t[-1]), data.GetODE2Coordinates(), data.GetODE2Coordinates_t())]
        self._steps = []
        ts = np.array([r[0] for r in rows])
        return States(self.scene, ts, np.array([r[1] for r in rows]), np.array([r[2] for r in rows]))

    def _clamp_local(self, states, clamp) -> np.ndarray:
        """The clamp target's position in the rotor frame, (n, 3)."""
        d = states.point(clamp.target.node, clamp.target.local) - states.position["rotor"]
        return np.einsum("nji,nj->ni", states.rotation["rotor"], d)

    def elastic_energy(self, states) -> np.ndarray:
        n = len(states.t)
        L_cmd, _ = self.command.sampled(states.t)
        E = np.zeros(n)
        for seg in self.segments:
            L = self._segment_length(states, seg)
            dl = L - seg.fraction * L_cmd
            e = 0.5 * seg.stiffness * dl**2
            E += np.where(dl > 0.0, e, 0.0) if self.p.tether.tension_only else e
        for spring in self.rotary:
            R0, R1 = states.rotation[spring.node0], states.rotation[spring.node1]
            rel = np.einsum("nji,njk->nik", R0, R1)
            angles = Rotation.from_matrix(rel).as_rotvec()
            E += 0.5 * np.einsum("ni,i->n", angles**2, spring.rotational_stiffness)
            if spring.transverse_stiffness:
                d = states.point(spring.node1, spring.local1) - states.point(spring.node0, spring.local0)
                local = np.einsum("nji,nj->ni", R0, d)
                E += 0.5 * spring.transverse_stiffness * (local[:, 1] ** 2 + local[:, 2] ** 2)
        for clamp in self.clamps:
            local = self._clamp_local(states, clamp)
            ell = clamp.fraction * L_cmd + clamp.extra_m
            E += 0.5 * clamp.stiffness_Nm_rad / ell**2 * (local[:, 1] ** 2 + local[:, 2] ** 2)
        if self.straightness is not None:
            E += _straightness_energy(states, self.straightness)
        return E


# ---------------------------------------------------------------------------------------------------
# The straight-line penalty of the axial models (one ObjectGenericODE2, numpy)
# ---------------------------------------------------------------------------------------------------
class StraightLineElement:
    """Force user function of an ObjectGenericODE2 over [rotor, chain nodes…] (positions; rotor rotation).

    V = Σ_k ½ K_k |u_k+ − u_k−|² over interior chain points (u: unit segment directions through the
    hub centre) + Σ_sub-spans ½ k_align |u_root − (±e_x)|² (rotor x axis e_x). Exact gradients; forces act
    at body centres (no torque), the alignment also torques the rotor. Momentum and energy conserving.
    """

    def __init__(self, scene: Scene, line: Straightness):
        self.line = line
        order = ["rotor"] + [n for n in line.nodes if n != "rotor"]
        offsets, index = {}, 0
        self.reference = []
        for name in order:
            node = scene.node(name)
            size = 6 if node.kind == "rigid" else 3
            offsets[name] = index
            ref = np.asarray(scene.mbs.GetNode(node.node)["referenceCoordinates"], float)
            self.reference.append(ref[:size])
            index += size
        self.n_coordinates = index
        self.reference = np.concatenate(self.reference)
        self.pos_index = np.array([[offsets[n] + j for j in range(3)] for n in line.nodes])
        self.pos_flat = self.pos_index.ravel()
        self.K_inner = line.stiffness[1:-1][:, None]
        self.hub = line.hub

    def __call__(self, mbs, t, itemNumber, q, q_t):
        # Kept to few numpy calls: at ~1 µs per call they, not the arithmetic, set the cost.
        q = np.asarray(q) + self.reference
        c = q[self.pos_index]                                   # (m, 3) chain positions
        seg = c[1:] - c[:-1]
        length = np.sqrt((seg * seg).sum(axis=1))
        u = seg / length[:, None]
        ua, ub = u[:-1], u[1:]
        dot = (ua * ub).sum(axis=1)[:, None]
        Fa = self.K_inner * (dot * ua - ub) / length[:-1, None]     # on the inner point j-1
        Fc = self.K_inner * (ua - dot * ub) / length[1:, None]      # on the outer point j+1
        f = np.zeros_like(c)
        f[:-2] = Fa
        f[2:] += Fc
        f[1:-1] -= Fa + Fc
        # rotor alignment with the root segments (hub → first point on each side), scalar arithmetic
        v0, v1, v2 = q[3], q[4], q[5]
        th2 = v0 * v0 + v1 * v1 + v2 * v2
        if th2 < 1e-24:
            sa, ca = 1.0, 0.5
        else:
            th = math.sqrt(th2)
            sa, ca = math.sin(th) / th, (1.0 - math.cos(th)) / th2
        A = ((1 - ca * (v1 * v1 + v2 * v2), -sa * v2 + ca * v0 * v1, sa * v1 + ca * v0 * v2),
             (sa * v2 + ca * v0 * v1, 1 - ca * (v0 * v0 + v2 * v2), -sa * v0 + ca * v1 * v2),
             (-sa * v1 + ca * v0 * v2, sa * v0 + ca * v1 * v2, 1 - ca * (v0 * v0 + v1 * v1)))
        ex, ey, ez = A[0][0], A[1][0], A[2][0]
        k_al = self.line.align_stiffness
        h = self.hub
        tx = ty = tz = 0.0
        for j_far, sgn in ((h + 1, 1.0), (h - 1, -1.0)):
            wx, wy, wz = (u[h] if sgn > 0 else -u[h - 1])
            dx, dy, dz = sgn * ex, sgn * ey, sgn * ez
            wd = wx * dx + wy * dy + wz * dz
            g = k_al / (length[h] if sgn > 0 else length[h - 1])
            Fx, Fy, Fz = g * (dx - wd * wx), g * (dy - wd * wy), g * (dz - wd * wz)
            f[j_far, 0] += Fx
            f[j_far, 1] += Fy
            f[j_far, 2] += Fz
            f[h, 0] -= Fx
            f[h, 1] -= Fy
            f[h, 2] -= Fz
            tx += k_al * (dy * wz - dz * wy)
            ty += k_al * (dz * wx - dx * wz)
            tz += k_al * (dx * wy - dy * wx)
        out = np.zeros(self.n_coordinates)
        out[self.pos_flat] = f.ravel()
        out[3] += A[0][0] * tx + A[1][0] * ty + A[2][0] * tz
        out[4] += A[0][1] * tx + A[1][1] * ty + A[2][1] * tz
        out[5] += A[0][2] * tx + A[1][2] * ty + A[2][2] * tz
        return out


def _straightness_energy(states, line: Straightness) -> np.ndarray:
    c = np.stack([states.position[n] for n in line.nodes], axis=1)     # (n, m, 3)
    seg = np.diff(c, axis=1)
    u = seg / np.linalg.norm(seg, axis=2, keepdims=True)
    E = np.sum(line.stiffness[None, 1:-1] * (1.0 - np.einsum("nij,nij->ni", u[:, :-1], u[:, 1:])), axis=1)
    e = states.rotation["rotor"][:, :, 0]
    h = line.hub
    E += line.align_stiffness * (1.0 - np.einsum("ni,ni->n", u[:, h], e))
    E += line.align_stiffness * (1.0 - np.einsum("ni,ni->n", -u[:, h - 1], -e))
    return E


# ---------------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------------
def _step_integrals(start: np.ndarray, end: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """∫ P dt over each step ts[k] → ts[k+1], given P at each step's start (start[k]) and end (end[k+1]).
    Simpson over pairs of equal steps where P is continuous at the shared row, else the trapezoid."""
    n = len(ts)
    if n < 2:
        return np.zeros(0)
    h = np.diff(ts)
    a, b = start[:-1], end[1:]
    steps = 0.5 * h * (a + b)
    scale = np.maximum(np.abs(a), np.abs(b)).max() + 1e-300
    continuous = np.abs(end[1:-1] - start[1:-1]) <= 1e-9 * scale      # at the inner rows 1 … n−2
    k = np.arange(0, n - 2, 2)
    ok = continuous[k] & (np.abs(h[k] - h[k + 1]) <= 1e-9 * h[k])
    k = k[ok]
    f0, f1, f2 = a[k], b[k], b[k + 1]
    steps[k] = h[k] / 12.0 * (5 * f0 + 8 * f1 - f2)
    steps[k + 1] = h[k] / 12.0 * (-f0 + 8 * f1 + 5 * f2)
    return steps


def _reduced(a: float, b: float) -> float:
    """Reduced mass or inertia a·b/(a + b) (0 if either is 0)."""
    return a * b / (a + b) if a > 0 and b > 0 else 0.0


def _rodrigues(v: np.ndarray) -> np.ndarray:
    th = math.sqrt(float(v @ v))
    if th < 1e-12:
        s, c = 1.0, 0.5
    else:
        s, c = math.sin(th) / th, (1.0 - math.cos(th)) / (th * th)
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + s * K + c * (K @ K)


def _twist_about_x(rel: np.ndarray) -> np.ndarray:
    """Twist angle about the local x axis of relative rotations (n, 3, 3): swing-twist decomposition."""
    quat = Rotation.from_matrix(rel).as_quat()          # x, y, z, w
    return 2.0 * np.arctan2(quat[:, 0], quat[:, 3]) if len(quat) else np.zeros(0)


def _chain_max_frequency(masses: np.ndarray, stiffness: np.ndarray) -> float:
    """Highest eigenfrequency of a free spring-mass chain, rad/s."""
    return float(chain_frequencies(masses, stiffness).max())


def chain_frequencies(masses, stiffness) -> np.ndarray:
    """All eigenfrequencies (ascending, rad/s) of a free spring-mass (or spring-inertia) chain."""
    masses, stiffness = np.asarray(masses, float), np.asarray(stiffness, float)
    n = len(masses)
    Kmat = np.zeros((n, n))
    for i, k in enumerate(stiffness):
        Kmat[i:i + 2, i:i + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    Minv = 1.0 / np.sqrt(masses)
    w2 = np.linalg.eigvalsh(Minv[:, None] * Kmat * Minv[None, :])
    return np.sqrt(np.clip(w2, 0.0, None))


def _clamp_force_function(command: LengthCommand, k_root: float, fraction: float, extra: float,
                          weight_slope: float):
    """One of the two weighted root-clamp RigidBodySpringDampers: force k_root/ℓ1(t)²·w·(0, u_y, u_z) with
    w = 1 + weight_slope·u_x, linear in the body's position along the arm, so that the two weights sum
    to 1 and place the rotor's reaction exactly at the body (see the module docstring)."""
    def clamp_force(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                    rotJ0, rotJ1, offset):
        ell = esym.Real(fraction) * command.symbolic_length(t) + esym.Real(extra)
        k_t = esym.Real(k_root) / (ell * ell)
        w = esym.Real(1.0) + esym.Real(weight_slope) * displacement[0]
        zero = esym.Real(0.0)
        return [zero, k_t * w * displacement[1], k_t * w * displacement[2], zero, zero, zero]
    return clamp_force


__all__ = ["LengthCommand", "Freedoms", "build_tethered_mmet", "TetherModel", "chain_frequencies",
           "NUMERICAL_MODE_RAD_S"]
