"""Aerodynamic drag on a body or a tether piece in an atmosphere that co-rotates with the Earth.

    v_rel = v − ω_E ẑ × r = (v_x + ω_E y, v_y − ω_E x, v_z)                     (relative wind, m/s)
    F     = −½ ρ(h) C_D A |v_rel| v_rel                                          (N)

(Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., 2013, eq. 8-30.) The projected
area A depends on the shape and its attitude against the wind direction ŵ = v_rel/|v_rel|:

* a solid cylinder of radius r, length L, axis â:  A = 2 r L √(1 − (â·ŵ)²) + π r² |â·ŵ|  (its silhouette:
  the side rectangle plus the end disc, exact for any attitude);
* a point that stands for a body without an attitude (dumbbell payloads): the orientation-average of
  that cylinder, A = (2π r² + 2π r L)/4 (Cauchy: the mean projected area of a convex body is a quarter of
  its surface);
* a tether piece of diameter d and length ℓ along û: only the cross-flow component counts
  (the independence principle), F = −½ ρ C_D d ℓ |v_n| v_n with v_n = v_rel − (v_rel·û) û.

Every function takes components (x, y, z) so that it runs on numpy arrays and on symbolic expressions
(:mod:`mmet_mb.environment.ops`).
"""

from __future__ import annotations

import math

from .ops import NUMPY


def relative_wind(position, velocity, earth_rotation_rad_s: float):
    """v − ω_E ẑ × r, m/s, as a component tuple."""
    # indexing, not unpacking: symbolic vectors do not iterate
    x, y, vx, vy, vz = position[0], position[1], velocity[0], velocity[1], velocity[2]
    return vx + earth_rotation_rad_s * y, vy - earth_rotation_rad_s * x, vz


def _norm(v, ops):
    return ops.sqrt(ops.square(v[0]) + ops.square(v[1]) + ops.square(v[2]))


def mean_cylinder_area_m2(radius_m: float, length_m: float) -> float:
    """Orientation-averaged projected area of a solid cylinder, m² (a quarter of its surface)."""
    return 0.25 * (2.0 * math.pi * radius_m**2 + 2.0 * math.pi * radius_m * length_m)


def point_drag(wind, density, drag_coefficient: float, area_m2: float, ops=NUMPY):
    """F = −½ ρ C_D A |v_rel| v_rel, N, for a fixed area (an ``ops.vector``)."""
    return (-0.5 * drag_coefficient * area_m2 * density * _norm(wind, ops)) * ops.vector(wind)


def cylinder_drag(wind, axis, density, drag_coefficient: float, radius_m: float, length_m: float, ops=NUMPY):
    """Drag on a solid cylinder with unit axis ``axis`` (components), N: silhouette area against the wind."""
    speed2 = ops.square(wind[0]) + ops.square(wind[1]) + ops.square(wind[2])
    along = wind[0] * axis[0] + wind[1] * axis[1] + wind[2] * axis[2]      # |v_rel| (â·ŵ)
    across = ops.sqrt(ops.abs(speed2 - ops.square(along)))               # |v_rel| √(1 − (â·ŵ)²)
    # A·|v_rel| = 2 r L |v_rel| √(1 − (â·ŵ)²) + π r² |v_rel| |â·ŵ|
    area_speed = 2.0 * radius_m * length_m * across + math.pi * radius_m**2 * ops.abs(along)
    return (-0.5 * drag_coefficient * density * area_speed) * ops.vector(wind)


def crossflow_drag(wind, direction, density, drag_coefficient: float, diameter_m: float, length_m: float,
                   ops=NUMPY):
    """Cross-flow drag on a tether piece along the unit vector ``direction``, N.

    With s = v_rel·û: |v_n| = √(|v_rel|² − s²) and v_n = v_rel − s û (s once per use, see ops).
    """
    speed2 = ops.square(wind[0]) + ops.square(wind[1]) + ops.square(wind[2])
    along = wind[0] * direction[0] + wind[1] * direction[1] + wind[2] * direction[2]
    normal_speed = ops.sqrt(ops.abs(speed2 - ops.square(along)))
    factor = -0.5 * drag_coefficient * diameter_m * length_m * density * normal_speed
    return factor * (ops.vector(wind) - along * ops.vector(direction))


__all__ = ["relative_wind", "mean_cylinder_area_m2", "point_drag", "cylinder_drag", "crossflow_drag"]
