"""Wall time, real-time factor, steps/s, peak memory and file size of the rigid models.

Each case runs in its own process (so peak RSS is that run's); Tn = 4.01 is repeated and the median
quoted, Tn = 400.01 runs once. Prints a markdown table for BENCHMARKS.md.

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
t0 = time.perf_counter()
r = simulate(scene, orbits, progress=False)
wall = time.perf_counter() - t0
r.save(out)
steps = r.t[-1] / r.ds.attrs["step_s"]
print(json.dumps(dict(wall=wall, sim=float(r.t[-1]), steps=steps, step=r.ds.attrs["step_s"],
                      rss_MB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      size_MB=os.path.getsize(out) / 1e6)))
"""


def run_case(model: str, orbits: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.nc")
        proc = subprocess.run([sys.executable, "-c", CASE, model, str(orbits), out], capture_output=True,
                              text=True, check=True)
        return json.loads(proc.stdout.strip().splitlines()[-1])


def main(repeats: int = 3, long: bool = True) -> None:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print("| model | Tn | step [s] | wall [s] (median) | real-time factor | steps/s | peak RSS [MB] | file [MB] |")
    print("|---|---|---|---|---|---|---|---|")
    for model in MODELS:
        cases = [(4.01, repeats)] + ([(400.01, 1)] if long else [])
        for orbits, n in cases:
            runs = [run_case(model, orbits) for _ in range(n)]
            wall = statistics.median(r["wall"] for r in runs)
            r = runs[0]
            print(f"| {model} | {orbits} | {r['step']:.3f} | {wall:.2f} | {r['sim'] / wall:,.0f} | "
                  f"{r['steps'] / wall:,.0f} | {max(x['rss_MB'] for x in runs):.0f} | {r['size_MB']:.2f} |",
                  flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--short", action="store_true", help="skip Tn = 400.01")
    args = parser.parse_args()
    main(args.repeats, long=not args.short)
