"""The onset of the in-plane pendular growth of an uncontrolled flexible spin-up (docs/resonance.md).

Onset: the first orbit in which the in-plane pendular oscillation, half the peak-to-peak of any segment's
angle (``pendular_xy_*``) within the orbit, exceeds 0.02 rad. Prints the onset orbit and the orbit-mean
ψ̇/n there for each results file, and the per-orbit amplitudes side by side from ``--from`` on, so runs
with different numerics can be compared orbit by orbit.

    mmet-mb run --model discrete_flexible --orbits 90 --out run.nc --no-progress
    python bench/resonance_onset.py run.nc [other.nc ...] [--from 70]
"""

from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

THRESHOLD_RAD = 0.02


def per_orbit(path: str) -> tuple[np.ndarray, np.ndarray]:
    """(in-plane amplitude per whole orbit [rad], orbit-mean ψ̇/n) of one results file."""
    ds = xr.load_dataset(path)
    period = float(ds.attrs["orbital_period_s"])
    t = ds["t"].values
    angles = np.stack([ds[k].values for k in ds.data_vars if k.startswith("pendular_xy_")], axis=1)
    orbit = np.floor(t / period + 1e-9).astype(int)
    n_orbits = int(t[-1] / period + 1e-9)
    amplitude, spin = np.zeros(n_orbits), np.zeros(n_orbits)
    for k in range(n_orbits):
        rows = orbit == k
        amplitude[k] = 0.5 * (angles[rows].max(axis=0) - angles[rows].min(axis=0)).max()
        spin[k] = ds["psi_dot"].values[rows].mean() * period / (2.0 * np.pi)
    return amplitude, spin


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--from", dest="first", type=int, default=70, help="first orbit of the side-by-side table")
    args = ap.parse_args(argv)
    series = [per_orbit(f) for f in args.files]
    for f, (amplitude, spin) in zip(args.files, series):
        above = np.nonzero(amplitude > THRESHOLD_RAD)[0]
        if len(above):
            k = int(above[0])
            print(f"{f}: onset in orbit {k} (Tn {k}–{k + 1}), ψ̇ = {spin[k]:.2f} n, amplitude {amplitude[k]:.4f} rad")
        else:
            print(f"{f}: no onset in {len(amplitude)} orbits (largest amplitude {amplitude.max():.4f} rad)")
    print("| orbit | " + " | ".join(f"amplitude [rad] ({i + 1}) | ψ̇/n ({i + 1})" for i in range(len(series))) + " |")
    print("|---" * (1 + 2 * len(series)) + "|")
    for k in range(args.first, min(len(a) for a, _ in series)):
        print(f"| {k} | " + " | ".join(f"{a[k]:.4f} | {s[k]:.2f}" for a, s in series) + " |")


if __name__ == "__main__":
    main()
