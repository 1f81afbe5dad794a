"""``mmet-mb``: run, view and plot MMET simulations from the shell.

A user's mistake gets one line on stderr and exit status 2, never a traceback. This module holds the
argument parser of every subcommand (with the converters of its typed options) and ``main``.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import MmetError
from .run import cmd_run
from .serve import cmd_live, cmd_view
from .studies import cmd_figures, cmd_models, cmd_modes, cmd_plan, cmd_sweep


def _orbits(text: str, flag: str = "--orbits", alternatives: str = "") -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{flag} {text!r} is not a number{alternatives}") from None
    if not 0 < value <= 1e5:
        raise argparse.ArgumentTypeError(f"{flag} {value:g} is outside the allowed range (0, 1e5]")
    return value


def _after_orbits(text: str) -> float | str:
    return text if text == "longest" else _orbits(text, "--after-orbits", " or 'longest'")


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--workers {text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"--workers {value} must be at least 1")
    return value


def build_parser() -> argparse.ArgumentParser:
    from ..models import MODELS
    from ..parameters import VIEWER_HOST, VIEWER_PORT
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
    from ..interrupts import Terminated, terminate_raises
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

