"""The thesis' figures for a run, as PNGs named after the thesis' figure numbers where it has them.

Each figure is one observable against Tn (orbits). ``THESIS_FIGURES`` maps (model, observable, Tn) to
the thesis figure number (List of Figures, ch. 3); other combinations get a descriptive name only.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

from .results import Results  # noqa: E402

# observable: (axis label, title words, scale to the plotted unit)
QUANTITIES = {
    "psi": ("ψ [rad]", "angular displacement (spin-up)", 1.0),
    "psi_dot": ("ψ̇ [rad/s]", "spin rate relative to the local vertical", 1.0),
    "theta": ("θ [rad]", "true anomaly (elliptical orbit)", 1.0),
    "R": ("R [km]", "distance R of the centre of mass", 1e-3),
    "alpha": ("α [rad]", "out-of-plane angle", 1.0),
    "gamma": ("γ [rad]", "rolling angle", 1.0),
}

_CH3 = {
    "dumbbell_tether": {("psi", 400.01): "3.4", ("psi", 40.01): "3.5", ("psi", 4.01): "3.6",
                        ("theta", 400.01): "3.7", ("theta", 4.01): "3.8", ("R", 400.01): "3.9",
                        ("R", 4.01): "3.10", ("alpha", 4.01): "3.11"},
    "dumbbell_mmet": {("psi", 400.01): "3.17", ("psi", 4.01): "3.18", ("theta", 400.01): "3.19",
                      ("theta", 4.01): "3.20", ("alpha", 4.01): "3.21", ("R", 400.01): "3.22",
                      ("R", 40.01): "3.23", ("R", 4.01): "3.24"},
    "cylindrical_mmet": {("psi", 400.01): "3.30", ("psi", 4.01): "3.31", ("R", 400.01): "3.32",
                         ("R", 4.01): "3.33", ("theta", 400.01): "3.34", ("theta", 4.01): "3.35",
                         ("alpha", 4.01): "3.36", ("gamma", 4.01): "3.37"},
    "rigid_mmet": {("psi", 400.01): "3.49", ("psi", 4.01): "3.50", ("theta", 400.01): "3.51",
                   ("theta", 4.01): "3.52", ("alpha", 4.01): "3.53", ("R", 400.01): "3.54",
                   ("R", 4.01): "3.55", ("gamma", 4.01): "3.56"},
}
THESIS_FIGURES = {(model, q, tn): fig for model, table in _CH3.items() for (q, tn), fig in table.items()}


def thesis_figure_number(model: str, quantity: str, orbits: float) -> str | None:
    for tn in (4.01, 40.01, 400.01):
        if abs(orbits - tn) < 1e-6 and (model, quantity, tn) in THESIS_FIGURES:
            return THESIS_FIGURES[(model, quantity, tn)]
    return None


def figure_path(out_dir: Path, model: str, quantity: str, orbits: float) -> Path:
    number = thesis_figure_number(model, quantity, orbits)
    stem = f"{model}_{quantity}_Tn{orbits:g}"
    return out_dir / (f"fig_{number.replace('.', '_')}_{stem}.png" if number else f"{stem}.png")


def plot_quantity(results: Results, quantity: str, path: Path) -> Path:
    label, words, scale = QUANTITIES[quantity]
    orbits = results.orbits
    fig = Figure(figsize=(7.0, 3.6), dpi=110)
    ax = fig.add_subplot()
    ax.plot(orbits, results[quantity].values * scale, lw=0.9)
    ax.set_xlabel("Tn [orbits]")
    ax.set_ylabel(label)
    number = thesis_figure_number(results.model, quantity, orbits[-1])
    prefix = f"Fig. {number} analogue: " if number else ""
    ax.set_title(f"{prefix}{results.model}, {words} (Tn = {orbits[-1]:g})", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    return path


def write_figures(results: Results, out_dir: str | Path) -> list[Path]:
    """Every chapter-3 figure the run's observables allow; returns the written paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    orbits = float(results.orbits[-1])
    written = []
    for quantity in QUANTITIES:
        if quantity in results:
            written.append(plot_quantity(results, quantity, figure_path(out, results.model, quantity, orbits)))
    if results.model == "rigid_mmet":
        from .tether_potential import plot_potential_comparison
        written.extend(Path(p) for p in plot_potential_comparison(out))
    return written
