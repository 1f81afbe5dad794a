"""Where a plan cannot go: the tether's strength caps the spin rate, and so every element a release raises.

The root of each sub-span carries the centripetal load of its payload and of the tube outside it. At
inertial spin rate ω (rad/s), for payload mass m_P at arm d, tube line density λ from the hub radius
r_M to r_M + L0: T_root = ω² (m_P d + λ ((r_M + L0)² − r_M²) / 2), so the stress T_root / A reaches the
strength σ_u at ω_max = sqrt(σ_u A / (m_P d + λ ((r_M + L0)² − r_M²) / 2)). (The gravity gradient adds
3 n² of the same load along the local vertical, < 0.1 % here, and is left out.) The best a release at
ω_max can do is the cut at the chosen θ of the parameters' orbit with the payload moving forward
(:func:`element_at_spin`).
"""

from __future__ import annotations

import math

import numpy as np

from ..builders.rigid import payload_arm_m
from ..orbit import local_orbit_frame, state_from_elements
from ..parameters import Parameters
from .targets import achieved_elements


def max_spin_rate(params: Parameters) -> float:
    """ω_max (rad/s, inertial): the spin at which the tether root's stress reaches the tensile strength."""
    t = params.tether
    r_hub, outer = params.motor.radius_m, params.motor.radius_m + t.length_m
    load_per_omega2 = params.payload.mass_kg * payload_arm_m(params) + 0.5 * t.line_density_kg_m * (outer**2 - r_hub**2)
    return math.sqrt(t.tensile_strength_Pa * t.area_m2 / load_per_omega2)


def root_stress_Pa(params: Parameters, omega_rad_s: float) -> float:
    """The tether root's stress (Pa) at inertial spin rate ω (the same load as :func:`max_spin_rate`)."""
    return params.tether.tensile_strength_Pa * (omega_rad_s / max_spin_rate(params)) ** 2


def element_at_spin(params: Parameters, payload: str, psi: float, theta: float, omega_rad_s: float) -> dict:
    """The payload's two-body elements if cut at θ of the parameters' orbit with ψ₁ = ``psi`` at spin ω."""
    o = params.orbit
    r, v = state_from_elements(o.semi_major_axis_m, o.eccentricity, o.inclination_rad, o.raan_rad,
                               o.arg_perigee_rad, theta, o.mu)
    radial, along, normal = local_orbit_frame(r, v)
    sign = 1.0 if payload == "payload1" else -1.0
    u = sign * (math.cos(psi) * radial + math.sin(psi) * along)
    d = payload_arm_m(params)
    return achieved_elements(r + d * u, v + omega_rad_s * d * np.cross(normal, u), o.mu)
