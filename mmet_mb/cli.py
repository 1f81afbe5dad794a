"""``mmet-mb``: run, view and plot MMET simulations from the shell.

A user's mistake gets one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import MmetError, ParameterError, SimulationDiverged


def _parameters(args):
    from .parameters import Parameters, set_parameter
    params = Parameters.from_toml(args.params) if args.params else Parameters()
    for item in args.set or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"--set {item!r} must look like section.key=value")
        set_parameter(params, key.strip(), value.strip())
    return params


def _check_output(path: Path) -> None:
    if path.exists() and path.is_dir():
        raise ParameterError(f"--out {path} is a directory; give a file name such as run.nc")
    if path.suffix != ".nc":
        raise ParameterError(f"--out {path} must end in .nc (NetCDF)")


def cmd_models(args) -> int:
    from .builders import MODELS
    width = max(len(n) for n in MODELS)
    for info in MODELS.values():
        print(f"{info.name:<{width}}  {info.thesis:<14}  {info.summary}")
    return 0


def cmd_run(args) -> int:
    from .builders import build
    from .simulation import simulate
    out = Path(args.out)
    _check_output(out)
    params = _parameters(args)
    scene = build(args.model, params)
    from .simulation import Checkpoint
    checkpoint_path = Path(args.checkpoint) if args.checkpoint else out.with_suffix(".checkpoint")
    checkpoint = Checkpoint(str(checkpoint_path), args.checkpoint_every) if args.checkpoint_every else None
    try:
        results = simulate(scene, args.orbits, progress=False if args.no_progress else None,
                           checkpoint=checkpoint, resume=str(checkpoint_path) if args.resume else None)
    except SimulationDiverged as err:
        partial = out.with_suffix(".partial.nc")
        if err.partial is not None and err.partial.ds.sizes.get("t", 0):
            err.partial.save(partial)
            raise SimulationDiverged(f"{err} (samples up to the failure saved in {partial})") from None
        raise
    results.save(out)
    status = results.ds.attrs.get("status", "complete")
    if status == "complete" and (checkpoint or args.resume):
        checkpoint_path.unlink(missing_ok=True)       # the results file supersedes it
    print(f"{args.model}: {len(results.t)} samples to Tn = {results.orbits[-1]:.4g} "
          f"(t = {results.t[-1]:.6g} s, step {results.ds.attrs['step_s']:.4g} s, {status}) → {out}")
    if "stress_max" in results:
        print(f"peak tether stress {float(results['stress_max'].max()):.4g} Pa")
    if args.figures:
        from .figures import write_figures
        paths = write_figures(results, args.figures)
        print(f"{len(paths)} figures → {args.figures}")
    return 130 if status == "interrupted" else 0


def cmd_figures(args) -> int:
    from .figures import write_figures
    from .results import Results
    results = Results.load(args.results)
    paths = write_figures(results, args.out)
    for p in paths:
        print(p)
    return 0


def cmd_view(args) -> int:
    from viewer.app import main_view
    return main_view(args.results, host=args.host, port=args.port) or 0


def cmd_live(args) -> int:
    from viewer.app import main_live
    return main_live(args.model, _parameters(args), orbits=args.orbits, host=args.host, port=args.port) or 0


def _orbits(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--orbits {text!r} is not a number") from None
    if not 0 < value <= 1e5:
        raise argparse.ArgumentTypeError(f"--orbits {value:g} is outside the allowed range (0, 1e5]")
    return value


def build_parser() -> argparse.ArgumentParser:
    from .builders import MODELS
    parser = argparse.ArgumentParser(prog="mmet-mb", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    sub.add_parser("models", help="list the models").set_defaults(func=cmd_models)

    def scene_options(p):
        p.add_argument("--model", required=True, choices=list(MODELS), metavar="MODEL",
                       help=f"one of: {', '.join(MODELS)}")
        p.add_argument("--orbits", type=_orbits, default=4.01, help="simulated time in orbits Tn (default 4.01)")
        p.add_argument("--params", help="parameter file (TOML)")
        p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter")

    run = sub.add_parser("run", help="simulate a model and write a results file")
    scene_options(run)
    run.add_argument("--out", default="run.nc", help="results file (NetCDF, default run.nc)")
    run.add_argument("--figures", metavar="DIR", help="also write the figures into DIR")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--checkpoint-every", type=float, metavar="ORBITS", help="write restartable state every ORBITS")
    run.add_argument("--checkpoint", metavar="FILE", help="checkpoint file (default: OUT with suffix .checkpoint)")
    run.add_argument("--resume", action="store_true", help="continue from the checkpoint file")
    run.set_defaults(func=cmd_run)

    fig = sub.add_parser("figures", help="write the thesis figures of a results file as PNGs")
    fig.add_argument("results")
    fig.add_argument("--out", default="figures", help="output folder (default figures/)")
    fig.set_defaults(func=cmd_figures)

    def server_options(p):
        p.add_argument("--host", default="127.0.0.1", help="bind address (default 127.0.0.1: this machine only)")
        p.add_argument("--port", type=int, default=8080, help="port (0: any free port)")

    view = sub.add_parser("view", help="browser viewer of a results file")
    view.add_argument("results")
    server_options(view)
    view.set_defaults(func=cmd_view)

    live = sub.add_parser("live", help="simulate while streaming to the browser")
    scene_options(live)
    server_options(live)
    live.set_defaults(func=cmd_live)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except MmetError as err:
        print(f"mmet-mb: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mmet-mb: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
