"""Playback GUI and the one render loop that moves the scene, the read-out and the plots.

GUI callbacks only change state (they run on viser's thread pool); a single loop thread
renders at a steady rate, so a slider drag or a live ``push`` never renders by itself.
Assigning ``handle.value`` from Python runs that handle's callbacks synchronously, so the
loop's own slider updates are marked with a thread-local flag and ignored.

Release runs: the read-out (:mod:`viewer.readout`) names the cut and the new orbits. The
camera keeps following the centre of mass of all bodies, which stays on the old orbit through the cut (the facility, the heaviest
body, stays near it); the scene fades the exaggeration to ×1 (see :mod:`viewer.scene`).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from typing import Protocol

import numpy as np
import viser

from .data import Geometry
from .camera import Cameras
from mmet_mb.orbit import conic_points as osculating_orbit_points, period_of_state as period_from_state
from .plots import PlotPanels
from .readout import readout_markdown, release_lines
from .controls import PLOT_SPANS, VIEW_BODY, Controls
from .deformation import chain_layout
from .scene import SCENE_UNIT_M, MmetScene, ViewSettings
from .tension import TensionColours
from .timeline import Pose

log = logging.getLogger(__name__)


# Refresh rates (Hz) of what need not change every frame.
READOUT_HZ = 10.0
SLIDER_HZ = 10.0
PLOTS_HZ = 4.0
ORBIT_HZ = 2.0
TRAIL_HZ = 10.0
TRAIL_ORBITS = 0.3  # length of the CoM trail
TRAIL_POINTS = 200


class Source(Protocol):
    """What the player reads: :class:`viewer.timeline.Timeline` or :class:`viewer.ring.LiveTimeline`."""

    geometry: Geometry
    version: int

    def t_range(self) -> tuple[float, float] | None: ...
    def names(self) -> list[str]: ...
    def pose_at(self, t: float) -> Pose: ...
    def value_at(self, name: str, t: float) -> float | None: ...
    def values_at(self, names: list, t: float) -> np.ndarray: ...
    def com_state(self, t: float) -> tuple[np.ndarray, np.ndarray]: ...
    def series_window(self, names: list[str], t0: float, t1: float, max_points: int): ...
    def com_path(self, t0: float, t1: float, max_points: int) -> np.ndarray: ...


def default_view_settings(source: Source) -> ViewSettings:
    """Exaggeration that keeps the tether system clear of the Earth at the lowest point of the
    run (at the default perigee, 519 km altitude for a 50 km half-span: x8), and a body size
    that makes the largest body about 8 % of the tether span."""
    settings = ViewSettings()
    rng = source.t_range()
    if rng is None:
        return settings
    pose = source.pose_at(rng[0])
    half_span = float(np.max(np.linalg.norm(pose.body_offset_m, axis=1)))
    if half_span <= 0:
        return settings
    r, v = source.com_state(rng[0])
    pts, _ = osculating_orbit_points(r, v, source.geometry.mu, 128)
    altitude = float(np.min(np.linalg.norm(pts, axis=1))) - source.geometry.earth_radius_m
    settings.exaggeration = float(np.clip(np.floor(0.8 * altitude / half_span), 1.0, 200.0))
    g = source.geometry
    largest = float(np.max(np.concatenate([2 * g.body_radius_m, g.body_length_m, [0.0]])))
    if largest > 0:
        size = 0.08 * 2 * half_span / largest
        settings.body_size = float(np.clip(float(f"{size:.2g}"), 1.0, 10000.0))
    return settings


class _Every:
    """True at most ``hz`` times per second (wall clock)."""

    def __init__(self, hz: float):
        self.period = 1.0 / hz
        self.last = -math.inf

    def due(self, now: float, force: bool = False) -> bool:
        if force or now - self.last >= self.period:
            self.last = now
            return True
        return False


class Player(Controls):
    """Scene, GUI and render loop over one :class:`Source` on a running viser server."""

    def __init__(self, server: viser.ViserServer, source: Source, *, fps: float = 30.0, live: bool = False,
                 speed: float | None = None, settings: ViewSettings | None = None, show_plots: bool = True,
                 ghost: Source | None = None, ghost_label: str = "b"):
        self.server = server
        self.source = source
        self.geometry = source.geometry
        self.fps = fps
        self.live = live
        self.settings = settings or default_view_settings(source)
        self.scene = MmetScene(server, self.geometry, self.settings)
        self.ghost, self.ghost_label = ghost, ghost_label   # a second run drawn beside this one
        if ghost is not None:
            self.scene.add_ghost(ghost.geometry)
        self.plots: PlotPanels | None = None
        self.show_plots = show_plots   # False: no plot panel (a recording draws the 3D view only)
        self.tension: TensionColours | None = None
        self.stop_requested = False  # live: the user asked the simulation to stop

        self._state = threading.RLock()
        self._sync = threading.local()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._dirty = True
        self._seen_version = -1
        self._rendered_t: float | None = None
        self._readout_t: float | None = None      # the time the read-out shows
        self._period_s = self.geometry.orbital_period_s
        self._timers = {k: _Every(hz) for k, hz in
                        (("readout", READOUT_HZ), ("slider", SLIDER_HZ), ("plots", PLOTS_HZ),
                         ("orbit", ORBIT_HZ), ("trail", TRAIL_HZ))}
        self.frames_rendered = 0
        self.render_errors = 0

        rng = source.t_range()
        self.t = rng[0] if rng else 0.0
        # Default: one orbit per wall minute, rounded to a number a user would type.
        speed = speed if speed is not None else (self._period_s / 60.0 if self._period_s else 100.0)
        self.speed = float(f"{speed:.4g}")
        self._build_gui(rng)
        self.cameras = Cameras(server, source, lambda: self.t, self._drawn_half_span)
        server.on_client_connect(self._on_client_connect)
        self.cameras.set_initial()
        self._camera_has_data = rng is not None  # live mode: aim the cameras again at the first data

    # ------------------------------------------------------------------ cameras
    def _drawn_half_span(self) -> float:
        """Half-span of the tether system as drawn (exaggerated), scene units."""
        if self.source.t_range() is None:
            return 0.05
        pose = self.source.pose_at(self.t)
        half = float(np.max(np.linalg.norm(pose.body_offset_m, axis=1)))
        return half * (1.0 if self.gui_view.value == VIEW_BODY else float(self.gui_exaggeration.value)) / SCENE_UNIT_M

    def _on_view_change(self) -> None:
        body = self.gui_view.value == VIEW_BODY
        # True scale in the body-centred view; restore the user's exaggeration when leaving it.
        if body:
            self._previous_exaggeration = float(self.gui_exaggeration.value)
            self.gui_exaggeration.value = 1.0
        else:
            self.gui_exaggeration.value = self._previous_exaggeration
        self.cameras.place_all(body)
        self._dirty = True

    def _on_client_connect(self, client: viser.ClientHandle) -> None:
        self.cameras.on_connect(client, self.gui_view.value == VIEW_BODY)
        self._dirty = True

    # ------------------------------------------------------------------ stepping and rendering
    def _read_settings(self) -> None:
        s = self.settings
        s.exaggeration = float(self.gui_exaggeration.value)
        s.body_size = float(self.gui_body_size.value)
        s.body_centred = self.gui_view.value == VIEW_BODY
        s.show_trail = bool(self.gui_trail.value)
        s.show_axes = bool(self.gui_axes.value)
        s.show_marker = bool(self.gui_marker.value)
        s.deformation = float(self.gui_deformation.value)

    def step(self, wall_dt: float) -> bool:
        """Advance playback by ``wall_dt`` seconds of wall time and render; True if a frame was drawn."""
        rng = self.source.t_range()
        if rng is None:
            return False
        t0, t1 = rng
        with self._state:
            playing = bool(self.gui_playing.value)
            if self.live and self.gui_follow_latest.value:
                self.t = t1
            elif playing:
                self.t += float(self.gui_speed.value or 0.0) * wall_dt
                if self.t > t1:
                    if self.gui_loop.value and t1 > t0 and not self.live:
                        self.t = t0 + (self.t - t1) % (t1 - t0)
                    else:
                        self.t = t1
                        if not self.live:
                            self._assign(self.gui_playing, False)
            self.t = min(max(self.t, t0), t1)
            t = self.t
            new_data = self.source.version != self._seen_version
            if not (self._dirty or new_data or t != self._rendered_t):
                # The read-out is rate-limited: once nothing moves (between live chunks, or a live run
                # has ended) it alone catches up with the time drawn when due, not a forced full frame.
                if self._readout_t != t and self._timers["readout"].due(time.perf_counter()):
                    self._update_readout(t, self.source.com_state(t)[0])
                return False
            force = self._dirty
            self._dirty = False
            self._seen_version = self.source.version
        self.render(t, rng, force=force)
        return True

    def render(self, t: float, rng: tuple[float, float] | None = None, *, force: bool = True) -> None:
        """Draw the scene at time t (and whatever periodic panels are due)."""
        rng = rng or self.source.t_range()
        if rng is None:
            return
        now = time.perf_counter()
        self._read_settings()
        if self.source.geometry.release is not None and self.scene.release is None:   # live: the cut came
            self.geometry = self.source.geometry
            self.scene.set_release(self.geometry.release)
        pose = self.source.pose_at(t)
        if not self._camera_has_data:
            self._camera_has_data = True
            self.cameras.set_initial()
            self.cameras.place_all(self.settings.body_centred)
        if self._period_s is None:
            self._period_s = period_from_state(pose.com_m, pose.com_velocity_m_s, self.geometry.mu)
        if self.scene.layout is None and pose.tether_offset_m is not None:
            self._set_up_tether(rng)
        colours = None
        if self.tension is not None and self.gui_tension.value and pose.tether_offset_m is not None:
            colours = self.tension.colours(self.tension.tensions_at(pose.tether_offset_m, self.source, t))
        if self.gui_tension_bar.visible != (colours is not None):   # a GUI message only on change
            self.gui_tension_bar.visible = colours is not None
        with self.server.atomic():
            self.scene.show(pose, self.settings, colours)
            ghost_pose = self._ghost_pose(t)
            self.scene.show_ghost(ghost_pose, self.settings)
            orbit_due = self._timers["orbit"].due(now, force)
            if ghost_pose is not None and orbit_due:
                self.scene.set_ghost_orbit(*osculating_orbit_points(ghost_pose.com_m, ghost_pose.com_velocity_m_s,
                                                                    self.ghost.geometry.mu))
            if orbit_due and not self.scene.released(t):
                pts, closed = osculating_orbit_points(pose.com_m, pose.com_velocity_m_s, self.geometry.mu)
                self.scene.set_orbit(pts, closed)
            if self._timers["trail"].due(now, force):
                if self.settings.show_trail:
                    span = TRAIL_ORBITS * (self._period_s or 2000.0)
                    self.scene.set_trail(self.source.com_path(max(rng[0], t - span), t, TRAIL_POINTS))
                else:
                    self.scene.set_trail(None)
            if self.gui_follow.value:
                self.cameras.follow(pose, self.settings.body_centred)
        # New live data does not bypass the rate limits: chunks can arrive every few ms.
        if self._timers["slider"].due(now, force):
            self._sync_slider(t, rng)
        if self._timers["readout"].due(now, force):
            self._update_readout(t, pose.com_m)
        if self.show_plots and self._timers["plots"].due(now, force or self.plots is None):
            self._update_plots(t, rng)
        self._rendered_t = t
        self.frames_rendered += 1

    def _update_readout(self, t: float, com_m: np.ndarray) -> None:
        values = {n: self.source.value_at(n, t) for n in ("R", "psi_dot", "L1", "tension_max")}
        if values["R"] is None:
            values["R"] = float(np.linalg.norm(com_m))
        extra = release_lines(self.geometry.release, t, self._period_s) if self.geometry.release else ()
        self.gui_readout.content = readout_markdown(t, self._period_s, values, extra)
        self._readout_t = t

    def _ghost_pose(self, t: float) -> Pose | None:
        """The second run's pose at t, or None outside its time range."""
        if self.ghost is None:
            return None
        rng = self.ghost.t_range()
        return self.ghost.pose_at(t) if rng is not None and rng[0] <= t <= rng[1] else None

    def _set_up_tether(self, rng: tuple[float, float]) -> None:
        """The chain layout (from the first pose) and the tension colours, once the run has a tether."""
        first = self.source.pose_at(rng[0])
        self.scene.layout = chain_layout(self.geometry, first.body_offset_m, first.tether_offset_m)
        peak = None
        if "tension_max" in self.source.names():
            values = self.source.series_window(["tension_max"], *rng, 4000)[1][0]
            peak = float(np.nanmax(values)) if np.isfinite(values).any() else None
        self.tension = TensionColours.from_run(self.geometry, self.geometry.parameters_toml, self.source.names(), peak)
        if self.tension is not None:
            self.gui_tension_bar.content = self.tension.colour_bar_html()

    def _sync_slider(self, t: float, rng: tuple[float, float]) -> None:
        t0, t1 = rng
        if self.live and (self.gui_time.min != t0 or self.gui_time.max != t1):
            self.gui_time.min = t0
            self.gui_time.max = max(t1, t0 + 1e-9)
            self.gui_time.step = self._slider_step(t0, t1)
        self._assign(self.gui_time, float(min(max(t, t0), t1)))

    def _update_plots(self, t: float, rng: tuple[float, float]) -> None:
        if self.plots is None:
            names = self.source.names()
            if not names:
                return
            # Live mode: built when the first chunk shows which series the run has.
            self.plots = PlotPanels(self.server.gui, self.source, *rng, ghost=self.ghost, ghost_label=self.ghost_label)
        span_orbits = PLOT_SPANS.get(self.gui_plot_span.value)
        t0, t1 = rng
        if span_orbits is not None and self._period_s:
            half = span_orbits * self._period_s
            t0, t1 = max(t0, t - half), min(t1, t + half)
        self.plots.update(self.source, t, t0, t1)

    # ------------------------------------------------------------------ loop
    def start(self) -> None:
        """Render on a daemon thread at ``fps`` until :meth:`stop`."""
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="mmet-viewer-render", daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None

    def _run(self) -> None:
        period = 1.0 / self.fps
        last = time.perf_counter()
        next_tick = last
        while not self._stop.is_set():
            now = time.perf_counter()
            try:
                self.step(now - last)
            except Exception:  # a bad frame must not kill the viewer (nor, in live mode, the run)
                self.render_errors += 1
                if self.render_errors <= 3:
                    log.exception("viewer: rendering a frame failed")
            last = now
            next_tick += period
            delay = next_tick - time.perf_counter()
            if delay < 0:
                next_tick = time.perf_counter()  # behind: drop frames rather than burst
                delay = 0.0
            self._stop.wait(delay)
