"""Kill loop: SIGINT, SIGTERM and SIGKILL at random moments of a checkpointed CLI run, then --resume.

    python bench/kill_loop.py [--moments 20] [--seed 13] [--folder DIR]

One uninterrupted run first (the reference, checkpointed like the others; it also times one chunk). Then,
for each moment: start the same run, wait until its checkpoint has been written K times (K uniform in
1 … 45 of its 50) and then a random fraction of a chunk's time (seeded), send the signal, check
that what the run left is readable (the results file of an interrupted run, Results.load; the checkpoint,
checkpoints.read) and that no temporary file is left but those a SIGKILL can leave, then --resume and
compare every variable of the result with the reference, bit for bit. Prints a table and the figures.
Exit status 1 if any output was unreadable or any resume differed.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mmet_mb import Results, checkpoints

# massless_axial: an elastic tether with stateful parts (length command, step integrals, stress monitor),
# ≈ 2 s of CPU for Tn = 1.01; 50 chunks per orbit, each one checkpointed (50 checkpoints a run).
RUN = ["--model", "massless_axial", "--orbits", "1.01", "--set", "solver.chunks_per_orbit=50", "--no-progress"]
EVERY = ["--checkpoint-every", "0.02"]
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)


def cli(args, cwd, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "mmet_mb.cli", "run", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL), **kwargs)


def identical(a: Results, b: Results) -> bool:
    """Every variable equal bit for bit (NaN where the other has NaN)."""
    return np.array_equal(a.t, b.t) and set(a.ds.data_vars) == set(b.ds.data_vars) and all(
        np.array_equal(v.values, b.ds[n].values, equal_nan=v.dtype.kind == "f") for n, v in a.ds.data_vars.items())


def checkpoints_written(proc, ckpt: Path, count: int) -> None:
    """Wait until the state file ``ckpt`` has been (re)placed ``count`` times (each write: a new file)."""
    seen, last = 0, None
    while seen < count and proc.poll() is None:
        try:
            info = ckpt.stat()
            version = (info.st_ino, info.st_mtime_ns)
        except FileNotFoundError:
            version = None
        if version is not None and version != last:
            seen, last = seen + 1, version
        time.sleep(0.002)


def one_moment(folder: Path, sig: signal.Signals, after: int, delay_s: float, reference: Results) -> dict:
    folder.mkdir()
    proc = cli([*RUN, *EVERY, "--out", "run.nc"], folder)
    ckpt = folder / "run.checkpoint"
    checkpoints_written(proc, ckpt, after)
    time.sleep(delay_s)
    finished_first = proc.poll() is not None
    if not finished_first:
        proc.send_signal(sig)
    _, err = proc.communicate()
    row = {"signal": sig.name, "after": after, "delay_s": delay_s, "rc": proc.returncode,
           "finished_first": finished_first}
    readable = True
    if (folder / "run.nc").exists():
        try:
            row["status"] = Results.load(folder / "run.nc").ds.attrs["status"]
        except Exception:
            readable = False
    else:
        row["status"] = "no results file" if sig == signal.SIGKILL else "MISSING"
        readable = sig == signal.SIGKILL
    if ckpt.exists():
        try:
            checkpoints.read(ckpt)
        except Exception:
            readable = False
    row["temporaries"] = len(list(folder.glob(".*.tmp")))
    row["readable"] = readable
    row["one_line"] = sig == signal.SIGKILL or finished_first or len(err.strip().splitlines()) == 1
    if ckpt.exists():
        resumed = subprocess.run([sys.executable, "-m", "mmet_mb.cli", "run", *RUN, *EVERY, "--out", "run.nc",
                                  "--resume"], cwd=folder, capture_output=True, text=True)
        row["resume_rc"] = resumed.returncode
        row["identical"] = resumed.returncode == 0 and identical(reference, Results.load(folder / "run.nc"))
        row["left"] = sorted(p.name for p in folder.iterdir() if p.name != "run.nc")
    else:                                 # the run had finished: its results must equal the reference
        row["resume_rc"] = None
        row["identical"] = identical(reference, Results.load(folder / "run.nc"))
        row["left"] = sorted(p.name for p in folder.iterdir() if p.name != "run.nc")
    return row


def main(moments: int = 20, seed: int = 13, folder: str | None = None) -> int:
    rng = random.Random(seed)
    root = Path(folder or tempfile.mkdtemp(prefix="kill_loop_"))
    root.mkdir(parents=True, exist_ok=True)
    (root / "reference").mkdir(exist_ok=True)
    ref = cli([*RUN, *EVERY, "--out", "run.nc"], root / "reference")
    while not (root / "reference" / "run.checkpoint").exists() and ref.poll() is None:
        time.sleep(0.01)
    t0 = time.perf_counter()
    ref.communicate()
    span_s = time.perf_counter() - t0                 # from the first checkpoint to the end of the run
    reference = Results.load(root / "reference" / "run.nc")
    plan = [SIGNALS[i % 3] for i in range(moments)]
    rng.shuffle(plan)
    rows = []
    print("| # | signal | after checkpoint | + delay [s] | rc | status left | readable | tmp files | resume rc | identical |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for i, sig in enumerate(plan):
        after, delay = rng.randint(1, 45), rng.uniform(0.0, span_s / 50)   # progress, then within a chunk
        row = one_moment(root / f"moment{i:02d}", sig, after, delay, reference)
        rows.append(row)
        print(f"| {i} | {row['signal']} | {after} | {delay:.3f} | {row['rc']} | {row['status']} | {row['readable']} | "
              f"{row['temporaries']} | {row['resume_rc']} | {row['identical']} |", flush=True)
    counts = {s.name: sum(r["signal"] == s.name for r in rows) for s in SIGNALS}
    late = sum(r["finished_first"] or r["status"] == "complete" for r in rows)
    readable = sum(r["readable"] for r in rows)
    same = sum(r["identical"] for r in rows)
    clean = sum(not r["left"] for r in rows)
    lines = sum(r["one_line"] for r in rows)
    print(f"\nreference run: {span_s:.1f} s wall from its first checkpoint to its end; moments: {len(rows)} ({', '.join(f'{k} {v}' for k, v in counts.items())}; "
          f"{late} after the run had written its complete results)")
    print(f"outputs readable: {readable}/{len(rows)}; one-line messages: {lines}/{len(rows)}; resumes identical "
          f"(bit for bit): {same}/{len(rows)}; folders clean after the resume: {clean}/{len(rows)}")
    return 0 if readable == same == clean == len(rows) else 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moments", type=int, default=20)
    parser.add_argument("--seed", type=int, default=13)
    parser.add_argument("--folder", help="where the runs go (default: a new temporary folder)")
    ns = parser.parse_args()
    sys.exit(main(ns.moments, ns.seed, ns.folder))
