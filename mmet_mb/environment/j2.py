"""The Earth's J2 zonal term: acceleration and potential energy on a mass at r = (x, y, z), frame +Z the pole.

The oblate Earth's potential to the J2 term (Vallado, *Fundamentals of Astrodynamics and Applications*,
4th ed., 2013, eq. 8-41; Montenbruck & Gill, *Satellite Orbits*, 2000, eq. 3.30) is

    U(r) = −μ/r · [1 − J2 (R/r)² P2(z/r)],   P2(s) = (3 s² − 1)/2,

with R the reference radius of J2 (``environment.j2_reference_radius_m``), so the J2 part of the potential
energy of a mass m is  m μ J2 R² (3 z² − r²) / (2 r⁵)  and its acceleration −∇ of that per unit mass:

    a_x = −(3/2) J2 μ R²/r⁵ · x (1 − 5 z²/r²)
    a_y = −(3/2) J2 μ R²/r⁵ · y (1 − 5 z²/r²)
    a_z = −(3/2) J2 μ R²/r⁵ · z (3 − 5 z²/r²)

The pole is the frame's +Z axis: the orbit's inclination (``orbit.inclination_rad``) is measured from
+Z and its ascending node (``orbit.raan_rad``) from +X in the XY plane, which is then the equator.
Units: m, m/s², J. The point-mass part −μ m r/r³ stays with Exudyn's native gravity connector.
"""

from __future__ import annotations

from .ops import NUMPY


def j2_acceleration(r, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """The J2 acceleration at the ECI position vector r (an ``ops`` vector, m), m/s²:

        a_J2 = −μ c/|r|⁵ · ((1 − 5z²/|r|²) r + (0, 0, 2z)),   c = (3/2) J2 R²

    (the three components above, regrouped so that r is used as one vector; |r|² as r·r and one power
    of it: the cheapest symbolic tree measured, see ops).
    """
    c = 1.5 * j2 * radius_m * radius_m
    z, r2 = r[2], ops.dot(r, r)
    return ((-mu * c) * ops.pow(r2, -2.5)) * ((1.0 - 5.0 * z * z / r2) * r + ops.vector((0.0, 0.0, 2.0 * z)))


def gravity_and_j2_force(r, gravity_mass_kg: float, j2_mass_kg: float, mu: float, j2: float, radius_m: float,
                         ops=NUMPY):
    """Point-mass field on ``gravity_mass_kg`` plus J2 on ``j2_mass_kg`` at the same point, N: one expression
    for both, so a point whose native point-mass connector is switched off costs one connector, not two.
    The masses differ where a node's J2 set reweights its gravity points (pieces.j2_points).

        F = −μ/|r|³ · ((m_g + k/|r|² (1 − 5z²/|r|²)) r + (0, 0, 2kz/|r|²)),   k = m_J2 c,  c = (3/2) J2 R²

    (the field's factor μ/|r|³ taken out of the J2 part too: one power of r·r in the tree; 0.1 µs less
    per evaluation than a power per term, measured).
    """
    k = j2_mass_kg * 1.5 * j2 * radius_m * radius_m
    z, r2 = r[2], ops.dot(r, r)
    return (-mu * ops.pow(r2, -1.5)) * ((gravity_mass_kg + k / r2 * (1.0 - 5.0 * z * z / r2)) * r
                                        + ops.vector((0.0, 0.0, 2.0 * k * z / r2)))


def j2_potential_energy(x, y, z, mass_kg, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """J2 part of the potential energy of a mass at (x, y, z): m μ J2 R² (3 z² − r²)/(2 r⁵), J."""
    r2 = x * x + y * y + z * z
    r = ops.sqrt(r2)
    return mass_kg * mu * j2 * radius_m * radius_m * (3.0 * z * z - r2) / (2.0 * r2 * r2 * r)


__all__ = ["j2_acceleration", "gravity_and_j2_force", "j2_potential_energy"]
