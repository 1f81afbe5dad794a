"""Cost of checkpointing: the same run with and without restartable state written every K orbits.

    python bench/bench_checkpoint.py [--repeats 5]

Paired: each repeat runs without and then with checkpoints, in one process; the overhead is the median
of the repeats' ratios, in CPU time (process_time: less sensitive than wall time to a loaded machine)
and in wall time. Size: the checkpoint's files at the end (state file + samples sidecar).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from mmet_mb import build, simulate
from mmet_mb.simulation import Checkpoint

CASES = [("rigid_mmet", 40.01, 1.0), ("discrete_flexible", 4.01, 0.5)]


def timed(model: str, orbits: float, every: float | None) -> tuple[float, float, float]:
    """(wall s, CPU s, MB of checkpoint files at the end) of one run."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "run.checkpoint")
        checkpoint = Checkpoint(path, every) if every else None
        scene = build(model)
        t0, c0 = time.perf_counter(), time.process_time()
        simulate(scene, orbits, progress=False, checkpoint=checkpoint)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        size = sum(os.path.getsize(os.path.join(tmp, f)) for f in os.listdir(tmp)) / 1e6
    return wall, cpu, size


def main(repeats: int = 5) -> None:
    print("| model | Tn | checkpoint every [orbits] | CPU without [s] | CPU with [s] | CPU overhead | "
          "wall overhead | files at the end [MB] |")
    print("|---|---|---|---|---|---|---|---|")
    for model, orbits, every in CASES:
        cpu_a, cpu_b, cpu_ratio, wall_ratio = [], [], [], []
        for _ in range(repeats):
            wall0, cpu0, _ = timed(model, orbits, None)
            wall1, cpu1, size = timed(model, orbits, every)
            cpu_a.append(cpu0)
            cpu_b.append(cpu1)
            cpu_ratio.append(cpu1 / cpu0 - 1)
            wall_ratio.append(wall1 / wall0 - 1)
        print(f"| {model} | {orbits} | {every} | {statistics.median(cpu_a):.2f} | {statistics.median(cpu_b):.2f} | "
              f"{100 * statistics.median(cpu_ratio):+.1f} % | {100 * statistics.median(wall_ratio):+.1f} % | "
              f"{size:.2f} |", flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    main(parser.parse_args().repeats)
