"""The bodies of a flexible MMET: rotor (mass-scaled), tether mass points, payloads, in a pre-stretched state.

*Bodies.* Rotor and payloads are RotVecLG rigid bodies; mass points are rigid bodies (tube pieces:
axial inertia ½m(r_o² + r_i²), transverse inertia_factor·m ℓ²/12) where torsion needs their
orientation, else point masses (``discrete_axial``). The transverse inertia only carries the numerical
alignment springs, whose stiffness is chosen as J_t·ω_num², so the step does not depend on the factor;
it adds Σ J_t to the spin inertia, which is why the default 1e-6 stays (measured over Tn = 0.3: ψ moves
by 2e-9 rad between 1e-9 and 1e-6, by 1.7e-6 rad at 1e-3 and 1.7e-4 rad at 0.1).

*Rotor mass scaling* (standard for explicit codes): the rotor's spin inertia (1.2e4 kg m²) is 1e-9 of
the system's, so joined to the tether by the root clamp k_root = 1e7 N m/rad it would wobble at
sqrt(2 k_root/J_rotor) ≈ 41 rad/s, capping the RK44 step at 0.07 s. Its inertia about the two axes
normal to the arm is raised to J' = Σ k_root,eff / ω_num², putting the wobble at ω_num. The added
inertia is ≈ 2e7 kg m², 2–4e-6 of the spin inertia: the spin-up ψ̈ = τ/I changes by that fraction
(1e-5 rad over Tn = 4.01). Gravity still acts on the physical inertia (the gravity points carry the
real rotor's gravity-gradient torque). The rotor starts at its static lead τ/Σk over the tether, so the wobble is not excited.

*Initial state*: elastic coordinates pre-stretched to the static spin tension: each segment carries
T_i = Σ_{outer bodies} m κ x with κ = Ω² + μ/R³ (3 cos²ψ0 cos²α0 − 1) (inertial spin rate Ω plus the
tidal term along the tether), solved by fixed-point iteration; velocities are the rigid spin. A tether
too soft for that balance is refused first (:mod:`.checks`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...gravity import cylinder_inertia, torque_gravity_points
from ...scene import BodyRecord, InitialFrame, Scene, TetherPoint
from ..common import add_point_node, add_rigid_node, combine_parts, point_part, rigid_part
from .checks import check_root_lead, check_tether_holds
from .layout import SUBSPANS, X, Z, TetherLayout
from .modes import NUMERICAL_MODE_RAD_S


@dataclass
class TetherBodies:
    """Mass properties of the built bodies and the pre-stretched initial state."""

    payload_mass: float
    payload_inertia: np.ndarray        # (3, 3) kg m², payload cylinder plus its end piece of tube
    point_axial_J: np.ndarray          # (N,) kg m² about the tether axis
    point_transverse_J: np.ndarray     # (N,) kg m² (numerical, carries the alignment springs)
    rotor_mass: float
    rotor_physical_J: np.ndarray       # (3, 3) kg m² before mass scaling
    rotor_added_J: np.ndarray          # (3, 3) kg m² added about y, z (mass scaling)
    stretch: dict                      # positions (attach points from the hub, m), stretch, tension, kappa
    lead_rad: float                    # the rotor's static lead over the tether


def add_bodies(scene: Scene, layout: TetherLayout, frame: InitialFrame, L_init_m: float,
               initial_torque_Nm: float) -> TetherBodies:
    """Rotor, chain bodies and payloads, pre-stretched for the initial command L_init_m; the viewer's polyline."""
    p, tp = scene.params, scene.params.tether
    rM, hP = p.motor.radius_m, p.payload.length_m
    motor_kg = p.motor.mass_kg * (0.5 if layout.stator_mode else 1.0)
    # Payload: cylinder plus the half-segment end mass at its centre (as in rigid_mmet).
    J_cyl = cylinder_inertia(p.payload.mass_kg, p.payload.radius_m, hP, axis=0)
    pay_parts = [rigid_part(p.payload.mass_kg, np.zeros(3), J_cyl)]
    if layout.payload_end_kg > 0:
        pay_parts.append(point_part(layout.payload_end_kg, np.zeros(3)))
    payload_mass, _, payload_inertia, _ = combine_parts(pay_parts)
    # One gravity point at the payload's centre: its attitude is slaved to the tether line (alignment
    # spring), the gravity-gradient torque about its symmetry axis vanishes and the one about its
    # transverse axes (≤ 2e-4 N m) is negligible against the alignment stiffness (≈ 600 N m/rad);
    # 6 fewer gravity connectors per payload (≈ 10 % of a step). The rotor keeps its quadrupole (its
    # gravity-gradient torque about the arm axis drives the very soft twist) on 4 points of the whole
    # rotor (cylinder and rim masses; gravity.torque_gravity_points) instead of 7 + 2.
    pay_gravity = (np.zeros((1, 3)), np.array([payload_mass]))
    # Mass points: tube pieces.
    ell = layout.seg_fractions * layout.L0
    r_o, r_i = tp.outer_radius_m, tp.inner_radius_m
    point_axial_J = 0.5 * layout.point_masses * (r_o**2 + r_i**2)
    piece = 0.5 * (ell[:-1] + ell[1:]) if layout.N else np.zeros(0)
    point_transverse_J = p.discretisation.inertia_factor * layout.point_masses * piece**2 / 12.0
    stretch = prestretch(layout, frame, payload_mass, L_init_m)
    # Rotor: motor cylinder plus the rim end masses; inertia scaled about y and z (module docstring).
    rotor_parts = [rigid_part(motor_kg, np.zeros(3), cylinder_inertia(motor_kg, rM, p.motor.length_m, axis=2))]
    if layout.rim_end_kg > 0:
        for s in (1.0, -1.0):
            rotor_parts.append(point_part(layout.rim_end_kg, s * rM * X))
    m_rot, _, J_rot, _ = combine_parts(rotor_parts)
    rot_gravity = torque_gravity_points(m_rot, J_rot)
    k_eff = root_stiffness_effective(layout, stretch, L_init_m)
    J_num = J_rot.copy()
    J_needed = 2.0 * k_eff / NUMERICAL_MODE_RAD_S**2
    for axis in (1, 2):
        J_num[axis, axis] = max(J_num[axis, axis], J_needed)
    lead_rad = initial_torque_Nm / (2.0 * k_eff) if k_eff > 0.0 else 0.0
    check_root_lead(p, lead_rad)
    c, s_ = math.cos(lead_rad), math.sin(lead_rad)
    lead = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
    add_rigid_node(scene, "rotor", frame, np.zeros(3), lead, m_rot, J_num, rot_gravity)
    scene.spin_node = "rotor"
    hub_name = "rotor" if layout.stator_mode else "motor"
    scene.hub = hub_name
    scene.bodies.append(BodyRecord(hub_name, "rotor", np.zeros(3), np.eye(3), m_rot, "cylinder", rM,
                                   p.motor.length_m, Z.copy()))
    # Chain bodies; all start with the initial frame's attitude (sub-span 2 points outward along −x).
    rigid_points = layout.freedoms.torsion or layout.freedoms.pendular
    for subspan, sign in SUBSPANS:
        x = stretch["positions"]
        for i in range(layout.N):
            name = layout.point_name(subspan, i)
            at = sign * x[i] * X
            m = float(layout.point_masses[i])
            if rigid_points:
                J = np.diag([point_axial_J[i], point_transverse_J[i], point_transverse_J[i]])
                add_rigid_node(scene, name, frame, at, np.eye(3), m, J, (np.zeros((1, 3)), np.array([m])))
            else:
                add_point_node(scene, name, frame, at, m)
            scene.bodies.append(BodyRecord(name, name, np.zeros(3), np.eye(3), m, "point"))
        name = f"payload{subspan}"
        add_rigid_node(scene, name, frame, sign * (x[-1] + 0.5 * hP) * X, np.eye(3), payload_mass,
                       payload_inertia, pay_gravity)
        scene.bodies.append(BodyRecord(name, name, np.zeros(3), np.eye(3), payload_mass, "cylinder",
                                       p.payload.radius_m, hP, X.copy()))
    _add_polyline(scene, layout)
    return TetherBodies(payload_mass, payload_inertia, point_axial_J, point_transverse_J, m_rot, J_rot.copy(),
                        J_num - J_rot, stretch, lead_rad)


