"""Sweep throughput (cases per minute): the local process pool against a serial loop of the same cases.

Each measurement is one ``run_sweep`` call into a fresh folder (build, simulate, save every case, then
gather sweep.nc and summary.csv), so the pool's figure includes spawning its workers and their imports.
The serial loop is ``backend="serial"`` in this (already warmed-up) process. Median of ``--repeats``.
Prints a markdown table for BENCHMARKS.md.

    python bench/bench_sweep.py [--cases 8] [--orbits 1.0 20.0] [--workers 2] [--repeats 3]
    python bench/bench_sweep.py --orbits 100      # longer cases: the pool's fixed start-up cost amortised
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

from mmet_mb.sweep import parse_sweep, run_sweep

MODEL = "cylindrical_mmet"


def torque_sweep(n_cases: int, orbits: float):
    torques = [5e4 * (1 + k) for k in range(n_cases)]
    return parse_sweep({"sweep": {"model": MODEL, "orbits": orbits, "name": "bench"},
                        "grid": {"motor.torque_Nm": torques}})


def wall_of(spec, backend: str, workers: int | None) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        outcome = run_sweep(spec, Path(tmp) / "bench", backend=backend, workers=workers, progress=False)
        wall = time.perf_counter() - start
    if len(outcome.failed):
        raise RuntimeError(f"{len(outcome.failed)} cases failed: {outcome.failed['message'].iloc[0]}")
    return wall


def main(n_cases: int = 8, orbits: tuple[float, ...] = (1.0, 20.0), workers: int = 2, repeats: int = 3) -> list[dict]:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; {n_cases} cases of {MODEL} (a motor-torque grid), "
          f"median of {repeats}")
    print()
    print("| Tn per case | cases | backend | workers | wall [s] (median) | cases/min | speed-up |")
    print("|---|---|---|---|---|---|---|")
    wall_of(torque_sweep(1, 0.1), "serial", None)          # warm-up: imports, Exudyn's first solve
    rows = []
    for tn in orbits:
        spec = torque_sweep(n_cases, tn)
        serial = statistics.median(wall_of(spec, "serial", None) for _ in range(repeats))
        pool = statistics.median(wall_of(spec, "local", workers) for _ in range(repeats))
        for backend, n_workers, wall in (("serial loop", 1, serial), ("local pool", workers, pool)):
            row = dict(orbits=tn, cases=n_cases, backend=backend, workers=n_workers, wall_s=wall,
                       cases_per_min=60.0 * n_cases / wall, speedup=serial / wall)
            rows.append(row)
            print(f"| {tn:g} | {n_cases} | {backend} | {n_workers} | {wall:.2f} | {row['cases_per_min']:.0f} | "
                  f"{row['speedup']:.2f}× |")
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--orbits", type=float, nargs="+", default=[1.0, 20.0], help="Tn of each case")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    main(args.cases, tuple(args.orbits), args.workers, args.repeats)
