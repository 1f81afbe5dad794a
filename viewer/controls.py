"""The playback controls: the GUI folders of the viewer and what their callbacks change.

Callbacks only change state (they run on viser's thread pool) and mark the player dirty; the
player's render loop draws. Assigning ``handle.value`` from Python runs that handle's callbacks
synchronously, so the loop's own slider updates go through :meth:`Controls._assign`, which
marks them with a thread-local flag.
"""

from __future__ import annotations

import math

import viser

from .camera import OVERVIEW, SYSTEM

VIEW_EARTH = "Earth-centred"
VIEW_BODY = "Body-centred"
PLOT_SPANS = {"Whole run": None, "±1 orbit": 1.0, "±0.1 orbit": 0.1}


class Controls:
    """The GUI part of :class:`viewer.playback.Player` (a mixin: it uses the player's state)."""

    def _build_gui(self, rng: tuple[float, float] | None) -> None:
        gui = self.server.gui
        gui.set_panel_label(f"MMET · {self.geometry.model}" if self.geometry.model else "MMET")
        t0, t1 = rng if rng else (0.0, 1.0)
        with gui.add_folder("Playback"):
            self.gui_playing = gui.add_checkbox("Playing", initial_value=False)
            self.gui_play_button = gui.add_button("Play / pause")
            self.gui_time = gui.add_slider("Time [s]", min=t0, max=max(t1, t0 + 1e-9), step=self._slider_step(t0, t1),
                                           initial_value=t0)
            self.gui_speed = gui.add_number("Speed [sim s / s]", initial_value=self.speed, min=0.0,
                                            step=0.01)  # the step sets the typed precision too
            self.gui_loop = gui.add_checkbox("Loop", initial_value=not self.live)
            self.gui_follow = gui.add_checkbox("Camera follow", initial_value=True)
            if self.live:
                self.gui_follow_latest = gui.add_checkbox("Follow latest", initial_value=True)
                self.gui_stop_sim = gui.add_button("Stop simulation")
                self.gui_stop_sim.on_click(lambda _: self.request_stop())
        with gui.add_folder("View"):
            self.gui_view = gui.add_dropdown("View", (VIEW_EARTH, VIEW_BODY), initial_value=VIEW_EARTH)
            self.gui_fly_system = gui.add_button("Fly to system", icon=viser.Icon.FOCUS_2)
            self.gui_fly_overview = gui.add_button("Back to overview", icon=viser.Icon.WORLD)
            self.gui_exaggeration = gui.add_slider("Tether scale ×", min=1.0, max=200.0, step=1.0,
                                                   initial_value=self.settings.exaggeration)
            self.gui_body_size = gui.add_slider("Body size ×", min=1.0, max=10000.0, step=1.0,
                                                initial_value=self.settings.body_size)
            self.gui_deformation = gui.add_slider("Deformation ×", min=1.0, max=10000.0, step=1.0,
                                                  initial_value=self.settings.deformation,
                                                  marks=((1.0, "1"), (1000.0, "1000"), (10000.0, "10⁴")))
            self.gui_tension = gui.add_checkbox("Colour by tension", initial_value=True)
            self.gui_tension_bar = gui.add_html("", visible=False)
            self.gui_trail = gui.add_checkbox("CoM trail", initial_value=self.settings.show_trail)
            # Off by default: the X axis runs through perigee, i.e. through the system at t = 0.
            self.gui_axes = gui.add_checkbox("ECI axes", initial_value=self.settings.show_axes)
            self.gui_marker = gui.add_checkbox("System marker", initial_value=self.settings.show_marker)
            self.gui_plot_span = gui.add_dropdown("Plot span", tuple(PLOT_SPANS), initial_value="Whole run")
        with gui.add_folder("Read-out"):
            self.gui_readout = gui.add_markdown("**t** = –")

        self.gui_playing.on_update(lambda _: self._set_dirty())
        self.gui_play_button.on_click(lambda _: self.toggle_playing())
        self.gui_time.on_update(self._on_time_slider)
        self.gui_view.on_update(lambda _: self._on_view_change())
        self.gui_fly_system.on_click(lambda _: self.fly_to(SYSTEM))
        self.gui_fly_overview.on_click(lambda _: self.fly_to(OVERVIEW))
        for handle in (self.gui_speed, self.gui_loop, self.gui_follow, self.gui_exaggeration, self.gui_body_size,
                       self.gui_trail, self.gui_axes, self.gui_marker, self.gui_plot_span, self.gui_deformation,
                       self.gui_tension):
            handle.on_update(lambda _: self._set_dirty())
        self._previous_exaggeration = self.settings.exaggeration

    @staticmethod
    def _slider_step(t0: float, t1: float) -> float:
        span = max(t1 - t0, 1e-6)
        return float(10.0 ** math.floor(math.log10(span / 2000.0)))

    def _assign(self, handle, value) -> None:
        """Set a GUI value from Python without it counting as a user action."""
        self._sync.active = True
        try:
            handle.value = value
        finally:
            self._sync.active = False

    def _set_dirty(self) -> None:
        self._dirty = True

    def _on_time_slider(self, _event) -> None:
        if getattr(self._sync, "active", False):
            return
        with self._state:
            self.t = float(self.gui_time.value)
            if self.live:
                self._assign(self.gui_follow_latest, False)  # scrubbing back means: stop chasing the head
            self._dirty = True

    def toggle_playing(self) -> None:
        self.gui_playing.value = not self.gui_playing.value

    def request_stop(self) -> None:
        """Live mode: ask the running simulation to stop (the next ``push`` returns False)."""
        self.stop_requested = True

    def fly_to(self, mode: str) -> None:
        """The "Fly to system" / "Back to overview" buttons (in the body-centred view they return
        to the Earth-centred one first)."""
        with self._state:
            if self.gui_view.value == VIEW_BODY:
                self.cameras.mode = mode
                self.gui_view.value = VIEW_EARTH   # its callback places the cameras
            else:
                self.cameras.fly_to(mode, False)
            self._dirty = True

