"""The thesis' β comparison as a sweep: tracking error and axial oscillation for β = 1, 0.5, 0.

    python examples/sweep_beta.py [--orbits 4.01]

Runs ``examples/sweep_beta.toml`` (uncontrolled, FLC, FSMC, SkyhookSMC on ``discrete_flexible``) on the
local process pool, reusing finished cases, and plots the RMS spin tracking error and the payloads' RMS
axial oscillation of each case from ``summary.csv`` (``beta_comparison.png`` in the sweep's folder).
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

from mmet_mb.sweep import parse_sweep, run_sweep  # noqa: E402

SWEEP_FILE = Path(__file__).with_suffix(".toml")
LABELS = {"none": "uncontrolled", "flc": "FLC\nβ = 1", "fsmc": "FSMC\nβ = 0.5", "smc": "SkyhookSMC\nβ = 0"}


def main(orbits: float = 4.01, out_dir: Path | None = None, workers: int | None = None) -> Path:
    data = tomllib.loads(SWEEP_FILE.read_text())
    data["sweep"]["orbits"] = orbits
    spec = parse_sweep(data, default_name=SWEEP_FILE.stem)
    out_dir = Path(out_dir) if out_dir is not None else Path(spec.name)
    outcome = run_sweep(spec, out_dir, workers=workers, progress=False)
    table = outcome.summary
    labels = [LABELS[c] for c in table["control.controller"]]
    fig = Figure(figsize=(8.0, 3.4), dpi=110)
    ax_e, ax_x = fig.subplots(1, 2)
    ax_e.bar(labels, table["e_rms"])
    ax_e.set_yscale("log")
    ax_e.set_ylabel("RMS tracking error e [rad]")
    ax_x.bar(labels, table["axial_P1_rms"], label="payload 1")
    ax_x.set_ylabel("RMS axial oscillation of payload 1 [m]")
    for ax in (ax_e, ax_x):
        ax.tick_params(axis="x", labelsize=8)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"discrete_flexible, Tn = {orbits:g}: the thesis' β comparison", fontsize=9)
    fig.tight_layout()
    path = out_dir / "beta_comparison.png"
    fig.savefig(path)
    for _, row in table.iterrows():
        print(f"{row['control.controller']:>5}: e_rms {row['e_rms']:.4g} rad, axial_P1_rms {row['axial_P1_rms']:.4g} m")
    return path


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=4.01)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    main(args.orbits, args.out)
