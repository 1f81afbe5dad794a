"""The thesis' figures of one run, as PNGs named after the thesis' figure numbers.

``FIGURES`` is the thesis' List of Figures (ch. 3–9) as data: for each model (or controller, ch. 8–9)
which observable(s) a figure shows at which Tn. :func:`write_figures` draws every figure a results
file can make; quantities without a thesis number at that Tn are still drawn, under a plain name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure   # Agg canvas; no pyplot global state

from ..results import Results, ResultsFileError
from .potential import plot_potential_comparison
from .release import plot_release_orbits

# Plot quantity → (y label, caption words, transform of the results, variables the transform needs).
# A transform gets Results holding those variables and returns (x, y) arrays.


def _series(name, scale=1.0):
    return lambda r: (r.orbits, r[name].values * scale)


def _length_ratio(r):
    return r.orbits, r["L1"].values / r.params.tether.length_m


def _psi_ddot(r):
    return r.orbits, np.gradient(r["psi_dot"].values, r.t)


def _phase(r):
    return r["psi"].values, r["psi_dot"].values


def _error_phase(r):
    return r["e"].values, r["ec"].values


def _plain(name, label, words, scale=1.0):
    return name, (label, words, _series(name, scale), (name,))


QUANTITIES = dict([
    _plain("psi", "ψ [rad]", "angular displacement (spin-up)"),
    _plain("psi_dot", "ψ̇ [rad/s]", "angular velocity"),
    ("psi_ddot", ("ψ̈ [rad/s²]", "angular acceleration", _psi_ddot, ("psi_dot",))),
    _plain("theta", "θ [rad]", "true anomaly (elliptical orbit)"),
    _plain("R", "R [km]", "distance R of the centre of mass", 1e-3),
    _plain("alpha", "α [rad]", "out-of-plane angle"),
    _plain("gamma", "γ [rad]", "rolling angle"),
    ("L_ratio", ("L1/L0", "stretched length vs static length", _length_ratio, ("L1",))),
    _plain("L_cmd", "L_cmd [km]", "commanded sub-span length", 1e-3),
    ("phase", ("ψ̇ [rad/s]", "phase portrait (x: ψ [rad])", _phase, ("psi", "psi_dot"))),
    ("error_phase", ("ec [rad/s]", "error phase portrait (x: e [rad])", _error_phase, ("e", "ec"))),
    _plain("V", "V", "Lyapunov function V = s²/2"),
    _plain("V_dot", "V̇", "time derivative of the Lyapunov function"),
])


@dataclass(frozen=True)
class ThesisFigure:
    number: str
    owner: str            # model name, or "flc"/"smc"/"fsmc" for ch. 8–9
    orbits: float
    quantities: tuple     # plot quantities or raw observable names (e.g. "axial_m1", "axial_P1")


def _table(owner, rows):
    return [ThesisFigure(n, owner, tn, tuple(q.split("&"))) for n, q, tn in rows]


FIGURES = (
    _table("dumbbell_tether", [("3.4", "psi", 400.01), ("3.5", "psi", 40.01), ("3.6", "psi", 4.01),
                               ("3.7", "theta", 400.01), ("3.8", "theta", 4.01), ("3.9", "R", 400.01),
                               ("3.10", "R", 4.01), ("3.11", "alpha", 4.01)])
    + _table("dumbbell_mmet", [("3.17", "psi", 400.01), ("3.18", "psi", 4.01), ("3.19", "theta", 400.01),
                               ("3.20", "theta", 4.01), ("3.21", "alpha", 4.01), ("3.22", "R", 400.01),
                               ("3.23", "R", 40.01), ("3.24", "R", 4.01)])
    + _table("cylindrical_mmet", [("3.30", "psi", 400.01), ("3.31", "psi", 4.01), ("3.32", "R", 400.01),
                                  ("3.33", "R", 4.01), ("3.34", "theta", 400.01), ("3.35", "theta", 4.01),
                                  ("3.36", "alpha", 4.01), ("3.37", "gamma", 4.01)])
    + _table("rigid_mmet", [("3.49", "psi", 400.01), ("3.50", "psi", 4.01), ("3.51", "theta", 400.01),
                            ("3.52", "theta", 4.01), ("3.53", "alpha", 4.01), ("3.54", "R", 400.01),
                            ("3.55", "R", 4.01), ("3.56", "gamma", 4.01)])
    + _table("massless_axial", [("4.7", "psi", 400.01), ("4.8", "psi", 4.01), ("4.9", "theta", 400.01),
                                ("4.10", "theta", 4.01), ("4.11", "alpha", 4.01), ("4.12", "R", 400.01),
                                ("4.13", "R", 4.01), ("4.14", "gamma", 4.01), ("4.15", "axial_P1", 4.01),
                                ("4.16", "L_ratio", 4.01)])
    + _table("massless_axial_torsional", [
        ("4.20", "psi", 400.01), ("4.21", "psi", 4.01), ("4.22", "theta", 400.01), ("4.23", "theta", 4.01),
        ("4.24", "alpha", 4.01), ("4.25", "R", 400.01), ("4.26", "R", 4.01), ("4.27", "gamma", 4.01),
        ("4.28", "axial_P1", 4.01), ("4.29", "L_ratio", 4.01), ("4.30", "torsion_P1", 4.01)])
    + _table("massless_flexible", [
        ("4.37", "psi", 400.01), ("4.38", "psi", 4.01), ("4.39", "theta", 400.01), ("4.40", "theta", 4.01),
        ("4.41", "alpha", 4.01), ("4.42", "R", 400.01), ("4.43", "R", 4.01), ("4.44", "gamma", 400.01),
        ("4.45", "axial_P1", 4.01), ("4.46", "L_ratio", 4.01), ("4.47", "torsion_P1", 4.01),
        ("4.48", "pendular_xy_P1", 4.01), ("4.49", "pendular_zy_P1", 4.01)])
    + _table("discrete_axial", [
        ("5.4", "psi", 4.01), ("5.5", "psi", 400.01), ("5.6", "R", 4.01), ("5.7", "R", 400.01),
        ("5.8", "theta", 4.01), ("5.9", "theta", 400.01), ("5.10", "alpha", 4.01), ("5.11", "alpha", 400.01),
        ("5.12", "gamma", 4.01), ("5.13", "axial_m1&axial_P1", 4.01), ("5.14", "axial_m1&axial_P1", 400.01),
        ("5.16", "axial_m{N+1}&axial_P2", 4.01), ("5.17", "axial_m{N+1}&axial_P2", 400.01)])
    + _table("discrete_axial_torsional", [
        ("6.3", "psi", 4.01), ("6.4", "psi", 400.01), ("6.5", "theta", 4.01), ("6.6", "theta", 400.01),
        ("6.7", "R", 4.01), ("6.8", "R", 400.01), ("6.9", "alpha", 4.01), ("6.10", "alpha", 400.01),
        ("6.11", "gamma", 4.01), ("6.12", "axial_m1&axial_P1", 4.01), ("6.13", "axial_m1&axial_P1", 400.01),
        ("6.14", "axial_m{N+1}&axial_P2", 4.01), ("6.15", "axial_m{N+1}&axial_P2", 400.01),
        ("6.16", "torsion_P1", 400.01), ("6.17", "torsion_m1", 400.01), ("6.18", "torsion_P2", 400.01),
        ("6.19", "torsion_m{N+1}", 400.01)])
    + _table("discrete_flexible", [
        ("7.5", "psi", 4.01), ("7.6", "psi", 400.01), ("7.7", "R", 4.01), ("7.8", "R", 400.01),
        ("7.9", "theta", 4.01), ("7.10", "theta", 400.01), ("7.11", "alpha", 4.01), ("7.12", "alpha", 400.01),
        ("7.13", "gamma", 4.01), ("7.14", "axial_m1&axial_P1", 4.01), ("7.15", "axial_m1&axial_P1", 400.01),
        ("7.16", "axial_m{N+1}&axial_P2", 4.01), ("7.17", "axial_m{N+1}&axial_P2", 400.01),
        ("7.18", "pendular_xy_P1", 4.01), ("7.19", "pendular_xy_m1", 4.01), ("7.20", "pendular_xy_P2", 4.01),
        ("7.21", "pendular_xy_m{N+1}", 4.01), ("7.22", "pendular_zy_P1", 4.01), ("7.23", "pendular_zy_m1", 4.01),
        ("7.24", "pendular_zy_P2", 4.01), ("7.25", "pendular_zy_m{N+1}", 4.01)])
    + _table("flc", [("8.15", "psi", 4.01), ("8.16", "psi", 400.01), ("8.17", "psi_dot", 4.01),
                     ("8.18", "psi_dot", 400.01), ("8.19", "psi_ddot", 4.01), ("8.20", "psi_ddot", 400.01),
                     ("8.21", "phase", 4.01), ("8.22", "phase", 400.01), ("8.23", "L_cmd", 4.01),
                     ("8.24", "L_cmd", 400.01)])
    + [f for owner in ("smc", "fsmc") for f in _table(owner, [
        ("9.12", "phase", 4.01), ("9.13", "phase", 400.01), ("9.14", "error_phase", 4.01),
        ("9.15", "error_phase", 400.01), ("9.16", "L_cmd", 4.01), ("9.17", "L_cmd", 400.01),
        ("9.18", "V", 4.01), ("9.19", "V", 400.01), ("9.20", "V_dot", 4.01), ("9.21", "V_dot", 400.01)])]
)


def _owners(results: Results) -> list[str]:
    controller = results.ds.attrs.get("controller", "none")
    return [results.model] + ([controller] if controller != "none" else [])


def _points_per_subspan(results: Results) -> int:
    return sum(1 for b in results.ds["body"].values if str(b).startswith("m")) // 2


def _resolve(results: Results, quantity: str) -> str:
    return quantity.replace("{N+1}", str(_points_per_subspan(results) + 1))


def _matches(orbits: float, tn: float) -> bool:
    return abs(orbits - tn) < 1e-6


def needed_variables(quantity: str) -> tuple:
    """The results variables a plot quantity is computed from (a raw observable: itself)."""
    return QUANTITIES[quantity][3] if quantity in QUANTITIES else (quantity,)


def _missing(results: Results, quantity: str) -> list:
    return [name for name in needed_variables(quantity) if name not in results]


def _data(results: Results, quantity: str):
    if _missing(results, quantity):
        return None
    if quantity in QUANTITIES:
        return QUANTITIES[quantity][2](results)
    return _series(quantity)(results)


def _labels(quantity: str):
    if quantity in QUANTITIES:
        return QUANTITIES[quantity][:2]
    unit = "[rad]" if quantity.startswith(("torsion", "pendular")) else "[m]"
    return f"{quantity} {unit}", quantity.replace("_", " ")


def plot(results: Results, quantities, path: Path, number: str | None = None) -> Path | None:
    """One figure of one or more quantities (overlaid); None when the run has none of them."""
    fig = Figure(figsize=(7.0, 3.6), dpi=110)
    ax = fig.add_subplot()
    drawn = []
    for q in quantities:
        data = _data(results, q)
        if data is None:
            continue
        ax.plot(*data, lw=0.8, label=q)
        drawn.append(q)
    if not drawn:
        return None
    ylabel, words = _labels(drawn[0])
    portrait = drawn[0] in ("phase", "error_phase")
    ax.set_xlabel({"phase": "ψ [rad]", "error_phase": "e [rad]"}.get(drawn[0], "Tn [orbits]"))
    ax.set_ylabel(ylabel if len(drawn) == 1 else "displacement")
    if len(drawn) > 1:
        ax.legend(fontsize=8)
    prefix = f"Fig. {number} analogue: " if number else ""
    ax.set_title(f"{prefix}{results.model}, {words} (Tn = {results.orbits[-1]:g})", fontsize=9)
    ax.grid(alpha=0.3)
    if not portrait:
        ax.set_xlim(results.orbits[0], results.orbits[-1])
    fig.tight_layout()
    fig.savefig(path)
    return path


def check_parameters(results: Results) -> None:
    """One-line ResultsFileError when the run's ``parameters_toml`` attribute cannot be read back
    (the figures need it), so nothing is drawn from a damaged file."""
    try:
        results.params
    except Exception as err:        # TOML syntax, or keys/values Parameters refuses
        source = results.ds.encoding.get("source", "the results")
        detail = " ".join(str(err).split())[:160]
        raise ResultsFileError(f"results file {source}: its parameters_toml attribute is not a readable "
                               f"parameter set ({type(err).__name__}: {detail})") from None


def write_figures(results: Results, out_dir: str | Path, *, controller_only: bool = False,
                  skipped: list | None = None) -> list[Path]:
    """Every thesis figure the run can make, plus the basic observables under plain names.

    ``controller_only``: just the controller chapters' figures (ch. 8–9) of a controlled run.
    ``skipped``: a list that receives ``(figure, missing variables)`` for each figure (or overlaid trace)
    left out because the run lacks its variables.
    A damaged ``parameters_toml`` attribute raises ResultsFileError before anything is written.
    """
    check_parameters(results)
    skipped = [] if skipped is None else skipped
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    orbits = float(results.orbits[-1])
    owners = _owners(results)
    stem = f"{results.model}_{owners[-1]}_Tn{orbits:g}" if len(owners) > 1 else f"{results.model}_Tn{orbits:g}"
    if controller_only:
        owners = owners[1:]

    def note_missing(label, quantities):
        missing = [name for q in quantities for name in _missing(results, q)]
        if missing:
            skipped.append((label, tuple(dict.fromkeys(missing))))

    written, covered = [], set()
    for f in FIGURES:
        if f.owner in owners and _matches(orbits, f.orbits):
            quantities = tuple(_resolve(results, q) for q in f.quantities)
            name = f"fig_{f.number.replace('.', '_')}_{stem}_{'_'.join(quantities)}.png"
            note_missing(f"Fig. {f.number} ({' & '.join(quantities)})", quantities)
            path = plot(results, quantities, out / name, f.number)
            if path:
                written.append(path)
                covered.update(quantities)
    extras = ("e", "u_ctrl") if controller_only else (
        "psi", "psi_dot", "theta", "R", "alpha", "gamma", "L_ratio", "stress_max", "e", "u_ctrl")
    for q in extras:
        if q not in covered:
            note_missing(q, (q,))
            path = plot(results, (q,), out / f"{stem}_{q}.png")
            if path:
                written.append(path)
    if controller_only:
        return written
    if "release_time_s" in results.ds.attrs:
        written.append(Path(plot_release_orbits(results, out / f"release_orbits_{stem}.png")))
    if "plan_targets" in results.ds.attrs:         # a plan's release run: its targets and energy budget
        from .plan import plot_plan_efficiency, plot_plan_orbits
        written.append(plot_plan_orbits(results, out / f"plan_orbits_{stem}.png"))
        written.append(plot_plan_efficiency(results, out / f"plan_efficiency_{stem}.png"))
    if results.model == "rigid_mmet":
        for number, path in zip(("3_47", "3_48"), plot_potential_comparison(out)):
            path = Path(path)
            written.append(path.rename(path.with_name(f"fig_{number}_{path.name}")))
    return written
