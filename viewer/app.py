"""Browser viewer of a saved results file: ``mmet-mb view run.nc``.

Starts a viser server (127.0.0.1 by default) with the Earth, the osculating orbit, the
MMET bodies and tether, playback controls and uPlot panels, and serves until Ctrl-C. A release
run (``mmet_mb.release``) also shows the new orbits once playback passes the cut.

    python -m viewer.app run.nc --port 8080
"""

from __future__ import annotations

import argparse
import ipaddress
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import viser

from .data import arrays_from_dataset, as_dataset, geometry_from_dataset
from .playback import Player
from .timeline import Timeline

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080


class NonLoopbackHostWarning(UserWarning):
    """The viewer was bound to an address other machines can reach (it has no authentication)."""


def is_loopback(host: str) -> bool:
    if host in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name other than localhost: assume reachable


def make_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> viser.ViserServer:
    """A quiet viser server; port 0 picks a free port (read it back with ``get_port()``)."""
    if not is_loopback(host):
        warnings.warn(f"viewer: listening on {host}, reachable from other machines; the viewer has no "
                      "authentication (use --host 127.0.0.1 to keep it local)", NonLoopbackHostWarning, stacklevel=3)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    server.gui.configure_theme(dark_mode=False, show_share_button=False)  # dark mode breaks uPlot x-ranges
    server.gui.main_panel.dock_right()  # plots dock left: the 3D view keeps the middle uncovered
    return server


class ResultsViewer:
    """A running viewer of one results file or Dataset; :meth:`close` stops it."""

    def __init__(self, results: Any, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, fps: float = 30.0,
                 speed: float | None = None, start: bool = True, source_name: str | None = None):
        label = source_name or (str(results) if isinstance(results, (str, Path)) else None)
        ds = as_dataset(results, label)
        geometry = geometry_from_dataset(ds, label)   # validate before opening a port
        series, poses = arrays_from_dataset(ds, label)
        self.timeline = Timeline(geometry, series, poses)
        self.server = make_server(host, port)
        try:
            self.player = Player(self.server, self.timeline, fps=fps, speed=speed)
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


def server_url(server: viser.ViserServer) -> str:
    """The address a local browser opens (a wildcard bind is reached through 127.0.0.1)."""
    host = server.get_host()
    host = "127.0.0.1" if host in ("0.0.0.0", "") else host
    return f"http://{host}:{server.get_port()}"


def serve_forever(close) -> None:
    """Block until Ctrl-C, then call ``close``."""
    try:
        while True:
            time.sleep(3600.0)
    except KeyboardInterrupt:
        pass
    finally:
        close()


def main_view(path: str | Path, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
              speed: float | None = None) -> int:
    """Serve the viewer of a results file until Ctrl-C: what ``mmet-mb view FILE`` calls.

    A missing or malformed file raises :class:`viewer.data.ResultsFileNotFoundError` /
    :class:`viewer.data.ResultsFileError` (both ``mmet_mb.results.ResultsFileError``, so
    ``MmetError``) with a one-line message, before any port is opened.
    """
    viewer = ResultsViewer(path, host=host, port=port, speed=speed)
    print(f"mmet-mb viewer: {viewer.url}  (Ctrl-C to stop)", flush=True)
    serve_forever(viewer.close)
    return 0


def main_live(model: str, params: Any = None, *, orbits: float = 4.01, host: str = DEFAULT_HOST,
              port: int = DEFAULT_PORT, max_frames: int = 2000, keep_serving: bool = True,
              **simulate_kwargs: Any) -> int:
    """Build ``model`` and simulate it while streaming to the browser: what ``mmet-mb live`` calls.

    The viewer keeps the last ``max_frames`` pose frames scrubbable and, with ``keep_serving``,
    stays up after the run until Ctrl-C. The "Stop simulation" button ends the run cleanly.
    """
    from mmet_mb import Parameters, build

    from .live import run_live

    scene = build(model, params if params is not None else Parameters())
    run_live(scene, orbits, host=host, port=port, max_frames=max_frames, keep_serving=keep_serving,
             **simulate_kwargs)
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
