"""Overhead of the spin-up controllers on a discrete_flexible run, against the uncontrolled run.

Runs alternate (none, flc, fsmc, smc, none, ...) so machine noise hits all alike; CPU time of
``simulate`` (another job on the machine inflates wall time, not CPU time), medians of ``--repeats``,
the overhead as the median of each repeat's ratio to its own uncontrolled run. Also times one control
instant (measurement + law + reel) in isolation, with the step's coordinates already read (in a run the
step integrals read them at every step, and the controller shares that read: Scene.step_coordinates).

    python bench/bench_control_loop.py [--orbits 4.01] [--repeats 3] [--controllers none,fsmc]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from mmet_mb import Parameters, build, simulate

CONTROLLERS = ("none", "flc", "fsmc", "smc")


def run_once(controller: str, orbits: float) -> float:
    p = Parameters()
    p.control.controller = controller
    scene = build("discrete_flexible", p)
    c0 = time.process_time()
    simulate(scene, orbits, progress=False)
    return time.process_time() - c0


def control_instant_us(controller: str, n: int = 2000, repeats: int = 7) -> float:
    """CPU µs of one control instant, the median of ``repeats`` loops of ``n`` instants."""
    p = Parameters()
    p.control.controller = controller
    scene = build("discrete_flexible", p)
    hook = scene.controller
    # As inside a pre-step, where the step integrals have read the coordinates the controller shares.
    scene._step_coordinates = scene.step_coordinates()
    times = []
    for _ in range(repeats):
        c0 = time.process_time()
        for k in range(n):
            hook._control(scene.mbs, float(k), 1.0)
        times.append((time.process_time() - c0) / n * 1e6)
    return statistics.median(times)


def main(orbits: float = 4.01, repeats: int = 3, controllers: tuple[str, ...] = CONTROLLERS) -> None:
    if controllers[0] != "none":
        raise SystemExit(f"--controllers must start with none (the baseline), not {controllers[0]}")
    load_start = os.getloadavg()[0]
    cpu_s = {c: [] for c in controllers}
    for c in controllers:           # warm-up: the first run pays the lazy imports and caches
        run_once(c, 0.01)
    for _ in range(repeats):
        for c in controllers:
            cpu_s[c].append(run_once(c, orbits))
    print(f"discrete_flexible, Tn = {orbits}, median of {repeats}, "
          f"load average {load_start:.1f} → {os.getloadavg()[0]:.1f}")
    print("| controller | CPU [s] | overhead vs none (paired ratios: median, range) | one control instant [µs CPU] |")
    print("|---|---|---|---|")
    for c in controllers:
        cpu = statistics.median(cpu_s[c])
        ratios = [a / b for a, b in zip(cpu_s[c], cpu_s["none"])]
        spread = f"{100 * (min(ratios) - 1):+.1f} … {100 * (max(ratios) - 1):+.1f} %"
        instant = "–" if c == "none" else f"{control_instant_us(c):.1f}"
        print(f"| {c} | {cpu:.2f} | {100 * (statistics.median(ratios) - 1):+.1f} % ({spread}) | {instant} |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=4.01)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--controllers", default=",".join(CONTROLLERS),
                        help="comma-separated, none first (default: %(default)s)")
    args = parser.parse_args()
    main(args.orbits, args.repeats, tuple(args.controllers.split(",")))
