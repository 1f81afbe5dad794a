"""The flexible tether's layout as the mode map sees it: what the builder made, read from a built scene.

Masses and inertias come from the scene's node records (the builder's own lumping, rim and payload end
pieces, the rotor's mass scaling); the spring constants are the connectors' laws (docs/model.md):
axial EA/ℓ_i, bending E·I/ℓ_i between neighbouring bodies (none at the root, where the clamp acts),
twist G·J/ℓ_i, and the root clamp k_root/ℓ_1² on the first body's transverse position in the rotor frame.
The last axial spring acts at the payload's centre, h_P/2 beyond the tether's end (a rigid extension).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..discretisation import lump_subspan
from ..errors import ParameterError
from ..parameters import Parameters, subspan_positions

FLEXIBLE_MODELS = ("discrete_flexible", "massless_flexible")


@dataclass(frozen=True)
class ChainLayout:
    """One symmetric tether: the rotor and, per sub-span, N mass points and the payload (outward order)."""

    model: str
    rotor_mass_kg: float
    rotor_inertia_kgm2: np.ndarray     # (3,) about the arm (x), in-plane tilt axis (y), spin axis (z)
    masses_kg: np.ndarray              # (N+1,) m_1 … m_N, payload (with its end piece)
    twist_inertia_kgm2: np.ndarray     # (N+1,) about the tether axis
    segment_length_m: np.ndarray       # (N+1,) unstretched ℓ_i, rim → m_1 → … → payload's face
    extension_m: np.ndarray            # (N+1,) rigid part after each segment (h_P/2 for the last)
    axial_stiffness_N_m: np.ndarray    # (N+1,) EA/ℓ_i
    bending_stiffness_Nm_rad: np.ndarray  # (N+1,) between body i−1 and body i (0 for the first)
    twist_stiffness_Nm_rad: np.ndarray    # (N+1,) G·J/ℓ_i
    clamp_stiffness_N_m: float         # k_root/ℓ_1² (ℓ_1 to the first body's attach point)
    rim_radius_m: float
    mu_m3_s2: float
    mean_motion_rad_s: float
    mean_tidal_rad2_s2: float          # orbit average of μ/R³ = n²/(1 − e²)^{3/2}
    eccentricity: float

    @property
    def points_per_subspan(self) -> int:
        return len(self.masses_kg) - 1


def chain_layout(p: Parameters, model: str = "discrete_flexible") -> ChainLayout:
    """The layout of a flexible model with parameters p (builds the scene once to read its bodies)."""
    if model not in FLEXIBLE_MODELS:
        raise ParameterError(f"model must be one of {', '.join(FLEXIBLE_MODELS)} for the mode map (got {model!r})")
    if p.motor.reaction != "external":
        raise ParameterError("motor.reaction must be 'external' for the mode map (the stator is not modelled)")
    from ..models import build           # the scene is the truth about masses and inertias

    scene = build(model, p)
    t = p.tether
    fractions = subspan_positions(p) if model == "discrete_flexible" else []
    segment_fractions = lump_subspan(t.line_density_kg_m, t.length_m, fractions).segment_fractions
    N = len(fractions)
    names = [f"m{i + 1}" for i in range(N)] + ["payload1"]
    nodes = [scene.node(name) for name in names]
    rotor = scene.node("rotor")
    ell = segment_fractions * t.length_m
    extension = np.zeros(N + 1)
    extension[-1] = 0.5 * p.payload.length_m
    bending = t.youngs_modulus_Pa * t.area_moment_m4 / ell
    bending[0] = 0.0
    ell1 = ell[0] + extension[0]          # to the first body's attach point (the payload's centre if N = 0)
    o = p.orbit
    return ChainLayout(
        model=model,
        rotor_mass_kg=rotor.mass_kg,
        rotor_inertia_kgm2=np.diag(rotor.inertia_local).copy(),
        masses_kg=np.array([n.mass_kg for n in nodes]),
        twist_inertia_kgm2=np.array([n.inertia_local[0, 0] for n in nodes]),
        segment_length_m=ell,
        extension_m=extension,
        axial_stiffness_N_m=t.youngs_modulus_Pa * t.area_m2 / ell,
        bending_stiffness_Nm_rad=bending,
        twist_stiffness_Nm_rad=t.shear_modulus_Pa * t.polar_moment_m4 / ell,
        clamp_stiffness_N_m=t.root_stiffness_Nm_rad / ell1**2,
        rim_radius_m=p.motor.radius_m,
        mu_m3_s2=o.mu,
        mean_motion_rad_s=o.mean_motion,
        mean_tidal_rad2_s2=o.mean_motion**2 / (1.0 - o.eccentricity**2) ** 1.5,
        eccentricity=o.eccentricity,
    )
