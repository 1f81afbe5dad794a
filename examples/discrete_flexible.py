"""The discretised flexible MMET (thesis ch. 7): 2 × N mass points, root clamp, bending and twist.

Spins the default MMET up for a fraction of an orbit and prints what the thesis' chapter-7 figures
show: the axial, pendular (in- and out-of-plane) and torsional displacements of m1 and P1, the peak
tether stress against the strength, and the energy audit. A small out-of-plane tilt of the initial
spin axis (``alpha_rad``) makes the out-of-plane pendular motion visible.

    python examples/discrete_flexible.py --orbits 0.5 --points 5
"""

from __future__ import annotations

import argparse

from mmet_mb import Parameters, build, simulate
from mmet_mb.energy import audit_deviation_J


def main(orbits: float = 0.25, points: int = 5, alpha_rad: float = 0.01) -> dict:
    params = Parameters()
    params.discretisation.points_per_subspan = points
    params.initial.alpha_rad = alpha_rad
    results = simulate(build("discrete_flexible", params), orbits)
    d = results.ds

    def span(name: str) -> tuple[float, float]:
        return float(d[name].min()), float(d[name].max())
    summary = {
        "axial displacement of m1 [m]": span("axial_m1"),
        "axial displacement of P1 [m]": span("axial_P1"),
        "in-plane pendular angle of m1's segment [rad]": span("pendular_xy_m1"),
        "out-of-plane pendular angle of P1's segment [rad]": span("pendular_zy_P1"),
        "twist of P1 relative to the rotor [rad]": span("torsion_P1"),
        "peak stress / tensile strength": d.attrs["stress_peak_Pa"] / params.tether.tensile_strength_Pa,
        "energy dissipated by the dampers [J]": float(d.E_dissipated[-1]),
        "energy audit, largest deviation [J]": audit_deviation_J(results),
    }
    for key, value in summary.items():
        print(f"{key:>50}: {value}")
    return summary


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=0.25)
    parser.add_argument("--points", type=int, default=5, help="mass points per sub-span")
    parser.add_argument("--alpha", type=float, default=0.01, help="initial out-of-plane angle, rad")
    args = parser.parse_args()
    main(args.orbits, args.points, args.alpha)
