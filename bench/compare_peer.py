"""The rigid models against a hand-written scipy model of the planar dumbbell MMET: a cost ratio.

The peer is what one would write without a multibody engine: the dumbbell_mmet of docs/model.md
(two payload point masses at ±d on a rigid massless tether, the motor facility's point mass at the
centre, a constant motor torque) restricted to the orbital plane. State: centre-of-mass position and
velocity (x, y, ẋ, ẏ) and the inertial tether angle and rate (φ, φ̇); central gravity on each of the
three masses, exact; the torque of that gravity about the centre plus the motor torque over the
spin inertia. Integrated by scipy's ``solve_ivp`` (DOP853 at its tightest tolerance, see RTOL), with
scalar Python arithmetic in the right-hand side (the cheapest a Python RHS gets), sampled at the
same 400 samples per orbit as the mmet_mb runs.

The peer's accuracy is stated next to its time: its ψ and R at Tn = 4.01 against dumbbell_mmet's
(an independent check of both: different formulation, integrator and code).

Both run in this one process, in turn (peer, each model, peer, ...), ``--repeats`` times; the figure is
the median over the repeats of each pair's CPU-time ratio (CPU time, so another job on the machine
slows both alike and the ratio holds). Each model's integration alone (its steps in one Exudyn solve,
no Python: bench/floor_rigid.py) is timed too: the best ratio a run loop could reach.

    python bench/compare_peer.py [--orbits 100.01] [--repeats 3] [--models rigid_mmet,dumbbell_mmet]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

from floor_rigid import bare_integration          # bench/: the script's own directory
from mmet_mb import Parameters, build, simulate
from mmet_mb.builders.rigid import payload_arm_m
from mmet_mb.orbit import spin_angle, time_of_orbits

# scipy's smallest rtol (100 machine epsilons): needed for the peer's ψ to agree with dumbbell_mmet at
# Tn = 4.01 as closely as dumbbell_mmet's own step error (3e-7 rad); at rtol 1e-10 they differ by 4e-3 rad.
RTOL, ATOL_M = 2.3e-14, 1e-7


def peer_setup(p: Parameters):
    """Masses, arm, μ, torque and the initial state (x, y, ẋ, ẏ, φ, φ̇) of the planar dumbbell."""
    o = p.orbit
    r_p = o.perigee_radius_m
    v_p = math.sqrt(o.mu * (1.0 + o.eccentricity) / r_p)          # perigee speed (vis-viva)
    d = payload_arm_m(p)
    m_payload, m_motor = p.payload.mass_kg, p.motor.mass_kg
    n = o.mean_motion
    theta_dot = v_p / r_p
    phi0 = p.initial.psi_rad                                     # true anomaly 0: local vertical = x
    phi_dot0 = theta_dot + p.initial.spin_rate_ratio * n
    state = [r_p, 0.0, 0.0, v_p, phi0, phi_dot0]
    return dict(mu=o.mu, d=d, m_payload=m_payload, m_total=2 * m_payload + m_motor,
                inertia=2 * m_payload * d * d, torque=p.motor.torque_Nm), state


def peer_rhs(constants):
    mu, d, m_p, M, inertia, torque = (constants[k] for k in ("mu", "d", "m_payload", "m_total", "inertia", "torque"))
    m_c = M - 2 * m_p

    def rhs(t, y):
        x, yy, vx, vy, phi, phi_dot = y
        ux, uy = math.cos(phi), math.sin(phi)
        fx = fy = 0.0
        spin_torque = torque
        for sign in (1.0, -1.0):
            px, py = x + sign * d * ux, yy + sign * d * uy
            k = mu * m_p / (px * px + py * py) ** 1.5
            fx -= k * px
            fy -= k * py
            spin_torque += sign * d * (ux * -k * py - uy * -k * px)   # (arm × force)_z
        k = mu * m_c / (x * x + yy * yy) ** 1.5
        fx -= k * x
        fy -= k * yy
        return [vx, vy, fx / M, fy / M, phi_dot, spin_torque / inertia]
    return rhs


def run_peer(p: Parameters, orbits: float):
    """(t, ψ relative to the local vertical, R) at 400 samples per orbit."""
    constants, state = peer_setup(p)
    T = p.orbit.period_s
    end = time_of_orbits(orbits, T)
    t_eval = np.append(np.arange(0.0, end, T / p.solver.samples_per_orbit), end)
    t_eval = t_eval[t_eval <= end]
    sol = solve_ivp(peer_rhs(constants), (0.0, end), state, method="DOP853", t_eval=np.unique(t_eval),
                    rtol=RTOL, atol=ATOL_M)
    x, y, _, _, phi, _ = sol.y
    theta = np.unwrap(np.arctan2(y, x))
    return sol.t, spin_angle(phi, theta), np.hypot(x, y)


def cpu(fn):
    c0 = time.process_time()
    out = fn()
    return time.process_time() - c0, out


def main(orbits: float = 100.01, repeats: int = 3, models=("rigid_mmet", "dumbbell_mmet")) -> None:
    p = Parameters()
    t, psi, R = run_peer(p, 4.01)
    ref = simulate(build("dumbbell_mmet", p), 4.01, progress=False)
    fine = simulate(build("dumbbell_mmet", p), 4.01, max_step_s=ref.ds.attrs["step_s"] / 4, progress=False)
    print(f"Tn = 4.01: peer against dumbbell_mmet at a quarter of its step: |Δψ| = "
          f"{abs(psi[-1] - float(fine['psi'][-1])):.2e} rad, |ΔR| = {abs(R[-1] - float(fine['R'][-1])):.2e} m; "
          f"dumbbell_mmet's own step error |Δψ| = {abs(float(ref['psi'][-1] - fine['psi'][-1])):.2e} rad")
    simulate(build(models[0], p), 0.2, progress=False)          # warm caches and imports
    runs = [*models, *(f"{model} bare" for model in models)]
    times = {name: [] for name in ("peer", *runs)}
    ratios = {name: [] for name in runs}
    for _ in range(repeats):
        peer_cpu, _ = cpu(lambda: run_peer(p, orbits))
        times["peer"].append(peer_cpu)
        for model in models:
            scene = build(model, p)
            model_cpu, _ = cpu(lambda: simulate(scene, orbits, progress=False))
            bare_cpu, _ = bare_integration(model, orbits)
            for name, value in ((model, model_cpu), (f"{model} bare", bare_cpu)):
                times[name].append(value)
                ratios[name].append(peer_cpu / value)
    load = os.getloadavg()[0]
    print(f"Tn = {orbits}, {repeats} repeats, CPU seconds (median), load average {load:.1f} on {os.cpu_count()} cores")
    print("| run | CPU [s] | peer / run (median of pairs) |")
    print("|---|---:|---:|")
    print(f"| scipy planar dumbbell (DOP853, rtol {RTOL:g}) | {statistics.median(times['peer']):.2f} | 1 |")
    for model in models:
        print(f"| {model} | {statistics.median(times[model]):.2f} | {statistics.median(ratios[model]):.2f}× |")
    for model in models:   # the same steps in one solve without any Python: the ratio no run loop can beat
        name = f"{model} bare"
        print(f"| {model}, its integration alone (one solve, no Python) | {statistics.median(times[name]):.2f} "
              f"| {statistics.median(ratios[name]):.2f}× |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=100.01)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--models", default="rigid_mmet,dumbbell_mmet")
    args = parser.parse_args()
    main(args.orbits, args.repeats, tuple(args.models.split(",")))
