"""Live viewer: watch a simulation while it runs in the same process.

:class:`LiveViewer` owns a viser server and a ring buffer of the last N pose frames.
Its :meth:`LiveViewer.push` is the ``on_chunk`` callback of ``simulate(...)``
(docs/results_schema.md, "Streaming"): it only copies the new samples into the ring
buffer under a lock, so it costs microseconds; rendering runs on the viewer's own
thread at a steady frame rate. Browsers may come and go: neither a closed tab nor a
rendering error reaches the simulation.

A release run streams the same way (``simulate_with_release(..., on_chunk=live.push)``, what
``mmet-mb live --release-at-time T`` wires up): at the cut the tether hides and the new orbits
appear, as in playback (:class:`viewer.ring.LiveTimeline`).

    from mmet_mb import build, simulate
    from mmet_mb.results import static_dataset
    scene = build("discrete_flexible")
    with LiveViewer(static_dataset(scene), port=8080) as live:
        results = simulate(scene, orbits=1.0, on_chunk=live.push)
        live.wait()   # keep serving the finished run until Ctrl-C
"""

from __future__ import annotations

import logging
from typing import Any, Callable

from .data import as_dataset, geometry_from_dataset
from .playback import Player
from .ring import LiveTimeline
from .server import DEFAULT_HOST, DEFAULT_PORT, make_server, serve_forever, server_url

log = logging.getLogger(__name__)


class LiveViewer:
    """A viser server streaming pushed chunks; keeps the last ``max_frames`` pose frames scrubbable."""

    def __init__(self, static: Any, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, max_frames: int = 2000,
                 max_samples: int | None = None, fps: float = 30.0, speed: float | None = None):
        """``static``: the static part of the run (``mmet_mb.results.static_dataset(scene)``) or any
        results Dataset/Results/path with the geometry variables and attributes."""
        geometry = geometry_from_dataset(as_dataset(static))
        self.timeline = LiveTimeline(geometry, max_frames, max_samples)
        self.server = make_server(host, port)
        try:
            self.player = Player(self.server, self.timeline, fps=fps, live=True, speed=speed)
        except BaseException:
            self.server.stop()
            raise
        self.chunks_pushed = 0
        self.push_errors = 0
        self.player.start()

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def url(self) -> str:
        return server_url(self.server)

    def push(self, chunk: dict) -> bool:
        """``on_chunk`` callback: store the chunk; False once the user pressed "Stop simulation"."""
        try:
            self.timeline.append_chunk(chunk)
            self.chunks_pushed += 1
        except Exception:  # a malformed chunk costs its frames, never the run
            self.push_errors += 1
            if self.push_errors <= 3:
                log.exception("live viewer: could not store a chunk")
        return not self.player.stop_requested

    __call__ = push

    def wait(self) -> None:
        """Keep serving (scrub the buffered frames) until Ctrl-C, then close."""
        serve_forever(self.close)

    def close(self) -> None:
        self.player.stop()
        self.server.stop()

    def __enter__(self) -> "LiveViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def run_live(scene: Any, orbits: float | None = None, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
             max_frames: int = 2000, keep_serving: bool = True, run: Callable[[Callable], Any] | None = None,
             **simulate_kwargs: Any):
    """Simulate ``scene`` for ``orbits`` while streaming it (what ``mmet-mb live`` calls).

    ``run(on_chunk)``: another run of the same scene to stream instead, e.g. a release run
    (``mmet_mb.release.simulate_with_release(..., on_chunk=on_chunk)``, which the CLI passes: the viewer
    does not import the release package); ``scene`` then gives the static part only.
    Returns the run's results; with ``keep_serving`` the viewer stays up after the run until Ctrl-C.
    """
    from mmet_mb.results import static_dataset
    from mmet_mb.simulation import simulate

    if run is None:
        def run(on_chunk):
            return simulate(scene, orbits, on_chunk=on_chunk, **simulate_kwargs)
    live = LiveViewer(static_dataset(scene), host=host, port=port, max_frames=max_frames)
    print(f"mmet-mb live viewer: {live.url}", flush=True)
    try:
        results = run(live.push)
    except BaseException:
        live.close()
        raise
    if keep_serving:
        print("simulation finished; still serving (Ctrl-C to stop)", flush=True)
        live.wait()
    else:
        live.close()
    return results
