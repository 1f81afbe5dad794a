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


def j2_acceleration(x, y, z, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """The J2 acceleration at ECI position (x, y, z), m, as an ``ops.vector`` (a_x, a_y, a_z), m/s²."""
    r2 = x * x + y * y + z * z
    r = ops.sqrt(r2)
    k = -1.5 * j2 * mu * radius_m * radius_m / (r2 * r2 * r)
    zz = 5.0 * z * z / r2
    return k * ops.vector((x * (1.0 - zz), y * (1.0 - zz), z * (3.0 - zz)))


def gravity_with_j2_acceleration(x, y, z, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """Point-mass field plus J2, −μ r/r³ + a_J2, as an ``ops.vector``, m/s²: one expression for both, so
    a mass whose native point-mass connector is switched off costs one connector, not two.

        a = −μ/r³ · (x (1 + g (1 − 5z²/r²)), y (1 + g (1 − 5z²/r²)), z (1 + g (3 − 5z²/r²))),  g = (3/2) J2 R²/r²
    """
    r2 = x * x + y * y + z * z
    g = 1.5 * j2 * radius_m * radius_m / r2
    zz = 5.0 * z * z / r2
    return (-mu * ops.pow(r2, -1.5)) * ops.vector((x * (1.0 + g * (1.0 - zz)), y * (1.0 + g * (1.0 - zz)),
                                                   z * (1.0 + g * (3.0 - zz))))


def j2_potential_energy(x, y, z, mass_kg, mu: float, j2: float, radius_m: float, ops=NUMPY):
    """J2 part of the potential energy of a mass at (x, y, z): m μ J2 R² (3 z² − r²)/(2 r⁵), J."""
    r2 = x * x + y * y + z * z
    r = ops.sqrt(r2)
    return mass_kg * mu * j2 * radius_m * radius_m * (3.0 * z * z - r2) / (2.0 * r2 * r2 * r)


__all__ = ["j2_acceleration", "gravity_with_j2_acceleration", "j2_potential_energy"]
