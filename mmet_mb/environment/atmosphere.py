"""An exponential atmosphere from a published table: ρ(h) = ρ0 exp(−(h − h0)/H) in the band h0 ≤ h < h1.

The table is Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., 2013, Table 8-4
("Exponential Atmospheric Model", base altitudes, nominal densities and scale heights from CIRA-72
and the U.S. Standard Atmosphere 1976). Above 1000 km the last band continues; below 0 km the first.
The altitude is h = |r| − ``orbit.earth_radius_m`` (a spherical Earth, the same surface as the
re-entry floor); Vallado's altitudes are above the ellipsoid, a difference of up to 21 km at the poles
that a spherical-Earth model accepts. Units: km in the table, m and kg/m³ in the functions.
"""

from __future__ import annotations

import math

import numpy as np

from .ops import NUMPY

# (base altitude h0 km, nominal density ρ0 kg/m³, scale height H km), Vallado (2013) Table 8-4.
VALLADO_TABLE_8_4 = (
    (0.0, 1.225, 7.249), (25.0, 3.899e-2, 6.349), (30.0, 1.774e-2, 6.682), (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382), (60.0, 3.206e-4, 7.714), (70.0, 8.770e-5, 6.549), (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382), (100.0, 5.297e-7, 5.877), (110.0, 9.661e-8, 7.263), (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636), (140.0, 3.845e-9, 16.149), (150.0, 2.070e-9, 22.523),
    (180.0, 5.464e-10, 29.740), (200.0, 2.789e-10, 37.105), (250.0, 7.248e-11, 45.546),
    (300.0, 2.418e-11, 53.628), (350.0, 9.518e-12, 53.298), (400.0, 3.725e-12, 58.515),
    (450.0, 1.585e-12, 60.828), (500.0, 6.967e-13, 63.822), (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667), (800.0, 1.170e-14, 124.64), (900.0, 5.245e-15, 181.05),
    (1000.0, 3.019e-15, 268.00),
)


def exponential_density(altitude_m, ops=NUMPY):
    """ρ(h), kg/m³, of Vallado's Table 8-4 at altitude h (m)."""
    return density_at_radius(altitude_m, 0.0, ops)


def density_at_radius(radius_m, earth_radius_m: float, ops=NUMPY):
    """ρ, kg/m³, at the distance |r| from the Earth's centre: altitude h = |r| − R_E.

    Written as ρ = exp(c_k − h/H_k) with c_k = ln ρ0_k + h0_k/H_k, one nested selection from the top band
    down: Exudyn's IfThenElse evaluates only the branch it takes (measured), so an altitude meets its
    band after the comparisons with the bands above it and one exponential is evaluated.
    """
    altitude = radius_m - earth_radius_m
    if ops is NUMPY:
        # the same band and the same arithmetic, picked by a sorted search instead of 27 where's
        k = np.clip(np.searchsorted(_BASE_RADII_M + earth_radius_m, radius_m, side="right") - 1, 0, None)
        return np.exp(_C[k] - altitude * _INVERSE_SCALE[k])
    c, inverse_scale = _band_constants(0)
    density = ops.exp(c - altitude * inverse_scale)
    for k in range(1, len(VALLADO_TABLE_8_4)):
        c, inverse_scale = _band_constants(k)
        density = ops.where(radius_m >= earth_radius_m + 1e3 * VALLADO_TABLE_8_4[k][0],
                            ops.exp(c - altitude * inverse_scale), density)
    return density


def _band_constants(k: int) -> tuple[float, float]:
    """(ln ρ0 + h0/H, 1/H) of band k, in kg/m³ and m."""
    base_km, density, height_km = VALLADO_TABLE_8_4[k]
    return math.log(density) + base_km / height_km, 1.0 / (1e3 * height_km)


_BASE_RADII_M = np.array([1e3 * row[0] for row in VALLADO_TABLE_8_4])
_C, _INVERSE_SCALE = (np.array(column) for column in zip(*(_band_constants(k) for k in range(len(VALLADO_TABLE_8_4)))))

__all__ = ["VALLADO_TABLE_8_4", "exponential_density", "density_at_radius"]
