"""The first rung of the ladder: one point mass against the analytic Kepler orbit.

    python examples/kepler_check.py --orbits 4.01
"""

from __future__ import annotations

import argparse

import numpy as np

from mmet_mb import Parameters, build, orbit, simulate


def main(orbits: float = 4.01) -> float:
    params = Parameters()
    results = simulate(build("point_mass", params), orbits)
    o = params.orbit
    exact, _ = orbit.kepler_state_at(results.t, o.semi_major_axis_m, o.eccentricity, o.inclination_rad,
                                     o.raan_rad, o.arg_perigee_rad, o.true_anomaly_rad, o.mu)
    error_m = float(np.linalg.norm(results["r_com"].values - exact, axis=1).max())
    print(f"period {o.period_s:.2f} s, step {results.ds.attrs['step_s']:.3f} s, "
          f"largest position error over Tn = {orbits}: {error_m:.3e} m")
    return error_m


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=4.01)
    main(parser.parse_args().orbits)