def _add_polyline(scene: Scene, layout: TetherLayout) -> None:
    """The tether polyline for the viewer: rim, mass points, payload face."""
    rM, hP = scene.params.motor.radius_m, scene.params.payload.length_m
    for subspan, sign in SUBSPANS:
        scene.tether_points.append(TetherPoint(f"{subspan}:rim", "rotor", sign * rM * X, subspan))
        for i in range(layout.N):
            name = layout.point_name(subspan, i)
            scene.tether_points.append(TetherPoint(f"{subspan}:{name}", name, np.zeros(3), subspan))
        scene.tether_points.append(TetherPoint(f"{subspan}:payload", f"payload{subspan}", -sign * 0.5 * hP * X,
                                               subspan))


def prestretch(layout: TetherLayout, frame: InitialFrame, payload_mass: float, L_cmd: float) -> dict:
    """Static stretch under spin + tidal acceleration κ x along the tether (fixed point)."""
    p = layout.params
    r = np.linalg.norm(frame.r_com)
    spin = np.linalg.norm(frame.omega)
    u = frame.rotation[:, 0]
    cos_vertical = float(u @ (frame.r_com / r))
    kappa = spin**2 + p.orbit.mu / r**3 * (3.0 * cos_vertical**2 - 1.0)
    rM, hP = p.motor.radius_m, p.payload.length_m
    ell = layout.seg_fractions * L_cmd
    k_seg = layout.EA / ell
    masses = np.append(layout.point_masses, payload_mass)
    offsets = np.zeros(len(masses))
    offsets[-1] = 0.5 * hP                       # payload centre beyond its face
    check_tether_holds(p, kappa, masses, rM + np.cumsum(ell) + offsets, k_seg, ell)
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


