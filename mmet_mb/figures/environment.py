"""The orbital environment over a run: drag work and the perigee altitude of the centre of mass's orbit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure   # Agg canvas; no pyplot global state

from ..orbit import elements_from_state
from ..results import Results


def perigee_altitude_m(results: Results) -> np.ndarray:
    """Altitude of the osculating perigee of the centre of mass above ``orbit.earth_radius_m``, m, per sample."""
    p = results.params
    r, v = results["r_com"].values, results["v_com"].values
    return np.array([elements_from_state(ri, vi, p.orbit.mu).perigee_radius_m for ri, vi in zip(r, v)]) - p.orbit.earth_radius_m


def plot_environment(results: Results, path: str | Path) -> Path:
    """PNG of W_drag (MJ, when drag was on) and the CoM's osculating perigee altitude (km) against Tn."""
    p = results.params
    tn = results.t / p.orbit.period_s
    has_drag = "W_drag" in results
    fig = Figure(figsize=(7, 5.5 if has_drag else 3.2))
    axes = fig.subplots(2 if has_drag else 1, 1, sharex=True, squeeze=False)[:, 0]
    if has_drag:
        axes[0].plot(tn, results["W_drag"].values / 1e6, color="tab:red", lw=1.0)
        axes[0].set_ylabel("drag work W_drag [MJ]")
        axes[0].grid(alpha=0.3)
    ax = axes[-1]
    ax.plot(tn, perigee_altitude_m(results) / 1e3, color="tab:blue", lw=1.0)
    ax.set_ylabel("CoM perigee altitude [km]")
    ax.set_xlabel("Tn (orbits)")
    ax.grid(alpha=0.3)
    env = p.environment
    fig.suptitle(f"{results.ds.attrs.get('model', '')}: J2 {'on' if env.j2 else 'off'}, drag {'on' if env.drag else 'off'}")
    path = Path(path)
    fig.savefig(path, dpi=120)
    return path


__all__ = ["perigee_altitude_m", "plot_environment"]
