"""Figures of the controllers: the FLC's membership functions (thesis Figs 8.8, 8.9, 8.13) and control
surface (Fig. 8.10), and controlled runs compared with each other and the uncontrolled one (Figs 9.6–9.11).

Built on ``matplotlib.figure.Figure`` with the Agg canvas, never pyplot, so
importing this module does not change anyone's backend or open windows.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..control.flc import FuzzyController
from ..errors import ParameterError
from ..results import Results

# variable -> (thesis figure, axis label of the physical quantity, gain attribute)
_VARIABLES = {
    "e": ("Fig. 8.8", "e (rad)", "K_e"),
    "ec": ("Fig. 8.9", "ec (rad/s)", "K_ec"),
    "dL": ("Fig. 8.13", "ΔL (m)", "K_u"),
}


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=120)
    return path


def plot_membership_functions(flc: FuzzyController, path: str | Path, variable: str = "e") -> Path:
    """Membership functions of ``variable`` ("e", "ec" or "dL"); returns the path.

    Bottom axis: the normalised universe; top axis: the physical value it
    stands for with the controller's current gain.
    """
    if variable not in _VARIABLES:
        raise ParameterError(f"variable = {variable!r} is unknown; allowed: {', '.join(_VARIABLES)}")
    figure_ref, physical_label, gain_name = _VARIABLES[variable]
    gain = getattr(flc, gain_name)
    # inputs are normalised by multiplying with the gain, the output by dividing
    to_physical = (lambda x: x * gain) if variable == "dL" else (lambda x: x / gain)
    to_normalised = (lambda x: x / gain) if variable == "dL" else (lambda x: x * gain)

    universe, memberships = flc.membership_functions()
    fig = Figure(figsize=(7.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for term, mu in memberships.items():
        ax.plot(universe, mu, label=term)
    ax.set_xlim(-1.0, 1.0)
    ax.set_ylim(0.0, 1.05)
    ax.set_xlabel(f"normalised {variable}")
    ax.set_ylabel("degree of membership")
    ax.secondary_xaxis("top", functions=(to_physical, to_normalised)).set_xlabel(physical_label)
    ax.legend(ncol=7, loc="lower center", fontsize="small", frameon=False)
    ax.set_title(f"Gaussian-combination membership functions of {variable} (cf. thesis {figure_ref})",
                 fontsize="medium")
    return _save(fig, path)


def plot_control_surface(flc: FuzzyController, path: str | Path, n: int = 51,
                         kind: str = "surface") -> Path:
    """FLC control surface dL(e, ec) (cf. thesis Fig. 8.10); returns the path.

    ``kind`` is "surface" (3D) or "pcolormesh" (map with contours).
    """
    if kind not in ("surface", "pcolormesh"):
        raise ParameterError(f"kind = {kind!r} is unknown; allowed: surface, pcolormesh")
    e, ec, dL = flc.surface(n)
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    if kind == "surface":
        ax = fig.add_subplot(projection="3d")
        ax.plot_surface(e, ec, dL, cmap="coolwarm", linewidth=0, antialiased=True)
        ax.set_zlabel("ΔL (m)")
    else:
        ax = fig.add_subplot()
        mesh = ax.pcolormesh(e, ec, dL, cmap="coolwarm", shading="auto")
        ax.contour(e, ec, dL, levels=11, colors="k", linewidths=0.5)
        fig.colorbar(mesh, ax=ax, label="ΔL (m)")
    ax.set_xlabel("e (rad)")
    ax.set_ylabel("ec (rad/s)")
    ax.set_title("FLC control surface (cf. thesis Fig. 8.10)", fontsize="medium")
    return _save(fig, path)


COMPARISON_NUMBERS = {  # thesis ch. 9: controllers compared (Tn = 4.01 / 400.01)
    ("psi", 4.01): "9.6", ("psi", 400.01): "9.7", ("psi_dot", 4.01): "9.9", ("psi_dot", 400.01): "9.10",
}


def _label(results: Results) -> str:
    controller = results.ds.attrs.get("controller", "none")
    names = {"none": "uncontrolled", "flc": "FLC (β = 1)", "smc": "SkyhookSMC (β = 0)"}
    return names.get(controller, f"FSMC (β = {results.ds.attrs.get('beta', 0.5):g})")


def plot_comparison(runs: list[Results], out_dir: str | Path) -> list[Path]:
    """The controllers against each other and the uncontrolled baseline (thesis Figs. 9.6–9.11):
    tracking error, spin rate, commanded length and the payload's axial displacement."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    orbits = float(runs[0].orbits[-1])
    written = []
    for quantity, ylabel in (("e", "e = ψ_ref − ψ_in [rad]"), ("psi", "ψ [rad]"), ("psi_dot", "ψ̇ [rad/s]"),
                             ("L_cmd", "L_cmd [km]"), ("axial_P1", "axial_P1 [m]")):
        present = [r for r in runs if quantity in r]
        if not present:
            continue
        fig = Figure(figsize=(7.0, 3.8), dpi=110)
        ax = fig.add_subplot()
        scale = 1e-3 if quantity == "L_cmd" else 1.0
        for r in present:
            ax.plot(r.orbits, r[quantity].values * scale, lw=0.8, label=_label(r))
        number = COMPARISON_NUMBERS.get((quantity, round(orbits, 2)))
        prefix = f"Fig. {number} analogue: " if number else ""
        ax.set_title(f"{prefix}{runs[0].model}, controllers compared (Tn = {orbits:g})", fontsize=9)
        ax.set_xlabel("Tn [orbits]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        name = f"fig_{number.replace('.', '_')}_" if number else ""
        path = out / f"{name}compare_{runs[0].model}_Tn{orbits:g}_{quantity}.png"
        fig.savefig(path)
        written.append(path)
    return written