def root_stiffness_effective(layout: TetherLayout, stretch: dict, L_cmd: float) -> float:
    """Torsional stiffness the root clamp (or the line alignment) gives the rotor, per sub-span, N m/rad."""
    k_root = layout.params.tether.root_stiffness_Nm_rad
    if k_root <= 0.0:
        return 0.0
    if layout.freedoms.pendular:   # transverse k/ℓ1² at the first attach point, a distance x1 from the hub
        extra = 0.0 if layout.N else 0.5 * layout.params.payload.length_m
        x1, ell1 = stretch["positions"][0] + extra, layout.seg_fractions[0] * L_cmd + extra
        return k_root * (x1 / ell1) ** 2
    return k_root


def unstretched_spin_inertia(layout: TetherLayout, bodies: TetherBodies) -> float:
    """Spin inertia of rotor + tether + payloads about the hub axis with every segment at its unstretched
    nominal length f_i·L0 and the rotor's physical (unscaled) inertia, kg m².

    The flexible models' counterpart of the rigid models' body spin inertia: it sizes the stator
    (``motor.stator_inertia_ratio`` times it) and scales the reported added rotor inertia.
    """
    p = layout.params
    rM, hP = p.motor.radius_m, p.payload.length_m
    x = rM + np.cumsum(layout.seg_fractions * layout.L0)
    I = bodies.rotor_physical_J[2, 2]
    I += 2 * np.sum(layout.point_masses * x[:-1] ** 2)
    I += 2 * (bodies.payload_mass * (x[-1] + 0.5 * hP) ** 2 + bodies.payload_inertia[2, 2])
    return float(I)
