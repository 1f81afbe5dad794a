"""``mmet-mb view run.nc --record clip.mp4``: a video of the playback, drawn by the browser client.

The viewer serves the run on a free local port, a headless Chromium (:mod:`viewer.browser`)
opens it, and for each video frame the player draws time t_k (the whole run spread evenly over
the clip) and the page renders that scene through viser's ``get_render`` (the 3D view only,
no GUI). imageio's ffmpeg plugin (imageio-ffmpeg ships the ffmpeg binary) encodes the frames
as H.264. The camera is the one the page opens on: the whole orbit with the Earth.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from mmet_mb.errors import ParameterError

MAX_FRAMES = 100_000


def check_record_options(fps: float, duration_s: float, width: int, height: int) -> int:
    """The number of frames; one-line errors naming the option and its range."""
    if not (0 < fps <= 240):
        raise ParameterError(f"--fps = {fps}: must be in (0, 240]")
    if not (0 < duration_s <= 3600):
        raise ParameterError(f"--duration = {duration_s}: must be in (0, 3600] s")
    for name, value in (("width", width), ("height", height)):
        if not (64 <= value <= 4096) or value % 16:
            raise ParameterError(f"video {name} = {value}: must be a multiple of 16 in [64, 4096]")
    n = int(round(fps * duration_s))
    if not 2 <= n <= MAX_FRAMES:
        raise ParameterError(f"--fps × --duration = {n} frames: must be in [2, {MAX_FRAMES}]")
    return n


def record(results: Any, out: str | Path, *, fps: float = 30.0, duration_s: float = 20.0, width: int = 1280,
           height: int = 720, timeout_s: float = 60.0, ghost: Any = None) -> Path:
    """Write an MP4 of the whole run (with ``ghost``, a second run beside it) with
    ``round(fps · duration_s)`` frames; returns its path."""
    n_frames = check_record_options(fps, duration_s, width, height)
    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise ParameterError(f"--record {out}: the clip must be an .mp4 file")
    import imageio.v2 as imageio
    from playwright.sync_api import sync_playwright

    from .app import ResultsViewer
    from .browser import launch

    viewer = ResultsViewer(results, port=0, start=False, plots=False, ghost=ghost)
    # Floating controls over the canvas and no plot panel: the 3D canvas fills the page, so the
    # render has the clip's aspect (get_render draws the WebGL scene only, never the GUI).
    viewer.server.gui.configure_theme(control_layout="floating", dark_mode=False, show_share_button=False)
    try:
        with sync_playwright() as pw, tempfile.TemporaryDirectory(prefix="mmet_record_") as profile:
            context = launch(pw, profile, {"width": width, "height": height})
            try:
                page = context.pages[0] if context.pages else context.new_page()
                page.goto(f"{viewer.url}/?fixedDpr=1", timeout=timeout_s * 1000)
                client = _first_client(viewer, timeout_s)
                page.locator("label", has_text="Playing").first.wait_for(timeout=timeout_s * 1000)  # GUI built
                time.sleep(1.0)   # the overview framing settles on the reported canvas aspect
                t0, t1 = viewer.timeline.t_range()
                out.parent.mkdir(parents=True, exist_ok=True)
                with imageio.get_writer(out, fps=fps, codec="libx264", quality=8, macro_block_size=16) as writer:
                    for k in range(n_frames):
                        viewer.player.render(t0 + (t1 - t0) * k / (n_frames - 1))
                        frame = client.camera.get_render(height, width, transport_format="png", timeout=timeout_s)
                        writer.append_data(over_black(np.asarray(frame)))
            finally:
                context.close()
    finally:
        viewer.close()
    return out


def over_black(rgba: np.ndarray) -> np.ndarray:
    """RGB of an RGBA render composited over the black sky (the render's background is transparent)."""
    if rgba.shape[-1] == 3:
        return rgba
    alpha = rgba[..., 3:4].astype(np.float32) / 255.0
    return np.round(rgba[..., :3].astype(np.float32) * alpha).astype(np.uint8)


def _first_client(viewer, timeout_s: float):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        clients = list(viewer.server.get_clients().values())
        if clients:
            return clients[0]
        time.sleep(0.05)
    raise TimeoutError(f"the browser did not connect to the viewer within {timeout_s:.0f} s")
