"""Sweep the motor torque of the cylindrical MMET and plot the spin rate each torque reaches.

    python examples/sweep_torque.py                       # local processes, Tn = 4.01 per case
    python examples/sweep_torque.py --dask tcp://host:8786
    mmet-mb sweep examples/sweep_torque.toml              # the same sweep from the shell, without the plot

The cases are in ``examples/sweep_torque.toml``. The figure (``spin_rate_vs_torque.png`` in the sweep's
folder) shows ψ̇(t) of every case from ``sweep.nc`` and the final spin rates against the torque from
``summary.csv``. The motor adds nearly τ·t/I_zz to the spin rate; on top of it the gravity-gradient torque
makes the once-per-orbit and twice-per-spin wobble on the left, which the end values on the right carry too.
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

from mmet_mb.sweep import parse_sweep, run_sweep  # noqa: E402

SWEEP_FILE = Path(__file__).with_suffix(".toml")


def main(sweep_file: Path = SWEEP_FILE, out_dir: Path | None = None, orbits: float | None = None,
         workers: int | None = None, dask_address: str | None = None) -> Path:
    """Run the sweep (reusing finished cases) and write the plot; returns the PNG's path."""
    data = tomllib.loads(Path(sweep_file).read_text())
    if orbits is not None:
        data["sweep"]["orbits"] = orbits
    spec = parse_sweep(data, default_name=Path(sweep_file).stem)
    out_dir = Path(out_dir) if out_dir is not None else Path(spec.name)
    outcome = run_sweep(spec, out_dir, backend="dask" if dask_address else "local", address=dask_address,
                        workers=workers)
    summary = pd.read_csv(outcome.summary_path)
    done = summary[summary["status"] == "complete"]

    fig, (ax_t, ax_tau) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    with xr.open_dataset(outcome.sweep_path) as ds:
        for case in done["case"]:
            run = ds.sel(case=case)
            ax_t.plot(ds["t"].values / float(run["orbital_period_s"]), run["psi_dot"].values,
                      label=rf"$\tau$ = {float(run['motor.torque_Nm']):.3g} N m")
    ax_t.set(xlabel="Tn (orbits)", ylabel=r"$\dot\psi$ (rad/s)", title="spin rate relative to the local vertical")
    ax_t.legend(fontsize=8)
    ax_tau.plot(done["motor.torque_Nm"], done["psi_dot_end"], "o-", label=r"$\dot\psi$ (local vertical)")
    if "spin_rate_inertial_end" in done:
        ax_tau.plot(done["motor.torque_Nm"], done["spin_rate_inertial_end"], "s--",
                    label=r"$\dot\psi + \dot\theta$ (inertial)")
    ax_tau.set(xscale="log", xlabel=r"motor torque $\tau$ (N m)", ylabel="spin rate at the end (rad/s)",
               title=f"{spec.model} after Tn = {spec.orbits:g}")
    ax_tau.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax_tau.set_xticks(done["motor.torque_Nm"], [f"{v:.3g}" for v in done["motor.torque_Nm"]])
    ax_tau.legend(fontsize=8)
    png = outcome.out_dir / "spin_rate_vs_torque.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    for _, row in summary[summary["status"] != "complete"].iterrows():
        print(f"case {row['case']}: {row['status']}: {row['message']}")
    print(f"{len(done)} of {len(summary)} cases → {png}")
    return png


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", type=Path, default=SWEEP_FILE, help="sweep file (TOML)")
    parser.add_argument("--out", type=Path, help="output folder (default: the sweep's name)")
    parser.add_argument("--orbits", type=float, help="override Tn of every case")
    parser.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    parser.add_argument("--dask", help="Dask scheduler address, tcp://host:port")
    args = parser.parse_args()
    main(args.sweep, args.out, args.orbits, args.workers, args.dask)
