"""Lumping a tether sub-span into mass points (thesis §3.6.2, ch. 5–7; docs/model.md).

Each interior point carries the tube between the midpoints to its neighbours; the two end pieces go
to the rotor and to the payload, so the total mass is exact. With equal spacing ℓ = L0/(N+1) this is
ρAℓ per point and ρAℓ/2 at each end (a trapezoid rule for any integral along the tube).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LumpedSubspan:
    """Mass points of one sub-span. Fractions are of the unstretched length, from the rotor rim."""

    fractions: np.ndarray      # (N,) in (0, 1)
    point_masses_kg: np.ndarray  # (N,)
    rim_end_mass_kg: float     # piece between the rim and the first point, lumped into the rotor
    payload_end_mass_kg: float  # piece between the last point and the payload, lumped into the payload

    @property
    def total_mass_kg(self) -> float:
        return float(self.point_masses_kg.sum() + self.rim_end_mass_kg + self.payload_end_mass_kg)

    @property
    def segment_fractions(self) -> np.ndarray:
        """Unstretched length of each segment rim→m1→…→mN→payload, as fractions of L0 (N+1,)."""
        return np.diff(np.concatenate([[0.0], self.fractions, [1.0]]))


def lump_subspan(line_density_kg_m: float, length_m: float, fractions) -> LumpedSubspan:
    """Lump a uniform sub-span of ``length_m`` at the given fractional positions (strictly increasing)."""
    f = np.asarray(fractions, float)
    if f.size == 0:
        half = 0.5 * line_density_kg_m * length_m
        return LumpedSubspan(f, f.copy(), half, half)
    edges = np.concatenate([[0.0], 0.5 * (f[1:] + f[:-1]), [1.0]])
    rim_piece = 0.5 * f[0]
    payload_piece = 0.5 * (1.0 - f[-1])
    lower = np.concatenate([[rim_piece], edges[1:-1]])
    upper = np.concatenate([edges[1:-1], [1.0 - payload_piece]])
    masses = line_density_kg_m * length_m * (upper - lower)
    return LumpedSubspan(f, masses, line_density_kg_m * length_m * rim_piece,
                         line_density_kg_m * length_m * payload_piece)
