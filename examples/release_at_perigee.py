"""Spin up the default MMET, then release both payloads at the next perigee with payload 1 at the top.

The rigid MMET (thesis §3.6, default parameters) spins up under the motor torque for Tn = 4.01 orbits.
The next perigee after that is the one at Tn = 5, so the search starts half an orbit on (Tn = 4.5)
and takes, of the ψ = 0 crossings (payload 1 on the outward local vertical) during the pass through
the true-anomaly window θ ∈ [−0.9, 0.9] rad, the one nearest perigee. ψ = 0 crossings come about
1.7 rad of θ apart near perigee at this spin rate, so the release can be up to ≈ 0.85 rad from the
perigee itself; the motor keeps running until the cut. After the cut every body flies freely (one
orbit of the longest new orbit), and the payloads' osculating orbits are printed.

    python examples/release_at_perigee.py                    # prints the release table
    python examples/release_at_perigee.py --plot orbits.png  # and draws the orbits
"""

from __future__ import annotations

import argparse
import math

from mmet_mb import Parameters
from mmet_mb.figures import plot_release_orbits
from mmet_mb.release import ReleaseWhen, release_table, simulate_with_release
from mmet_mb.results import Results


def main(spin_up_orbits: float = 4.01, model: str = "rigid_mmet", window_rad: float = 0.9,
         plot: str | None = None) -> Results:
    params = Parameters()
    T = params.orbit.period_s
    next_perigee = math.floor(spin_up_orbits) + 1            # Tn of the next perigee passage
    condition = ReleaseWhen(psi=0.0, theta_window=(-window_rad, window_rad), payload=1,
                            not_before_s=(next_perigee - 0.5) * T, pick="nearest")
    results = simulate_with_release(model, params, orbits=next_perigee + 0.5, release=condition,
                                    after_orbits="longest")
    print(release_table(results))
    if plot:
        print(f"orbits plot → {plot_release_orbits(results, plot)}")
    return results


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=4.01, help="spin-up span Tn before the search (default 4.01)")
    parser.add_argument("--model", default="rigid_mmet")
    parser.add_argument("--window", type=float, default=0.9, help="half-width of the true-anomaly window, rad")
    parser.add_argument("--plot", metavar="PNG", help="also draw the orbits into this file")
    args = parser.parse_args()
    main(args.orbits, args.model, args.window, args.plot)
