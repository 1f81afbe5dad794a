"""The browser subcommands: ``view`` (a results file) and ``live`` (a run streamed while it simulates)."""

from __future__ import annotations

from .options import parameters_from, release_of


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

    from ..models import build
    params = parameters_from(args)
    release, orbits = release_of(args)
    scene = build(args.model, params)        # with a release: the static part (each phase builds its own)
    run = None
    if release is not None:
        from ..release import simulate_with_release

        def run(on_chunk):
            return simulate_with_release(args.model, params, orbits, release, args.after_orbits, on_chunk=on_chunk)
    run_live(scene, args.orbits, host=args.host, port=args.port, run=run)
    return 0
