"""The 3D scene: Earth, osculating orbit, CoM trail, ECI axes and the MMET bodies and tether.

Units and frames: one scene unit is 1000 km. Vertex buffers are float32 in the browser (a 1 m
feature 6.9e6 m from the origin snaps to a 0.5 m grid) while node poses stay float64, so
everything small (bodies, tether) is drawn in local coordinates under ``/world/mmet``, a float64 frame placed at the centre of mass.
``/world`` itself is the floating origin: at (0, 0, 0) in the Earth-centred view and at
−r_com in the body-centred view, where the tether system is seen at true scale.

A frame's ``scale`` does not scale its children in viser, so the tether exaggeration k is
applied per child: offsets from the CoM times k, body meshes scaled by k · body_size.

Release runs (``Geometry.release``): the new osculating orbits of the payloads and the facility
are splines under ``/world/release`` (``orbit_payload1``, ``orbit_payload2``, ``orbit_facility``;
absolute vertices in scene units, like ``/world/orbit``), shown only once the time is past the
cut; the tether is hidden after it (its points are NaN) and the CoM's osculating orbit too (the
CoM is no body any more; the facility's orbit replaces it). The bodies keep their poses under
``/world/mmet`` (the CoM of all flying bodies, which continues on the old orbit). Exaggerating
offsets that grow to thousands of km would put the bodies far off their own orbit lines, so the
offset factor fades smoothly from k to ×1 over ``RELEASE_FADE_ORBITS`` orbital periods after
the cut (:func:`release_exaggeration`), and the bodies ride on their orbits at true scale from
then on. Body meshes keep their glyph size k · body_size (they are symbols, not to scale).
Scrubbing back before the cut restores the tether, the exaggeration and the CoM orbit. A tether break
(``Release.one_subspan``, mmet_mb.release.breaks) is shown the same way, except that the tether stays:
only the broken sub-span's points are NaN, and those segments are not drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from .data import Geometry
from .deformation import ChainLayout, exaggerate_deformation
from .earth import earth_rotation_wxyz, textured_earth
from .system_nodes import GHOST_STYLE, SCENE_UNIT_M, SYSTEM_STYLE, SystemNodes
from .timeline import Pose


EARTH_BLUE = (40, 90, 200)
ORBIT_YELLOW = (255, 200, 0)
TRAIL_CYAN = (0, 210, 255)
# New orbits after a release (named in the read-out, so a user can tell them apart).
RELEASE_ORBIT_COLOURS = {"payload1": (255, 150, 40), "payload2": (225, 80, 225), "facility": (190, 190, 190)}
RELEASE_ORBIT_COLOUR_NAMES = {"payload1": "orange", "payload2": "magenta", "facility": "grey"}
RELEASE_FADE_ORBITS = 0.03   # exaggeration k → ×1 over this many orbital periods after the cut (~4 min)

MARKER_TEXT = "MMET ▼"



@dataclass
class ViewSettings:
    exaggeration: float = 8.0    # tether-system scale about its CoM
    body_size: float = 2000.0    # extra factor on body meshes only (they are metres on a 100 km tether)
    body_centred: bool = False
    show_trail: bool = True
    show_axes: bool = False
    show_marker: bool = True
    deformation: float = 1.0     # elastic deformation about the rigid line (viewer.deformation)


def release_exaggeration(k: float, t: float, release_time_s: float | None, fade_s: float) -> float:
    """Offset factor at time t: k up to the cut, then a smoothstep from k down to 1 over ``fade_s``."""
    if release_time_s is None or t <= release_time_s:
        return k
    s = min(1.0, (t - release_time_s) / fade_s) if fade_s > 0 else 1.0
    return 1.0 + (k - 1.0) * (1.0 - s * s * (3.0 - 2.0 * s))


class MmetScene:
    """Owns the scene nodes; :meth:`show` moves them to one :class:`Pose` in one atomic update."""

    def __init__(self, server: viser.ViserServer, geometry: Geometry, settings: ViewSettings):
        self.server = server
        self.geometry = geometry
        scene = server.scene
        scene.set_up_direction("+z")
        # No HDRI: on software WebGL it costs ~5 s of page load; a sun and some ambient light
        # shade the Earth well enough.
        scene.configure_environment_map(None)
        scene.configure_default_lights(False)
        scene.add_light_ambient("/lights/ambient", intensity=0.35)
        scene.add_light_directional("/lights/sun", intensity=2.5, position=(10.0, -6.0, 5.0))
        scene.set_background_image(np.zeros((4, 4, 3), dtype=np.uint8))

        self.world = scene.add_frame("/world", show_axes=False)
        self._world_position = (0.0, 0.0, 0.0)
        r_earth = geometry.earth_radius_m / SCENE_UNIT_M
        self.earth_radius = r_earth
        mesh = textured_earth(r_earth)
        if mesh is not None:
            self.earth = scene.add_mesh_trimesh("/world/earth", mesh, cast_shadow=False, receive_shadow=False)
        else:
            self.earth = scene.add_icosphere("/world/earth", radius=r_earth, color=EARTH_BLUE, subdivisions=6,
                                             cast_shadow=False, receive_shadow=False)
        # ECI axes as thin screen-space lines (a cylinder glyph would be tens of km thick, and the
        # X axis runs through perigee, where the system starts); hidden in the body-centred view.
        axis_points = np.array([[[0, 0, 0], [1, 0, 0]], [[0, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 1]]],
                               np.float32) * 1.6 * r_earth
        axis_colours = np.array([[[230, 40, 40]] * 2, [[40, 200, 60]] * 2, [[60, 110, 255]] * 2], np.uint8)
        self.axes = scene.add_line_segments("/world/eci_axes", points=axis_points, colors=axis_colours,
                                            thickness=2.0, thickness_units="screen")
        self.orbit = scene.add_spline_catmull_rom("/world/orbit", points=np.zeros((4, 3)), closed=True,
                                                  color=ORBIT_YELLOW, thickness=2.0, thickness_units="screen",
                                                  segments=1024)  # default is 20 segments for the whole curve
        self.trail = scene.add_line_segments("/world/trail", points=np.zeros((1, 2, 3), np.float32),
                                             colors=TRAIL_CYAN, thickness=3.0, thickness_units="screen")

        self.system = SystemNodes(scene, geometry, "/world/mmet", SYSTEM_STYLE)
        # A map pin: screen-sized, drawn over everything, so the system is found at any zoom.
        self.marker = scene.add_label("/world/mmet/marker", MARKER_TEXT, font_size_mode="screen",
                                      font_screen_scale=1.0, depth_test=False, anchor="bottom-center")
        self.ghost: SystemNodes | None = None
        self.ghost_orbit = None
        self.release = None
        self.release_orbits: dict[str, viser.SceneNodeHandle] = {}
        self.release_fade_s = RELEASE_FADE_ORBITS * (geometry.orbital_period_s or 8000.0)
        if geometry.release is not None:
            self.set_release(geometry.release)
        self.layout: ChainLayout | None = None   # set by the player from the run's first pose

    def set_release(self, release) -> None:
        """The new orbits' nodes (hidden until the time is past the cut); live mode calls it at the cut."""
        self.release = release
        scene = self.server.scene
        self.release_frame = scene.add_frame("/world/release", show_axes=False)
        for orbit in release.orbits:
            self.release_orbits[orbit.body] = scene.add_spline_catmull_rom(
                f"/world/release/orbit_{orbit.body}", points=orbit.points_m / SCENE_UNIT_M, closed=orbit.closed,
                color=RELEASE_ORBIT_COLOURS.get(orbit.body, (190, 190, 190)), thickness=2.0,
                thickness_units="screen", segments=1024, visible=False)

    def released(self, t: float) -> bool:
        """True once t is past the cut of a release run (at the cut itself the tether still holds)."""
        return self.release is not None and t > self.release.time_s

    def add_ghost(self, geometry: Geometry) -> None:
        """Nodes for a second run drawn beside this one (``mmet-mb view a.nc b.nc``)."""
        self.ghost = SystemNodes(self.server.scene, geometry, "/world/ghost", GHOST_STYLE)
        self.ghost_orbit = self.server.scene.add_spline_catmull_rom(
            "/world/ghost_orbit", points=np.zeros((4, 3)), closed=True, color=GHOST_STYLE.tether,
            thickness=1.5, thickness_units="screen", segments=1024)

    def show_ghost(self, pose: Pose | None, settings: ViewSettings) -> None:
        """Place the second run's nodes (hidden when it has no pose at this time)."""
        if self.ghost is None:
            return
        self.ghost.frame.visible = pose is not None
        if pose is not None:
            self.ghost.place(pose, pose.body_offset_m, pose.tether_offset_m, settings.exaggeration, settings, None)

    def set_ghost_orbit(self, points_m: np.ndarray, closed: bool) -> None:
        self.ghost_orbit.points = points_m / SCENE_UNIT_M
        self.ghost_orbit.closed = closed

    def set_orbit(self, points_m: np.ndarray, closed: bool) -> None:
        self.orbit.points = points_m / SCENE_UNIT_M
        self.orbit.closed = closed

    def set_trail(self, path_m: np.ndarray | None) -> None:
        if path_m is None or len(path_m) < 2:
            self.trail.visible = False
            return
        p = (path_m / SCENE_UNIT_M).astype(np.float32)
        self.trail.points = np.stack([p[:-1], p[1:]], axis=1)
        self.trail.visible = True

    def show(self, pose: Pose, settings: ViewSettings, tether_colours: np.ndarray | None = None) -> None:
        """Place every node for ``pose`` (``tether_colours``: (S, 2, 3) per-segment colours, or None for
        plain white). Call inside ``server.atomic()`` for a tear-free frame."""
        released = self.released(pose.t)
        k = release_exaggeration(settings.exaggeration, pose.t, self.release.time_s if self.release else None,
                                 self.release_fade_s)
        com = pose.com_m / SCENE_UNIT_M
        # Absolute positions (not deltas): viser drops pose updates below rtol 1e-5 of the value,
        # and an absolute update catches up on the next frame instead of accumulating the error.
        world = tuple(-com) if settings.body_centred else (0.0, 0.0, 0.0)
        if world != self._world_position:     # the Earth-centred view keeps it at 0: no message per frame
            self.world.position = world
            self._world_position = world
        self.earth.wxyz = earth_rotation_wxyz(pose.t)
        self.axes.visible = settings.show_axes and not settings.body_centred
        self.marker.visible = settings.show_marker
        body_offset, tether_offset = exaggerate_deformation(
            self.layout, pose.body_offset_m, None if released and not self.release.one_subspan else pose.tether_offset_m,
            settings.deformation)
        self.system.place(pose, body_offset, tether_offset, k, settings, tether_colours)
        if self.release is not None:
            self.orbit.visible = not released
            for handle in self.release_orbits.values():
                handle.visible = released
