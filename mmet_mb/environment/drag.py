"""Aerodynamic drag on a body or a tether piece in an atmosphere that co-rotates with the Earth.

    v_rel = v − ω_E ẑ × r                                                         (relative wind, m/s)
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

Every law is written as *terms* (s, B): F/ρ = Σ s(v_rel) · B v_rel, with B a constant 3×3 matrix (I, or
the cross-flow projector I − ûûᵀ) and s a scalar of v_rel. The directions â, û are constants of the
frame the wind is given in (the body's frame, :mod:`.install`), so the same terms run on numpy arrays
and in a symbolic tree (:mod:`.ops`). The wind is a tuple of components, and a constant matrix times it
is summed over the matrix's nonzero entries only: in a symbolic tree each component is evaluated where it
is used, so a projector with a zero row (a direction along a frame axis, as every tether piece and body
axis of the built models is) leaves out a whole component.
"""

from __future__ import annotations

import math

import numpy as np

from .ops import NUMPY


def relative_wind(position, velocity, earth_rotation_rad_s: float, pole=None):
    """v − ω_E p̂ × r, m/s, as components; p̂ the Earth's pole in the frame of r and v (None: ECI, ẑ).

    ``position``, ``velocity`` and ``pole`` are indexed by component (numbers, arrays or symbolic).
    """
    r, v, w = position, velocity, earth_rotation_rad_s
    if pole is None:
        return v[0] + w * r[1], v[1] - w * r[0], v[2]
    p = pole
    return (v[0] - w * (p[1] * r[2] - p[2] * r[1]), v[1] - w * (p[2] * r[0] - p[0] * r[2]),
            v[2] - w * (p[0] * r[1] - p[1] * r[0]))


def mean_cylinder_area_m2(radius_m: float, length_m: float) -> float:
    """Orientation-averaged projected area of a solid cylinder, m² (a quarter of its surface)."""
    return 0.25 * (2.0 * math.pi * radius_m**2 + 2.0 * math.pi * radius_m * length_m)


def times(matrix, components) -> tuple:
    """A constant matrix times a vector given by components, summed over the nonzero entries only
    (a row of zeros gives the number 0.0)."""
    rows = []
    for row in np.asarray(matrix, float):
        total = 0.0
        for entry, component in zip(row, components):
            if entry == 0.0:
                continue
            part = component if entry == 1.0 else float(entry) * component
            total = part if isinstance(total, float) and total == 0.0 else total + part
        rows.append(total)
    return tuple(rows)


def norm(components, ops=NUMPY):
    """|x| of a vector given by components (zero numbers left out)."""
    squares = [ops.square(c) for c in components if not (isinstance(c, float) and c == 0.0)]
    total = squares[0]
    for square in squares[1:]:
        total = total + square
    return ops.sqrt(total)


def _projector(direction) -> tuple[np.ndarray, np.ndarray]:
    """(ûûᵀ, I − ûûᵀ) of a unit vector: the along and across parts of a vector."""
    u = np.asarray(direction, float)
    along = np.outer(u, u)
    return along, np.eye(3) - along


def point_drag_terms(wind, drag_coefficient: float, area_m2: float, ops=NUMPY) -> list:
    """A fixed area: s = −½ C_D A |v_rel|, B = I."""
    return [(-0.5 * drag_coefficient * area_m2 * norm(wind, ops), np.eye(3))]


def cylinder_drag_terms(wind, axis, drag_coefficient: float, radius_m: float, length_m: float, ops=NUMPY) -> list:
    """A solid cylinder along ``axis``: A·|v_rel| = 2 r L |v_rel − (v_rel·â)â| + π r² |v_rel·â|, B = I."""
    along, across = _projector(axis)
    area_speed = (2.0 * radius_m * length_m * norm(times(across, wind), ops)
                  + math.pi * radius_m**2 * norm(times(along, wind), ops))
    return [(-0.5 * drag_coefficient * area_speed, np.eye(3))]


def crossflow_drag_terms(wind, direction, drag_coefficient: float, diameter_m: float, length_m: float,
                         ops=NUMPY) -> list:
    """A tether piece along ``direction``: s = −½ C_D d ℓ |v_n|, B = I − ûûᵀ (so B v_rel = v_n)."""
    across = _projector(direction)[1]
    return [(-0.5 * drag_coefficient * diameter_m * length_m * norm(times(across, wind), ops), across)]


def crossflow_drag_along_chord(wind, chord, drag_coefficient: float, diameter_m: float, length_m: float,
                               ops=NUMPY):
    """Cross-flow drag per unit density on a tether piece along a *varying* direction, the chord c
    (components; need not be unit): the law of :func:`crossflow_drag_terms` with
    v_n = v_rel − (v_rel·c) c/|c|² and |v_n|² = |v_rel|² − (v_rel·c)²/|c|², as an ``ops`` vector."""
    along = wind[0] * chord[0] + wind[1] * chord[1] + wind[2] * chord[2]
    chord2 = ops.square(chord[0]) + ops.square(chord[1]) + ops.square(chord[2])
    speed2 = ops.square(wind[0]) + ops.square(wind[1]) + ops.square(wind[2])
    normal_speed = ops.sqrt(ops.abs(speed2 - ops.square(along) / chord2))
    return (-0.5 * drag_coefficient * diameter_m * length_m * normal_speed) * (
        ops.vector(wind) - (along / chord2) * ops.vector(chord))


def force_from_terms(terms, wind, ops=NUMPY, lift=None):
    """Σ s · (lift B) v_rel as an ``ops`` vector: the force per unit density (lift None) or a constant map
    of it, e.g. the 6×3 [I; ρ̃] that gives force and moment about a point at once."""
    total = None
    for scale, matrix in terms:
        mapped = matrix if lift is None else np.asarray(lift, float) @ matrix
        term = scale * ops.vector(times(mapped, wind))
        total = term if total is None else total + term
    return total


__all__ = ["relative_wind", "mean_cylinder_area_m2", "times", "norm", "point_drag_terms", "cylinder_drag_terms",
           "crossflow_drag_terms", "crossflow_drag_along_chord", "force_from_terms"]
