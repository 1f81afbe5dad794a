"""The massless axial MMET (thesis §4.2): spin-up with an elastic tether, then reel in by 1 %.

Each payload hangs on a massless axial spring-damper (EA/L0 ≈ 133 N/m) and slides along the rotor's
arm axis. The run starts pre-stretched to the spin tension; after ``reel_start_s`` the commanded
unstretched length follows a smooth 1 % reel-in (``build(..., length_command=fn)``), which raises the
spin rate. Prints the axial stretch, the tension and the energy audit.

    python examples/massless_axial.py --orbits 0.5
"""

from __future__ import annotations

import argparse
import math

from mmet_mb import Parameters, build, simulate
from mmet_mb.energy import audit_deviation_J


def main(orbits: float = 0.5, reel_fraction: float = 0.01, reel_start_s: float = 500.0,
         reel_duration_s: float = 1000.0) -> dict:
    params = Parameters()
    L0 = params.tether.length_m

    def length_command(t: float) -> float:
        """Smooth reel-in: L0 → (1 − reel_fraction)·L0 over reel_duration_s (peak rate π/2·ΔL/duration)."""
        s = min(max((t - reel_start_s) / reel_duration_s, 0.0), 1.0)
        return L0 * (1.0 - reel_fraction * 0.5 * (1.0 - math.cos(math.pi * s)))

    scene = build("massless_axial", params, length_command=length_command)
    results = simulate(scene, orbits)
    d = results.ds
    summary = {
        "spin rate relative to the local vertical, start [rad/s]": float(d.psi_dot[0]),
        "spin rate relative to the local vertical, end [rad/s]": float(d.psi_dot[-1]),
        "commanded length at the end [m]": float(d.L_cmd[-1]),
        "axial stretch of payload 1, start / end [m]": (float(d.axial_P1[0]), float(d.axial_P1[-1])),
        "largest tension [N]": float(d.tension_max.max()),
        "work done by the reel [J]": float(d.W_reel[-1]),
        "energy audit, largest deviation [J]": audit_deviation_J(results),
    }
    for key, value in summary.items():
        print(f"{key:>55}: {value}")
    return summary


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=0.5)
    parser.add_argument("--reel-fraction", type=float, default=0.01, help="fraction of L0 reeled in")
    args = parser.parse_args()
    main(args.orbits, args.reel_fraction)
