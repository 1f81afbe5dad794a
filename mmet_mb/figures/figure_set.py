"""``mmet-mb figures --all``: run (or reuse) every model and write the thesis' figure set with an index.

Runs are cached as NetCDF in ``<out>/runs/`` and reused when their parameters and Tn match. The
controller figures (ch. 8–9) come from ``discrete_flexible`` runs with each controller, and the FLC's
membership functions and control surface from the controller itself.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..models import MODELS, build
from ..control.flc import FuzzyController
from ..parameters import Parameters
from ..results import Results, ResultsFileError
from ..simulation import simulate
from .control import plot_comparison, plot_control_surface, plot_membership_functions
from .thesis import check_parameters, write_figures

THESIS_MODELS = ["dumbbell_tether", "dumbbell_mmet", "cylindrical_mmet", "rigid_mmet", "massless_axial",
                 "massless_axial_torsional", "massless_flexible", "discrete_axial", "discrete_axial_torsional",
                 "discrete_flexible"]
CONTROLLED_MODEL = "discrete_flexible"
CONTROLLERS = ("flc", "fsmc", "smc")


def cached_run(model: str, params: Parameters, orbits: float, cache: Path, progress=None) -> Results:
    tag = params.control.controller if params.control.controller != "none" else "open"
    path = cache / f"{model}_{tag}_Tn{orbits:g}.nc"
    if path.is_file():
        try:
            cached = Results.load(path)
            check_parameters(cached)            # a damaged cache file is run again, not a traceback
            if cached.params == params and abs(cached.orbits[-1] - orbits) < 1e-9:
                return cached
        except ResultsFileError:
            pass
    results = simulate(build(model, params), orbits, progress=progress)
    results.save(path)
    return results


def write_figure_set(out_dir: str | Path, orbits: float = 4.01, base: Parameters | None = None,
                     progress=None, log=print) -> Path:
    """Every thesis figure for Tn = ``orbits``; returns the index file."""
    out = Path(out_dir)
    cache = out / "runs"
    cache.mkdir(parents=True, exist_ok=True)
    base = base or Parameters()
    entries: list[Path] = []
    for model in THESIS_MODELS:
        if model not in MODELS:
            continue
        results = cached_run(model, base, orbits, cache, progress)
        entries += write_figures(results, out)
        log(f"{model}: Tn = {orbits:g} done")
    if CONTROLLED_MODEL in MODELS:
        runs = [cached_run(CONTROLLED_MODEL, base, orbits, cache, progress)]
        for controller in CONTROLLERS:
            p = Parameters.from_toml_string(base.to_toml())
            p.control.controller = controller
            runs.append(cached_run(CONTROLLED_MODEL, p, orbits, cache, progress))
            entries += write_figures(runs[-1], out, controller_only=True)
            log(f"{CONTROLLED_MODEL} with {controller}: done")
        entries += plot_comparison(runs, out)
        entries += _controller_design_figures(base, out)
    return _write_index(out, entries, orbits)


def _controller_design_figures(p: Parameters, out: Path) -> list[Path]:
    flc = FuzzyController(K_e=p.control.K_e, K_ec=p.control.K_ec, K_u=p.control.K_u)
    return [plot_membership_functions(flc, out / "fig_8_8_membership_e.png", "e"),
            plot_membership_functions(flc, out / "fig_8_9_membership_ec.png", "ec"),
            plot_control_surface(flc, out / "fig_8_10_control_surface.png"),
            plot_membership_functions(flc, out / "fig_8_13_membership_dL.png", "dL")]


_NUMBER = re.compile(r"fig_(\d+|[A-Z])_(\d+)_")


def _caption(path: Path) -> str:
    words = path.stem
    m = _NUMBER.match(path.name)
    if m:
        words = path.stem[m.end():]
    return words.replace("_", " ")


def _write_index(out: Path, entries: list[Path], orbits: float) -> Path:
    """index.md: the figures chapter by chapter (thesis numbers first), with captions and links."""
    by_chapter: dict[str, list[tuple[tuple, Path]]] = {}
    for path in sorted(set(entries)):
        m = _NUMBER.match(path.name)
        chapter = m.group(1) if m else "other"
        key = (int(m.group(2)),) if m else (0,)
        by_chapter.setdefault(chapter, []).append((key, path))
    lines = [f"# mmet_mb thesis figure set (Tn = {orbits:g})", "",
             "Each figure is the analogue of the thesis figure with the same number (Chen 2010, List of "
             "Figures), computed with the project defaults. Figures without a number are extra observables.", ""]
    for chapter in sorted(by_chapter, key=lambda c: (c == "other", int(c) if c.isdigit() else 99)):
        lines += [f"## {'Chapter ' + chapter if chapter != 'other' else 'Other figures'}", ""]
        for key, path in sorted(by_chapter[chapter], key=lambda kv: (kv[0], str(kv[1]))):
            m = _NUMBER.match(path.name)
            number = f"Fig. {m.group(1)}.{m.group(2)}" if m else ""
            lines.append(f"- {number} [{_caption(path)}]({path.relative_to(out).as_posix()})")
        lines.append("")
    index = out / "index.md"
    index.write_text("\n".join(lines))
    return index
