"""Cost of the environment (J2, drag, both) against the same model without it: set-up and per orbit apart.

One process; for each model every repeat runs each case (off, J2, drag, J2 + drag) at two spans, a short
and a long one, back to back (the order rotates between repeats so a load change on the shared machine
does not always hit the same case), timing with the process CPU clock

* the **set-up**: ``build`` (the builder and ``install_environment``: the items and their symbolic user
  functions) plus the fixed part of ``simulate`` (assembly, first chunk; the intercept of the two spans);
* the **per-orbit** cost: the slope between the two spans, CPU seconds per orbit, what a long run pays
  (the users' runs last up to 400 orbits, where the set-up is a few milliseconds against minutes).

The goals of issue 14 are judged on the per-orbit ratio. Each ratio is that of a case to the plain run
*of the same repeat*, the median over the repeats is quoted (the machine is noisy: medians, not means),
and the overhead per solver step, (per-orbit cost − plain per-orbit cost) / steps per orbit, in µs. A
first, untimed run per model takes the process's first-call costs (imports, caches).

    python bench/bench_environment.py [--repeats 5] [--rigid-orbits 10 60] [--flexible-orbits 0.25 2]
                                      [--models ...] [--cases ...]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import exudyn  # noqa: E402
from mmet_mb import Parameters, build, simulate  # noqa: E402
from mmet_mb.simulation import plan_time_grid  # noqa: E402

CASES = {"off": (False, False), "j2": (True, False), "drag": (False, True), "j2+drag": (True, True)}


def cpu_seconds(model: str, orbits: float, j2: bool, drag: bool) -> tuple[float, float, int]:
    """(CPU s of build, CPU s of simulate, solver steps per orbit) of one run, inclined orbit i = 0.7 rad."""
    p = Parameters()
    p.orbit.inclination_rad = 0.7
    p.environment.j2, p.environment.drag = j2, drag
    start = time.process_time()
    scene = build(model, p)
    built = time.process_time()
    simulate(scene, orbits, progress=False)
    grid = plan_time_grid(scene, 1.0)
    return built - start, time.process_time() - built, grid.samples_per_orbit * grid.steps_per_sample


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--rigid-orbits", type=float, nargs=2, default=[10.0, 60.0], metavar=("SHORT", "LONG"))
    parser.add_argument("--flexible-orbits", type=float, nargs=2, default=[0.25, 2.0], metavar=("SHORT", "LONG"))
    parser.add_argument("--models", nargs="+", default=["rigid_mmet", "discrete_flexible"])
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES),
                        help="environment cases to time besides 'off' (always timed: the ratios are to it)")
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, Python {platform.python_version()}, "
          f"Exudyn {exudyn.__version__}; load average at start {os.getloadavg()[0]:.1f}; CPU time, medians of "
          f"{args.repeats} repeats\n")
    print("| model | spans Tn | case | set-up [ms] | per orbit [s] | per orbit / off | overhead [µs/step] "
          "| short run / off |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    spans = {"rigid_mmet": args.rigid_orbits}
    for model in args.models:
        short, long = spans.get(model, args.flexible_orbits)
        names = ["off"] + [name for name in args.cases if name != "off"]
        setup, per_orbit, short_total = ({name: [] for name in names} for _ in range(3))
        cpu_seconds(model, short, False, False)          # warm-up: first-call imports and caches, not timed
        steps = 0
        for k in range(args.repeats):
            order = names[k % len(names):] + names[:k % len(names)]
            for name in order:
                build_short, sim_short, steps = cpu_seconds(model, short, *CASES[name])
                build_long, sim_long, _ = cpu_seconds(model, long, *CASES[name])
                slope = (sim_long - sim_short) / (long - short)
                per_orbit[name].append(slope)
                setup[name].append(0.5 * (build_short + build_long) + sim_short - short * slope)
                short_total[name].append(build_short + sim_short)
        for name in names:
            ratio = statistics.median(s / o for s, o in zip(per_orbit[name], per_orbit["off"]))
            overhead = statistics.median((s - o) / steps * 1e6 for s, o in zip(per_orbit[name], per_orbit["off"]))
            short_ratio = statistics.median(s / o for s, o in zip(short_total[name], short_total["off"]))
            print(f"| {model} | {short:g}, {long:g} | {name} | {1e3 * statistics.median(setup[name]):.0f} | "
                  f"{statistics.median(per_orbit[name]):.3f} | {ratio:.3f} | {overhead:.1f} | {short_ratio:.3f} |",
                  flush=True)
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
