"""20 orbits of the rigid MMET with J2 and drag, then a release at perigee, against the same run without them.

Default parameters on an orbit inclined by 30° (so that J2 turns both the node and the perigee), the motor
spinning the tether up. After ``orbits`` the payloads are released at the next ψ = 0 crossing (payload 1
on the outward local vertical) nearest the perigee. With J2 the perigee has moved: the true-anomaly
window of the search is centred on the perigee's position predicted by the first-order secular rates
(docs/model.md §9), and the printed table shows where the centre of mass's osculating perigee really
is at the cut, and the payloads' orbits, with and without the environment.

    python examples/environment_release.py            # 20 orbits, prints the comparison
"""

from __future__ import annotations

import argparse
import math

from mmet_mb import Parameters
from mmet_mb.release import ReleaseWhen, simulate_with_release


def perigee_shift_rad(params: Parameters, t_s: float) -> float:
    """First-order secular motion of the perigee's in-plane angle from the node-fixed x axis, rad: ω̇ t
    plus the node's share seen in the initial perifocal frame, Ω̇ cos i · t (Vallado 2013, eqs. 9-41, 9-42)."""
    o, env = params.orbit, params.environment
    p_semi = o.semi_major_axis_m * (1 - o.eccentricity**2)
    factor = o.mean_motion * env.j2_coefficient * (env.j2_reference_radius_m / p_semi) ** 2
    cos_i = math.cos(o.inclination_rad)
    return (0.75 * factor * (5 * cos_i**2 - 1) - 1.5 * factor * cos_i * cos_i) * t_s


def run(orbits: float, environment: bool, window_rad: float):
    params = Parameters()
    params.orbit.inclination_rad = math.radians(30.0)
    params.environment.j2 = params.environment.drag = environment
    T = params.orbit.period_s
    next_perigee = math.floor(orbits) + 1
    centre = perigee_shift_rad(params, next_perigee * T) if environment else 0.0
    centre = math.remainder(centre, 2 * math.pi)
    condition = ReleaseWhen(psi=0.0, theta_window=(centre - window_rad, centre + window_rad), payload=1,
                            not_before_s=(next_perigee - 0.5) * T, pick="nearest")
    return simulate_with_release("rigid_mmet", params, orbits=next_perigee + 0.5, release=condition,
                                 after_orbits=0.2, warn=False)


ROWS = (("release time [orbits]", "release_orbits", 1.0), ("CoM argument of perigee at the cut [deg]", "release_system_argp_rad", 180 / math.pi),
        ("CoM ascending node at the cut [deg]", "release_system_raan_rad", 180 / math.pi),
        ("CoM semi-major axis at the cut [km]", "release_system_a_m", 1e-3),
        ("payload 1 perigee radius [km]", "release_payload1_r_per_m", 1e-3), ("payload 1 apogee radius [km]", "release_payload1_r_apo_m", 1e-3),
        ("payload 2 perigee radius [km]", "release_payload2_r_per_m", 1e-3), ("payload 2 apogee radius [km]", "release_payload2_r_apo_m", 1e-3),
        # J2 mean elements (Brouwer–Lyddane, docs/model.md §9): only with J2, NaN in the point-mass column
        ("CoM mean argument of perigee at the cut [deg]", "release_system_mean_argp_rad", 180 / math.pi),
        ("payload 1 mean semi-major axis [km]", "release_payload1_mean_a_m", 1e-3),
        ("payload 1 mean eccentricity", "release_payload1_mean_e", 1.0),
        ("payload 2 mean semi-major axis [km]", "release_payload2_mean_a_m", 1e-3),
        ("payload 2 mean eccentricity", "release_payload2_mean_e", 1.0))


def main(orbits: float = 20.0, window_rad: float = 0.9) -> dict:
    """Both runs; returns {row: (without, with)} and prints it as a markdown table."""
    plain, env = run(orbits, False, window_rad), run(orbits, True, window_rad)
    table = {label: (float(plain.ds.attrs.get(key, math.nan)) * scale, float(env.ds.attrs[key]) * scale)
             for label, key, scale in ROWS}
    table["drag work until the cut [MJ]"] = (0.0, float(env["W_drag"].values[
        int(abs(env.t - float(env.ds.attrs["release_time_s"])).argmin())]) * 1e-6)
    print("| quantity | point-mass field | J2 + drag |\n|---|---:|---:|")
    for label, (a, b) in table.items():
        print(f"| {label} | {a:.4f} | {b:.4f} |")
    return table


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=20.0, help="spin-up span Tn before the search (default 20)")
    parser.add_argument("--window", type=float, default=0.9, help="half-width of the true-anomaly window, rad")
    args = parser.parse_args()
    main(args.orbits, args.window)
