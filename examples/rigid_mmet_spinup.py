"""Spin up the rigid MMET (thesis §3.6) for a few orbits and print what the motor achieved.

    python examples/rigid_mmet_spinup.py --orbits 4.01
"""

from __future__ import annotations

import argparse

from mmet_mb import Parameters, build, simulate


def main(orbits: float = 4.01, torque_Nm: float = 1e5, reaction: str = "external") -> dict:
    params = Parameters()
    params.motor.torque_Nm = torque_Nm
    params.motor.reaction = reaction
    results = simulate(build("rigid_mmet", params), orbits)
    psi_dot = results["psi_dot"].values
    arm_m = params.motor.radius_m + params.tether.length_m + 0.5 * params.payload.length_m
    omega_end = psi_dot[-1] + params.orbit.mean_motion   # ≈ inertial spin rate on average
    summary = {
        "spin rate relative to the local vertical, start [rad/s]": psi_dot[0],
        "spin rate relative to the local vertical, end [rad/s]": psi_dot[-1],
        "approximate payload tip speed at the end [m/s]": omega_end * arm_m,
        "motor work [J]": float(results["W_motor"][-1]),
    }
    for key, value in summary.items():
        print(f"{key:>55}: {value:.6g}")
    return summary


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=4.01)
    parser.add_argument("--torque", type=float, default=1e5, help="motor torque, N m")
    parser.add_argument("--reaction", choices=("external", "stator"), default="external")
    args = parser.parse_args()
    main(args.orbits, args.torque, args.reaction)
