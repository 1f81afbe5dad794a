"""The study subcommands: ``models``, ``figures``, ``plan``, ``modes`` and ``sweep``."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ParameterError
from .options import check_output, parameters_from


def cmd_models(args) -> int:
    from ..models import MODELS
    width = max(len(n) for n in MODELS)
    for info in MODELS.values():
        print(f"{info.name:<{width}}  {info.thesis:<14}  {info.summary}")
    return 0


def cmd_figures(args) -> int:
    from ..figures import plot_comparison, write_figures
    from ..results import Results
    if args.all:
        from ..figures import write_figure_set
        index = write_figure_set(args.out, args.orbits, progress=False if args.no_progress else None)
        print(f"figure set → {index}")
        return 0
    if args.campbell:
        from ..figures.campbell import plot_campbell
        points = [int(v) for v in args.campbell_points.split(",")]
        for p in plot_campbell(args.out, points, growth=args.growth):
            print(p)
        if not args.results:
            return 0
    if not args.results:
        raise ParameterError("figures needs a results file (or --all, --campbell)")
    from ..figures.thesis import check_parameters
    runs = [Results.load(path) for path in args.results]
    for results in runs:               # every file readable before the first figure is drawn
        check_parameters(results)
    for path, results in zip(args.results, runs):
        skipped = []
        for p in write_figures(results, args.out, skipped=skipped):
            print(p)
        if skipped:
            listed = "; ".join(label if names == (label,) else f"{label} (needs {', '.join(names)})"
                               for label, names in skipped)
            print(f"mmet-mb: figures: {path}: skipped {len(skipped)} whose variables are not in the file: {listed}",
                  file=sys.stderr)
    if len(runs) > 1:
        for p in plot_comparison(runs, args.out):
            print(p)
    return 0


def cmd_plan(args) -> int:
    """``plan``: the spin-up and release that put a payload on the target orbit (mmet_mb.plan)."""
    from ..plan import plan, plan_table
    out = Path(args.out)
    check_output(out)
    result = plan(args.target or [], model=args.model, params=parameters_from(args), torque_Nm=args.torque_Nm,
                  max_orbits=args.max_orbits, spin_up_orbits=args.spin_up_orbits, verify=args.verify,
                  after_orbits=args.after_orbits)
    result.results.save(out)
    print(plan_table(result))
    print(f"release run → {out}")
    if result.verify_results is not None:
        verify_out = out.with_suffix(".verify.nc")
        result.verify_results.save(verify_out)
        print(f"{args.verify} run of the same plan → {verify_out}")
    if args.figures:
        from ..figures import write_figures
        for path in write_figures(result.results, args.figures):
            print(path)
    return 0 if result.met else 1


def cmd_modes(args) -> int:
    from ..modes import chain_layout, format_table, mode_table
    if args.model not in ("discrete_flexible", "massless_flexible"):
        raise ParameterError(f"--model must be discrete_flexible or massless_flexible for the mode map (got {args.model})")
    if not -1.0 < args.spin_n <= 1e4:
        raise ParameterError(f"--spin-n must be in (-1, 1e4] (ψ̇/n; got {args.spin_n})")
    layout = chain_layout(parameters_from(args), args.model)
    print(format_table(layout, args.spin_n, mode_table(layout, args.spin_n), args.max_frequency))
    return 0


def cmd_sweep(args) -> int:
    from ..sweep import load_sweep, run_sweep, summary_lines
    spec = load_sweep(args.sweep_file)
    if args.dask and args.workers is not None:
        raise ParameterError("--workers sets the local pool's size; a Dask cluster has its own workers")
    out = Path(args.out) if args.out else Path(spec.name)
    outcome = run_sweep(spec, out, backend="dask" if args.dask else "local", address=args.dask,
                        workers=args.workers, progress=False if args.no_progress else None)
    for line in summary_lines(outcome):
        print(line)
    return 1 if len(outcome.failed) else 0          # some cases failed (each is listed above)
