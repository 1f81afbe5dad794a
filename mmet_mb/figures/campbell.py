"""The Campbell diagram of the flexible tether along the spin-up (mmet_mb.modes; docs/resonance.md).

Left: the pendular mode frequencies in the frame spinning with the tether against ψ̇/n for several
discretisations, with the excitation lines. Right: the detuning of the lowest in-plane "bent" mode
from ψ̇ (its principal parametric resonance with the gravity gradient at 2ψ̇ is where it crosses zero)
and, optionally, the growth rate of small motions with the orbit's true gravity gradient.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure   # Agg canvas; no pyplot global state

from ..modes import campbell, chain_layout, excitation_lines
from ..modes.stability import growth_map
from ..parameters import Parameters

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


def _layouts(points, params: Parameters | None):
    out = []
    for N in points:
        p = Parameters.from_dict(params.to_dict()) if params is not None else Parameters()
        if N == 0:
            out.append(("massless", chain_layout(p, "massless_flexible")))
        else:
            p.discretisation.points_per_subspan = int(N)
            out.append((f"N = {N}", chain_layout(p)))
    return out


def plot_campbell(out_dir, points=(5, 10, 20), spin_range=(5.0, 20.0), params: Parameters | None = None,
                  growth=False, growth_range=(12.5, 16.0), onsets=None) -> list[Path]:
    """campbell.png in out_dir: N = 0 means the massless_flexible model. ``growth``: True computes the
    growth rates (a few CPU-minutes per discretisation), or a mapping N → (ψ̇/n, growth per orbit)
    computed before with :func:`mmet_mb.modes.stability.growth_map`. ``onsets``: N → observed onset ψ̇/n."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ratios = np.linspace(spin_range[0], spin_range[1], 61)
    fig = Figure(figsize=(13, 6), layout="constrained")
    ax, zoom = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for N, (label, layout), colour in zip(points, _layouts(points, params), COLOURS):
        cmap = campbell(layout, ratios)
        for kind, style in (("in_plane", "-"), ("out_of_plane", ":")):
            for order in range(1, 7):
                curve = cmap.family(kind, order)
                ax.plot(ratios, curve, style, color=colour, lw=1.2,
                        label=f"{label} {kind.replace('_', '-')}" if order == 1 else None)
        bent = cmap.family("in_plane", 1, "bent")
        zoom.plot(ratios, bent - ratios, color=colour, lw=1.5, label=f"{label}: ω_V − ψ̇")
        if growth is True:
            fine = np.arange(growth_range[0], growth_range[1] + 1e-9, 0.1)
            rates = growth_map(layout, fine) * 2 * np.pi / layout.mean_motion_rad_s
        elif growth and N in growth:
            fine, rates = growth[N]
        if growth is True or (growth and N in growth):
            zoom.plot(fine, rates, "--", color=colour, lw=1.2, label=f"{label}: growth per orbit (true tide)")
        if onsets and N in onsets:
            zoom.axvline(onsets[N], color=colour, lw=0.8, ls=":")
            zoom.annotate(f"onset {label}", (onsets[N], 0.45), rotation=90, fontsize=7, color=colour,
                          ha="right", va="top")
    for name, line in excitation_lines(ratios).items():
        ax.plot(ratios, line, color="0.4" if name.startswith(("2ψ̇", "ψ̇")) else "0.75",
                lw=0.8, ls="-." if name.startswith("ψ̇") else "-")
        ax.annotate(name, (ratios[-1], line[-1]), fontsize=7, color="0.3", ha="right", va="bottom")
    ax.set_xlim(*spin_range)
    ax.set_ylim(0, 50)
    ax.set_xlabel("spin rate ψ̇ / n")
    ax.set_ylabel("mode frequency ω / n (frame spinning with the tether)")
    ax.set_title("Pendular modes: solid in-plane, dotted out-of-plane\n(axial ≥ 320 n, off scale)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    zoom.axhline(0.0, color="0.5", lw=0.8)
    zoom.set_xlim(10.0, spin_range[1])
    zoom.set_ylim(-0.6, 1.2)
    zoom.set_xlabel("spin rate ψ̇ / n")
    zoom.set_ylabel("ω_V − ψ̇ [n]  ·  growth rate [1/orbit]")
    zoom.set_title("Lowest in-plane 'bent' mode V: detuning from ψ̇\n(parametric resonance with the gravity gradient at 0)",
                   fontsize=10)
    zoom.legend(fontsize=7)
    path = out / "campbell.png"
    fig.savefig(path, dpi=120)
    return [path]
