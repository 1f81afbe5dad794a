"""Browser viewer of a saved results file: ``mmet-mb view run.nc``.

Starts a viser server (127.0.0.1 by default) with the Earth, the osculating orbit, the
MMET bodies and tether, playback controls and uPlot panels, and serves until Ctrl-C. A release
run (``mmet_mb.release``) also shows the new orbits once playback passes the cut.

    python -m viewer.app run.nc --port 8080
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .data import arrays_from_dataset, as_dataset, geometry_from_dataset
from .playback import Player
from .server import DEFAULT_HOST, DEFAULT_PORT, make_server, serve_forever, server_url
from .timeline import Timeline


def load_timeline(results: Any, label: str | None = None) -> Timeline:
    """A :class:`Timeline` of a results file, Dataset or Results, validated (one-line errors)."""
    label = label or (str(results) if isinstance(results, (str, Path)) else None)
    ds = as_dataset(results, label)
    geometry = geometry_from_dataset(ds, label)
    return Timeline(geometry, *arrays_from_dataset(ds, label))


class ResultsViewer:
    """A running viewer of one results file or Dataset (and optionally a second one, drawn as a
    translucent ghost beside it with its traces in the plots); :meth:`close` stops it."""

    def __init__(self, results: Any, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, fps: float = 30.0,
                 speed: float | None = None, start: bool = True, source_name: str | None = None,
                 plots: bool = True, ghost: Any = None):
        self.timeline = load_timeline(results, source_name)   # validate both before opening a port
        self.ghost = load_timeline(ghost) if ghost is not None else None
        ghost_label = Path(ghost).stem if isinstance(ghost, (str, Path)) else "b"
        self.server = make_server(host, port)
        try:
            self.player = Player(self.server, self.timeline, fps=fps, speed=speed, show_plots=plots,
                                 ghost=self.ghost, ghost_label=ghost_label)
            self.player.render(self.player.t)
        except BaseException:
            self.server.stop()
            raise
        if start:
            self.player.start()

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def url(self) -> str:
        return server_url(self.server)

    def close(self) -> None:
        self.player.stop()   # the render thread first: handles used after stop() only warn
        self.server.stop()

    def __enter__(self) -> "ResultsViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def main_view(path: str | Path, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
              speed: float | None = None, other: str | Path | None = None) -> int:
    """Serve the viewer of a results file (and ``other`` as a ghost) until Ctrl-C: what
    ``mmet-mb view FILE [OTHER]`` calls.

    A missing or malformed file raises :class:`viewer.data.ResultsFileNotFoundError` /
    :class:`viewer.data.ResultsFileError` (both ``mmet_mb.results.ResultsFileError``, so
    ``MmetError``) with a one-line message, before any port is opened.
    """
    viewer = ResultsViewer(path, host=host, port=port, speed=speed, ghost=other)
    print(f"mmet-mb viewer: {viewer.url}  (Ctrl-C to stop)", flush=True)
    serve_forever(viewer.close)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m viewer.app FILE [--host H] [--port P]``."""
    from mmet_mb.errors import MmetError

    parser = argparse.ArgumentParser(prog="viewer", description="Browser viewer of an mmet_mb results file")
    parser.add_argument("file")
    parser.add_argument("--host", default=DEFAULT_HOST)
    parser.add_argument("--port", type=int, default=DEFAULT_PORT)
    parser.add_argument("--speed", type=float, default=None, help="simulated seconds per wall second")
    args = parser.parse_args(argv)
    try:
        main_view(args.file, host=args.host, port=args.port, speed=args.speed)
    except MmetError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
