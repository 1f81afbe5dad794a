"""Wall time, real-time factor, steps/s, peak memory and file size of the rigid models.

Each case runs in its own process (so peak RSS is that run's); Tn = 4.01 is repeated and the median
quoted, Tn = 400.01 runs once (``--long-repeats`` for more). Wall and CPU time are of ``simulate`` alone
(build, imports and saving excluded); the real-time factor is simulated time over CPU time, which
another job on the machine does not inflate as it does the wall time. Prints a markdown table for
BENCHMARKS.md, with the load average at the end of each case.

    python bench/bench_rigid.py [--repeats 3] [--long]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile

MODELS = ["dumbbell_tether", "dumbbell_mmet", "cylindrical_mmet", "rigid_mmet"]

CASE = r"""
import json, os, resource, sys, time
from mmet_mb import build, simulate
model, orbits, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
scene = build(model)
t0, c0 = time.perf_counter(), time.process_time()
r = simulate(scene, orbits, progress=False)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
r.save(out)
steps = r.t[-1] / r.ds.attrs["step_s"]
print(json.dumps(dict(wall=wall, cpu=cpu, load=os.getloadavg()[0], sim=float(r.t[-1]), steps=steps,
                      step=r.ds.attrs["step_s"],
                      rss_MB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      size_MB=os.path.getsize(out) / 1e6)))
"""


def run_case(model: str, orbits: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.nc")
        proc = subprocess.run([sys.executable, "-c", CASE, model, str(orbits), out], capture_output=True,
                              text=True, check=True)
        return json.loads(proc.stdout.strip().splitlines()[-1])


def main(repeats: int = 3, long: bool = True, long_repeats: int = 1, models=MODELS) -> None:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print("| model | Tn | step [s] | wall [s] | CPU [s] | real-time factor (CPU) | steps/s (CPU) | peak RSS [MB] "
          "| file [MB] | load |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for model in models:
        cases = [(4.01, repeats)] + ([(400.01, long_repeats)] if long else [])
        for orbits, n in cases:
            runs = [run_case(model, orbits) for _ in range(n)]
            wall = statistics.median(r["wall"] for r in runs)
            cpu = statistics.median(r["cpu"] for r in runs)
            r = runs[0]
            print(f"| {model} | {orbits} | {r['step']:.3f} | {wall:.2f} | {cpu:.2f} | {r['sim'] / cpu:,.0f} | "
                  f"{r['steps'] / cpu:,.0f} | {max(x['rss_MB'] for x in runs):.0f} | {r['size_MB']:.2f} | "
                  f"{statistics.median(x['load'] for x in runs):.1f} |", flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--short", action="store_true", help="skip Tn = 400.01")
    parser.add_argument("--long-repeats", type=int, default=1)
    parser.add_argument("--models", default=",".join(MODELS))
    args = parser.parse_args()
    main(args.repeats, long=not args.short, long_repeats=args.long_repeats, models=args.models.split(","))
