"""The tether's highest modes and the default explicit step they allow.

RK44 is stable for ω_max·h below ≈ 2.8; the default step is a fraction of that limit over the highest
mode of the scene: the axial spring-mass chain, the twist spring-inertia chain (torsional models) and
the numerical modes (rotor wobble after mass scaling, alignment, tilt hold, straightness), all placed
at or below 2·:data:`NUMERICAL_MODE_RAD_S`.
"""

from __future__ import annotations

import numpy as np

# Target frequency of every numerical mode (rotor wobble after mass scaling, alignment, tilt hold,
# straightness): above the slow dynamics (spin 5e-3 rad/s, libration, pendular ≈2e-3 rad/s, the
# lowest axial modes 0.3–0.4 rad/s) and below the explicit limit of the physical axial chain.
NUMERICAL_MODE_RAD_S = 1.0
RK44_STABILITY = 2.8           # RK44 is stable for ω_max·h below ≈ 2.8
STEP_FRACTION = 0.8            # default step = STEP_FRACTION · 2.8/ω_max (stable up to ≈ 1)
MAX_STEP_S = 5.0               # the rigid models' orbit accuracy step


def chain_frequencies(masses, stiffness) -> np.ndarray:
    """All eigenfrequencies (ascending, rad/s) of a free spring-mass (or spring-inertia) chain."""
    masses, stiffness = np.asarray(masses, float), np.asarray(stiffness, float)
    n = len(masses)
    K_matrix = np.zeros((n, n))
    for i, k_spring in enumerate(stiffness):
        K_matrix[i:i + 2, i:i + 2] += k_spring * np.array([[1.0, -1.0], [-1.0, 1.0]])
    inv_sqrt_mass = 1.0 / np.sqrt(masses)
    w2 = np.linalg.eigvalsh(inv_sqrt_mass[:, None] * K_matrix * inv_sqrt_mass[None, :])
    return np.sqrt(np.clip(w2, 0.0, None))


def default_step(layout, bodies, numerical_modes: dict[str, float]) -> tuple[float, dict[str, float]]:
    """(default max step s, every mode considered rad/s): axial chain, twist chain, numerical modes (≤ 2 ω_num)."""
    segment_lengths_m = layout.seg_fractions * layout.L0
    axial_masses = np.array([bodies.payload_mass, *layout.point_masses[::-1], bodies.rotor_mass,
                             *layout.point_masses, bodies.payload_mass])
    k_axial = layout.EA / segment_lengths_m
    modes = {**numerical_modes,
             "axial": float(chain_frequencies(axial_masses, np.concatenate([k_axial[::-1], k_axial])).max()),
             "numerical": 2.0 * NUMERICAL_MODE_RAD_S}
    if layout.freedoms.torsion:
        J = [bodies.payload_inertia[0, 0], *bodies.point_axial_J[::-1], bodies.rotor_physical_J[0, 0],
             *bodies.point_axial_J, bodies.payload_inertia[0, 0]]
        tp = layout.params.tether
        k_twist = tp.shear_modulus_Pa * tp.polar_moment_m4 / segment_lengths_m
        modes["twist"] = float(chain_frequencies(np.array(J), np.concatenate([k_twist[::-1], k_twist])).max())
    w_max = max(modes.values())
    return min(MAX_STEP_S, STEP_FRACTION * RK44_STABILITY / w_max), modes
