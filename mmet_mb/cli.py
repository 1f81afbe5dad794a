"""``mmet-mb``: run, view and plot MMET simulations from the shell.

A user's mistake gets one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import MmetError, ParameterError, SimulationDiverged

EXIT_OVERSTRESSED = 3     # run: the tether's stress exceeded its strength; the run stopped there (README)


def _parameters(args):
    from .parameters import Parameters, set_parameter
    params = Parameters.from_toml(args.params) if args.params else Parameters()
    for item in args.set or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"--set {item!r} must look like section.key=value")
        set_parameter(params, key.strip(), value.strip())
    if getattr(args, "controller", None):
        set_parameter(params, "control.controller", args.controller)
    if getattr(args, "beta", None) is not None:
        if params.control.controller != "fsmc":
            raise ParameterError("--beta weights the hybrid controller: use it with --controller fsmc")
        set_parameter(params, "control.beta", args.beta)
    return params


def _check_output(path: Path) -> None:
    if path.exists() and path.is_dir():
        raise ParameterError(f"--out {path} is a directory; give a file name such as run.nc")
    if path.suffix != ".nc":
        raise ParameterError(f"--out {path} must end in .nc (NetCDF)")


def cmd_models(args) -> int:
    from .models import MODELS
    width = max(len(n) for n in MODELS)
    for info in MODELS.values():
        print(f"{info.name:<{width}}  {info.thesis:<14}  {info.summary}")
    return 0


def cmd_run(args) -> int:
    from .interrupts import exit_code, stop_on_signals
    from .models import build
    from .outputs import RunOutputs
    from .simulation import Checkpoint, simulate
    out = Path(args.out)
    _check_output(out)
    params = _parameters(args)
    every = args.checkpoint_every
    if every is not None and not 0 < every <= 1e5:          # also NaN
        raise ParameterError(f"--checkpoint-every {every:g} is outside the allowed range (0, 1e5] orbits")
    if args.release_at_time is not None or args.release_when is not None:
        with RunOutputs(out, figures=_path(args.figures)) as outputs:
            return _cmd_run_release(args, params, outputs)
    if params.tether.break_at_strength:
        with RunOutputs(out, figures=_path(args.figures)) as outputs:
            return _cmd_run_breaks(args, params, outputs)
    checkpoint_path = Path(args.checkpoint) if args.checkpoint else out.with_suffix(".checkpoint")
    uses_checkpoint = every is not None or args.resume
    with RunOutputs(out, checkpoint_path if uses_checkpoint else None, _path(args.figures)) as outputs:
        scene = build(args.model, params)
        checkpoint = Checkpoint(str(checkpoint_path), every) if every is not None else None
        try:
            results = simulate(scene, args.orbits, progress=False if args.no_progress else None,
                               checkpoint=checkpoint, resume=str(checkpoint_path) if args.resume else None)
        except SimulationDiverged as err:
            if err.partial is not None and err.partial.ds.sizes.get("t", 0):
                with stop_on_signals():                  # a signal waits for the file (the run is over)
                    saved = outputs.save(err.partial, outputs.partial)
                raise SimulationDiverged(f"{err} (samples up to the failure saved in {saved})") from None
            raise
        with stop_on_signals():                          # a signal waits for the file (the run is over)
            outputs.save(results)
            status = results.ds.attrs.get("status", "complete")
            outputs.finish(status)
        if status == "interrupted":                      # one line: where the samples are, how to go on
            print(f"mmet-mb: {outputs.interrupted_line(results, args.argv)}", file=sys.stderr)
            return exit_code(results.ds.attrs.get("interrupted_by"))
        print(f"{args.model}: {len(results.t)} samples to Tn = {results.orbits[-1]:.4g} "
              f"(t = {results.t[-1]:.6g} s, step {results.ds.attrs['step_s']:.4g} s, {status}) → {out}")
        if "stress_max" in results:
            print(f"peak tether stress {float(results['stress_max'].max()):.4g} Pa")
        if status == "overstressed":
            print(f"mmet-mb: {results.ds.attrs['status_reason']}; the run stopped there, samples up to it → {out} "
                  f"(exit {EXIT_OVERSTRESSED}; --set tether.break_at_strength=true lets the sub-span break and the run "
                  "go on)", file=sys.stderr)
        _figures(results, args.figures)
    return EXIT_OVERSTRESSED if status == "overstressed" else 0


def _path(text: str | None) -> Path | None:
    return Path(text) if text else None


def _figures(results, folder: str | None) -> None:
    """Write the figures of ``results`` into ``folder`` (if given); a failure is one line (the results are saved)."""
    if not folder:
        return
    from .figures import write_figures
    from .files import OutputError
    try:
        paths = write_figures(results, folder)
    except OSError as err:
        raise OutputError(f"--figures {folder}: {err.strerror or err} (the results file is written)") from None
    print(f"{len(paths)} figures → {folder}")


def _cmd_run_release(args, params, outputs) -> int:
    """``run`` with --release-at-time / --release-when: run, cut the tether, free flight (mmet_mb.release)."""
    import warnings
    from .release import release_table, simulate_with_release
    out = outputs.out
    if args.checkpoint_every is not None or args.resume:
        raise ParameterError("--checkpoint-every / --resume do not combine with a release")
    release, orbits = _release_of(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        results = simulate_with_release(args.model, params, orbits, release, args.after_orbits,
                                        progress=False if args.no_progress else None)
    outputs.save(results)
    print(release_table(results))
    for w in caught:
        print(f"mmet-mb: warning: {w.message}", file=sys.stderr)
    attrs = results.ds.attrs
    print(f"{args.model}: released at t = {attrs['release_time_s']:.6g} s (Tn = {attrs['release_orbits']:.6g}), "
          f"free flight to Tn = {results.orbits[-1]:.6g} (step {attrs['after_step_s']:.4g} s, {attrs['status']}) → {out}")
    _figures(results, args.figures)                           # includes the post-release orbits
    return 130 if attrs["status"] == "interrupted" else 0


def _cmd_run_breaks(args, params, outputs) -> int:
    """``run`` with tether.break_at_strength = true: an overstressed sub-span breaks and the run goes on."""
    from .release import simulate_with_breaks
    out = outputs.out
    if args.checkpoint_every is not None or args.resume:
        raise ParameterError("--checkpoint-every / --resume do not combine with tether.break_at_strength = true")
    results = simulate_with_breaks(args.model, params, args.orbits, progress=False if args.no_progress else None)
    outputs.save(results)
    attrs = results.ds.attrs
    for n in range(1, int(attrs.get("break_count", 0)) + 1):
        g = lambda key: attrs[f"break_{n}_{key}"]  # noqa: E731
        print(f"sub-span {g('subspan')} broke at t = {g('time_s'):.6g} s (Tn = {g('orbits'):.4g}): stress "
              f"{g('stress_Pa'):.4g} Pa > strength {g('strength_Pa'):.4g} Pa; {g('freed')} free on a = "
              f"{g('payload_a_m') / 1e3:.1f} km, e = {g('payload_e'):.4f}, perigee {g('payload_r_per_m') / 1e3:.1f} km")
    print(f"{args.model}: {len(results.t)} samples to Tn = {results.orbits[-1]:.4g} (t = {results.t[-1]:.6g} s, "
          f"step {attrs['step_s']:.4g} s, {attrs['status']}, {attrs.get('break_count', 0)} break(s)) → {out}")
    _figures(results, args.figures)
    return {"interrupted": 130, "overstressed": EXIT_OVERSTRESSED}.get(attrs["status"], 0)


def _release_of(args) -> tuple:
    """(release, orbits to search) of --release-at-time / --release-when (None: no release asked for)."""
    from .release import ReleaseAt, parse_release_when
    if args.release_at_time is not None:
        return ReleaseAt(args.release_at_time), None      # --orbits is not used
    if args.release_when is not None:
        return parse_release_when(args.release_when), args.orbits
    return None, args.orbits


def _after_orbits(text: str) -> float | str:
    return text if text == "longest" else _orbits(text, "--after-orbits", " or 'longest'")


def cmd_figures(args) -> int:
    from .figures import plot_comparison, write_figures
    from .results import Results
    if args.all:
        from .figures import write_figure_set
        index = write_figure_set(args.out, args.orbits, progress=False if args.no_progress else None)
        print(f"figure set → {index}")
        return 0
    if args.campbell:
        from .figures.campbell import plot_campbell
        points = [int(v) for v in args.campbell_points.split(",")]
        for p in plot_campbell(args.out, points, growth=args.growth):
            print(p)
        if not args.results:
            return 0
    if not args.results:
        raise ParameterError("figures needs a results file (or --all, --campbell)")
    from .figures.thesis import check_parameters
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
    from .plan import plan, plan_table
    out = Path(args.out)
    _check_output(out)
    result = plan(args.target or [], model=args.model, params=_parameters(args), torque_Nm=args.torque_Nm,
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
        from .figures import write_figures
        for path in write_figures(result.results, args.figures):
            print(path)
    return 0 if result.met else 1


def cmd_modes(args) -> int:
    from .modes import chain_layout, format_table, mode_table
    if args.model not in ("discrete_flexible", "massless_flexible"):
        raise ParameterError(f"--model must be discrete_flexible or massless_flexible for the mode map (got {args.model})")
    if not -1.0 < args.spin_n <= 1e4:
        raise ParameterError(f"--spin-n must be in (-1, 1e4] (ψ̇/n; got {args.spin_n})")
    layout = chain_layout(_parameters(args), args.model)
    print(format_table(layout, args.spin_n, mode_table(layout, args.spin_n), args.max_frequency))
    return 0


def _check_server_address(args) -> None:
    """A bad --host/--port is refused in one line before the results are read or the model is built."""
    from viewer.server import check_address
    check_address(args.host, args.port)


def cmd_view(args) -> int:
    if args.record:
        from viewer.record import record
        print(record(args.results, args.record, fps=args.fps, duration_s=args.duration, ghost=args.other))
        return 0
    _check_server_address(args)
    from viewer.app import main_view
    return main_view(args.results, host=args.host, port=args.port, other=args.other) or 0


def cmd_live(args) -> int:
    _check_server_address(args)
    from viewer.live import run_live

    from .models import build
    params = _parameters(args)
    release, orbits = _release_of(args)
    scene = build(args.model, params)        # with a release: the static part (each phase builds its own)
    run = None
    if release is not None:
        from .release import simulate_with_release

        def run(on_chunk):
            return simulate_with_release(args.model, params, orbits, release, args.after_orbits, on_chunk=on_chunk)
    run_live(scene, args.orbits, host=args.host, port=args.port, run=run)
    return 0


def cmd_sweep(args) -> int:
    from .sweep import load_sweep, run_sweep, summary_lines
    spec = load_sweep(args.sweep_file)
    if args.dask and args.workers is not None:
        raise ParameterError("--workers sets the local pool's size; a Dask cluster has its own workers")
    out = Path(args.out) if args.out else Path(spec.name)
    outcome = run_sweep(spec, out, backend="dask" if args.dask else "local", address=args.dask,
                        workers=args.workers, progress=False if args.no_progress else None)
    for line in summary_lines(outcome):
        print(line)
    return 1 if len(outcome.failed) else 0          # some cases failed (each is listed above)


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--workers {text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"--workers {value} must be at least 1")
    return value


def _orbits(text: str, flag: str = "--orbits", alternatives: str = "") -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{flag} {text!r} is not a number{alternatives}") from None
    if not 0 < value <= 1e5:
        raise argparse.ArgumentTypeError(f"{flag} {value:g} is outside the allowed range (0, 1e5]")
    return value


def build_parser() -> argparse.ArgumentParser:
    from .models import MODELS
    from .parameters import VIEWER_HOST, VIEWER_PORT
    parser = argparse.ArgumentParser(prog="mmet-mb", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    sub.add_parser("models", help="list the models").set_defaults(func=cmd_models)

    def scene_options(p):
        p.add_argument("--model", required=True, choices=list(MODELS), metavar="MODEL",
                       help=f"one of: {', '.join(MODELS)}")
        p.add_argument("--orbits", type=_orbits, default=4.01, help="simulated time in orbits Tn (default 4.01)")
        p.add_argument("--params", help="parameter file (TOML)")
        p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter")
        p.add_argument("--controller", choices=("none", "flc", "smc", "fsmc"),
                       help="spin-up controller (elastic-tether models): flc (β = 1), smc (β = 0), fsmc")
        p.add_argument("--beta", type=float, help="FSMC weight β in [0, 1] (with --controller fsmc)")

    def release_options(p):
        release = p.add_mutually_exclusive_group()
        release.add_argument("--release-at-time", type=float, metavar="T",
                             help="cut the tether at time T (s; --orbits is then not used) and follow the free bodies")
        release.add_argument("--release-when", metavar="CONDITION",
                             help='cut at the first moment CONDITION holds, searching up to --orbits, e.g. '
                                  '"psi=0,theta=-0.2:0.2": psi of payload 1 crosses 0 mod 2pi with the true anomaly '
                                  'mod 2pi in [-0.2, 0.2] rad; optional payload=2, not_before=SECONDS, '
                                  'pick=first|nearest (nearest: the crossing of the window pass nearest its centre); '
                                  'rad and s, pi allowed (theta=-pi/4:pi/4)')
        p.add_argument("--after-orbits", type=_after_orbits, default=1.0, metavar="TN",
                       help="free flight after the release, in orbital periods, or 'longest' "
                            "(one period of the longest new orbit; default 1)")

    run = sub.add_parser("run", help="simulate a model and write a results file")
    scene_options(run)
    run.add_argument("--out", default="run.nc", help="results file (NetCDF, default run.nc)")
    run.add_argument("--figures", metavar="DIR", help="also write the figures into DIR")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--checkpoint-every", type=float, metavar="ORBITS", help="write restartable state every ORBITS")
    run.add_argument("--checkpoint", metavar="FILE", help="checkpoint file (default: OUT with suffix .checkpoint)")
    run.add_argument("--resume", action="store_true", help="continue from the checkpoint file")
    release_options(run)
    run.set_defaults(func=cmd_run)

    fig = sub.add_parser("figures", help="write the thesis figures of results files as PNGs")
    fig.add_argument("results", nargs="*", help="results files; several: also a comparison figure")
    fig.add_argument("--out", default="figures", help="output folder (default figures/)")
    fig.add_argument("--all", action="store_true", help="run (or reuse) every model and write the whole set")
    fig.add_argument("--orbits", type=_orbits, default=4.01, help="Tn of the runs for --all (default 4.01)")
    fig.add_argument("--no-progress", action="store_true", help="no progress bar")
    fig.add_argument("--campbell", action="store_true", help="the Campbell diagram of the flexible tether (campbell.png)")
    fig.add_argument("--campbell-points", default="5,10,20", metavar="N,N,...",
                     help="mass points per sub-span for --campbell (0: massless_flexible; default 5,10,20)")
    fig.add_argument("--growth", action="store_true", help="with --campbell: the growth rates (minutes of CPU)")
    fig.set_defaults(func=cmd_figures)

    plan = sub.add_parser("plan", help="find the spin-up and release that put a payload on a target orbit")
    plan.add_argument("--model", default="rigid_mmet", metavar="MODEL",
                      help="search model, one rigid body with a motor (default rigid_mmet)")
    plan.add_argument("--target", action="append", metavar="BODY.ELEMENT=VALUE",
                      help="payload1|payload2 . apogee_km|perigee_km (radii)|period_s|c3_km2_s2|argp_deg, "
                           "e.g. payload1.apogee_km=12600; up to two")
    plan.add_argument("--torque-Nm", type=float, metavar="T", help="spin-up torque (default motor.torque_Nm)")
    plan.add_argument("--max-orbits", type=float, default=10.0, metavar="N", help="longest spin-up, orbits (default 10)")
    plan.add_argument("--spin-up-orbits", type=float, metavar="D",
                      help="spin up for exactly D orbits and solve for the torque instead (one target)")
    plan.add_argument("--verify", metavar="MODEL", help="re-run the plan on this model and report its miss")
    plan.add_argument("--after-orbits", type=float, default=1.0, metavar="TN", help="free flight after the cut (default 1)")
    plan.add_argument("--params", help="parameter file (TOML)")
    plan.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter")
    plan.add_argument("--out", default="plan.nc", help="results file of the release run (default plan.nc)")
    plan.add_argument("--figures", metavar="DIR", help="also write the figures into DIR")
    plan.set_defaults(func=cmd_plan)

    modes = sub.add_parser("modes", help="table of the linearised tether modes at a spin rate")
    modes.add_argument("--model", required=True, choices=list(MODELS), metavar="MODEL",
                       help="discrete_flexible or massless_flexible")
    modes.add_argument("--spin-n", type=float, default=12.7, help="spin rate ψ̇/n (default 12.7)")
    modes.add_argument("--params", help="parameter file (TOML)")
    modes.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter")
    modes.add_argument("--max-frequency", type=float, default=2.0, help="largest ω listed, rad/s (default 2)")
    modes.set_defaults(func=cmd_modes)

    def server_options(p):
        p.add_argument("--host", default=VIEWER_HOST, help=f"bind address (default {VIEWER_HOST}: this machine only)")
        p.add_argument("--port", type=int, default=VIEWER_PORT, help=f"port (default {VIEWER_PORT}; 0: any free port)")

    view = sub.add_parser("view", help="browser viewer of a results file")
    view.add_argument("results")
    view.add_argument("other", nargs="?", help="a second results file, drawn as a ghost beside the first")
    server_options(view)
    view.add_argument("--record", metavar="CLIP.mp4", help="write a video of the playback instead of serving")
    view.add_argument("--fps", type=float, default=30.0, help="frames per second of --record (default 30)")
    view.add_argument("--duration", type=float, default=20.0, help="length of --record in s (default 20)")
    view.set_defaults(func=cmd_view)

    live = sub.add_parser("live", help="simulate while streaming to the browser")
    scene_options(live)
    release_options(live)
    server_options(live)
    live.set_defaults(func=cmd_live)

    sweep = sub.add_parser("sweep", help="run a parameter sweep (local processes, or a Dask cluster)")
    sweep.add_argument("sweep_file", metavar="SWEEP.toml", help="sweep file: [sweep], [base], [grid] or [[cases]]")
    sweep.add_argument("--out", metavar="DIR", help="output folder (default: the sweep's name)")
    sweep.add_argument("--workers", type=_workers, metavar="N", help="local worker processes (default: all cores)")
    sweep.add_argument("--dask", metavar="tcp://HOST:PORT", help="run on the Dask cluster at this scheduler address")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(func=cmd_sweep)
    return parser


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    return f"mmet-mb: warning: {message}\n"


def main(argv=None) -> int:
    import warnings
    warnings.formatwarning = _one_line_warning          # users see the message, not our source line
    from .interrupts import Terminated, terminate_raises
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    args.argv = argv
    try:
        with terminate_raises():          # SIGTERM outside a run's integration: exit 143 with one line
            return args.func(args)
    except MmetError as err:
        print(f"mmet-mb: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:
        print(f"mmet-mb: interrupted{' (SIGTERM)' if isinstance(err, Terminated) else ''}", file=sys.stderr)
        return 143 if isinstance(err, Terminated) else 130


if __name__ == "__main__":
    sys.exit(main())
