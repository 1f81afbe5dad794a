"""Cost of the environment (J2, drag, both) against the same model without it, measured side by side.

One process; for each model every repeat runs the four cases back to back (the order rotates between
repeats so a load change on the shared machine does not always hit the same case), timing only
``simulate`` with the process CPU clock. The ratio of each case to the plain run *of the same repeat*
is taken, and the median over the repeats quoted (the machine is noisy: medians, not means).

    python bench/bench_environment.py [--repeats 5] [--rigid-orbits 4.01] [--flexible-orbits 0.5] [--models ...]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import exudyn  # noqa: E402
from mmet_mb import Parameters, build, simulate  # noqa: E402

CASES = {"off": (False, False), "j2": (True, False), "drag": (False, True), "j2+drag": (True, True)}


def cpu_seconds(model: str, orbits: float, j2: bool, drag: bool) -> float:
    p = Parameters()
    p.orbit.inclination_rad = 0.7
    p.environment.j2, p.environment.drag = j2, drag
    scene = build(model, p)
    start = time.process_time()
    simulate(scene, orbits, progress=False)
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--rigid-orbits", type=float, default=4.01)
    parser.add_argument("--flexible-orbits", type=float, default=0.5)
    parser.add_argument("--models", nargs="+", default=["rigid_mmet", "discrete_flexible"])
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES),
                        help="environment cases to time besides 'off' (always timed: the ratios are to it)")
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, Python {platform.python_version()}, "
          f"Exudyn {exudyn.__version__}; CPU seconds of simulate(), medians of {args.repeats} repeats\n")
    print("| model | Tn | off [s] | J2 / off | drag / off | J2 + drag / off |")
    print("|---|---|---:|---:|---:|---:|")
    spans = {"rigid_mmet": args.rigid_orbits, "discrete_flexible": args.flexible_orbits}
    for model in args.models:
        orbits = spans.get(model, args.flexible_orbits)
        names = ["off"] + [name for name in args.cases if name != "off"]
        seconds = {name: [] for name in names}
        for k in range(args.repeats):
            order = names[k % len(names):] + names[:k % len(names)]
            for name in order:
                seconds[name].append(cpu_seconds(model, orbits, *CASES[name]))
        ratio = {name: statistics.median(s / o for s, o in zip(seconds[name], seconds["off"])) for name in names}
        cells = " | ".join(f"{ratio[name]:.3f}" if name in ratio else "–" for name in list(CASES)[1:])
        print(f"| {model} | {orbits:g} | {statistics.median(seconds['off']):.2f} | {cells} |", flush=True)


if __name__ == "__main__":
    main()
