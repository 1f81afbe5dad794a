"""Overhead of the spin-up controllers on a discrete_flexible run, against two baselines.

Baselines: ``none``, the uncontrolled run (its axial springs are native, the command resting at L0),
and ``cmd``, the same run with a moving open-loop length command, L0 + 5 m·sin(1e-3 t) (issue 4's +8 %
was measured against such a run): it has the controlled run's symbolic axial springs and set-point per
step, without a controller, so fsmc/cmd is the cost of the control instants alone.

Runs alternate (none, cmd, flc, fsmc, smc, none, ...) so machine noise hits all alike; CPU time of
``simulate`` (another job on the machine inflates wall time, not CPU time), medians of ``--repeats``,
each overhead the median of each repeat's ratio to its own baseline run. Also times one control instant
(measurement + law + reel) in isolation, with the step's coordinates already read (in a run the recorder
has read them at every step, and the controller shares that read: Scene.step_coordinates).

    python bench/bench_control_loop.py [--orbits 4.01] [--repeats 3] [--controllers none,cmd,fsmc]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

from mmet_mb import Parameters, build, simulate

CONTROLLERS = ("none", "cmd", "flc", "fsmc", "smc")
BASELINES = ("none", "cmd")


def moving_command(L0_m: float):
    """An open-loop reel: L0 + 5 m·sin(1e-3 t) and its rate (m, m/s), a command that moves at every step."""
    return lambda t: (L0_m + 5.0 * math.sin(1e-3 * t), 5e-3 * math.cos(1e-3 * t))


def run_once(controller: str, orbits: float) -> float:
    p = Parameters()
    if controller == "cmd":
        scene = build("discrete_flexible", p, length_command=moving_command(p.tether.length_m))
    else:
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
    unknown = set(controllers) - set(CONTROLLERS)
    if unknown:
        raise SystemExit(f"--controllers: unknown {', '.join(sorted(unknown))}; allowed {', '.join(CONTROLLERS)}")
    load_start = os.getloadavg()[0]
    cpu_s = {c: [] for c in controllers}
    for c in controllers:           # warm-up: the first run pays the lazy imports, caches and numba's load
        run_once(c, 0.01)
    for _ in range(repeats):
        for c in controllers:
            cpu_s[c].append(run_once(c, orbits))
    print(f"discrete_flexible, Tn = {orbits}, median of {repeats}, "
          f"load average {load_start:.1f} → {os.getloadavg()[0]:.1f}")
    baselines = [b for b in BASELINES if b in controllers]
    print("| run | CPU [s] | " + " | ".join(f"vs {b} (paired ratios: median, range)" for b in baselines)
          + " | one control instant [µs CPU] |")
    print("|---|---|" + "---|" * len(baselines) + "---|")
    for c in controllers:
        cells = []
        for b in baselines:
            ratios = [a / r for a, r in zip(cpu_s[c], cpu_s[b])]
            cells.append("–" if c == b else f"{100 * (statistics.median(ratios) - 1):+.1f} % "
                         f"({100 * (min(ratios) - 1):+.1f} … {100 * (max(ratios) - 1):+.1f} %)")
        instant = "–" if c in BASELINES else f"{control_instant_us(c):.1f}"
        print(f"| {c} | {statistics.median(cpu_s[c]):.2f} | " + " | ".join(cells) + f" | {instant} |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=4.01)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--controllers", default=",".join(CONTROLLERS),
                        help="comma-separated, none first (default: %(default)s)")
    args = parser.parse_args()
    main(args.orbits, args.repeats, tuple(args.controllers.split(",")))
