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

    (the three components above, regrouped so that r is used as one vector, each power of |r| from
    its own norm: the cheapest symbolic tree measured, see ops).
    """
    c = 1.5 * j2 * radius_m * radius_m
    z = r[2]
    # the common factor once (scalar times vector): two powers of |r| in the tree, not three
    return ((-mu * c) * ops.pow(ops.norm(r), -5.0)) * (
        (1.0 - 5.0 * z * z * ops.pow(ops.norm(r), -2.0)) * r + ops.vector((0.0, 0.0, 2.0 * z)))


def gravity_with_j2_acceleration(r, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """Point-mass field plus J2, −μ r/|r|³ + a_J2, m/s²: one expression for both, so a mass whose native
    point-mass connector is switched off costs one connector, not two.

        a = −μ/|r|³ · (1 + c/|r|² (1 − 5z²/|r|²)) r − (0, 0, 2 μ c z/|r|⁵),   c = (3/2) J2 R²
    """
    c = 1.5 * j2 * radius_m * radius_m
    z = r[2]
    along_r = -mu * ops.pow(ops.norm(r), -3.0) * (
        1.0 + c * ops.pow(ops.norm(r), -2.0) * (1.0 - 5.0 * z * z * ops.pow(ops.norm(r), -2.0)))
    return along_r * r + ops.vector((0.0, 0.0, (-2.0 * mu * c) * z * ops.pow(ops.norm(r), -5.0)))


def j2_potential_energy(x, y, z, mass_kg, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """J2 part of the potential energy of a mass at (x, y, z): m μ J2 R² (3 z² − r²)/(2 r⁵), J."""
    r2 = x * x + y * y + z * z
    r = ops.sqrt(r2)
    return mass_kg * mu * j2 * radius_m * radius_m * (3.0 * z * z - r2) / (2.0 * r2 * r2 * r)


__all__ = ["j2_acceleration", "gravity_with_j2_acceleration", "j2_potential_energy"]
