"""Cost of checkpointing: the same run with and without restartable state written every K orbits.

    python bench/bench_checkpoint.py [--repeats 3]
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


def timed(model: str, orbits: float, every: float | None) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "run.checkpoint")
        checkpoint = Checkpoint(path, every) if every else None
        scene = build(model)
        t0 = time.perf_counter()
        simulate(scene, orbits, progress=False, checkpoint=checkpoint)
        wall = time.perf_counter() - t0
        size = os.path.getsize(path) / 1e6 if every and os.path.exists(path) else 0.0
    return wall, size


def main(repeats: int = 3) -> None:
    print("| model | Tn | checkpoint every [orbits] | wall without [s] | wall with [s] | overhead | last file [MB] |")
    print("|---|---|---|---|---|---|---|")
    for model, orbits, every in CASES:
        without, with_ = [], []
        for _ in range(repeats):
            without.append(timed(model, orbits, None)[0])
            wall, size = timed(model, orbits, every)
            with_.append(wall)
        a, b = statistics.median(without), statistics.median(with_)
        print(f"| {model} | {orbits} | {every} | {a:.2f} | {b:.2f} | {100 * (b / a - 1):+.1f} % | {size:.1f} |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    main(parser.parse_args().repeats)
