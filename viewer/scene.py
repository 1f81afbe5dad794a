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
Scrubbing back before the cut restores the tether, the exaggeration and the CoM orbit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from .data import Geometry
from .deformation import ChainLayout, exaggerate_deformation
from .earth import earth_rotation_wxyz, textured_earth
from .timeline import Pose

SCENE_UNIT_M = 1.0e6

EARTH_BLUE = (40, 90, 200)
ORBIT_YELLOW = (255, 200, 0)
TRAIL_CYAN = (0, 210, 255)
MOTOR_RED = (225, 60, 45)
PAYLOAD_GREEN = (70, 210, 90)
MASS_POINT_BLUE = (150, 200, 255)   # apart from the tether's colours, so the points stand out
TETHER_WHITE = (240, 240, 240)
# New orbits after a release (named in the read-out, so a user can tell them apart).
RELEASE_ORBIT_COLOURS = {"payload1": (255, 150, 40), "payload2": (225, 80, 225), "facility": (190, 190, 190)}
RELEASE_ORBIT_COLOUR_NAMES = {"payload1": "orange", "payload2": "magenta", "facility": "grey"}
RELEASE_FADE_ORBITS = 0.03   # exaggeration k → ×1 over this many orbital periods after the cut (~4 min)

MARKER_TEXT = "MMET ▼"

# Display radii of bodies the model treats as points (m, before the body-size factor).
POINT_RADIUS_MASS_POINT_M = 0.5
POINT_RADIUS_BODY_M = 1.5


@dataclass
class ViewSettings:
    exaggeration: float = 8.0    # tether-system scale about its CoM
    body_size: float = 2000.0    # extra factor on body meshes only (they are metres on a 100 km tether)
    body_centred: bool = False
    show_trail: bool = True
    show_axes: bool = False
    show_marker: bool = True
    deformation: float = 1.0     # elastic deformation about the rigid line (viewer.deformation)


def cylinder_mesh(radius: float, length: float, axis: np.ndarray, segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Closed cylinder centred at the origin along ``axis``; caps have their own vertices so
    the browser's computed normals give flat ends and a smooth side."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = radius * (np.outer(np.cos(ang), e1) + np.outer(np.sin(ang), e2))
    top, bottom = 0.5 * length * axis, -0.5 * length * axis
    k = np.arange(segments)
    k1 = (k + 1) % segments
    # side: rings 0 (bottom) and 1 (top); caps: rings 2 (bottom) and 3 (top) plus two centres
    vertices = np.vstack([ring + bottom, ring + top, ring + bottom, ring + top, bottom, top])
    c_bottom, c_top = 4 * segments, 4 * segments + 1
    side = np.vstack([np.column_stack([k, k1, segments + k1]), np.column_stack([k, segments + k1, segments + k])])
    cap_b = np.column_stack([np.full(segments, c_bottom), 2 * segments + k1, 2 * segments + k])
    cap_t = np.column_stack([np.full(segments, c_top), 3 * segments + k, 3 * segments + k1])
    return vertices.astype(np.float32), np.vstack([side, cap_b, cap_t]).astype(np.uint32)


def sphere_mesh(radius: float, n_lat: int = 8, n_lon: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Small UV sphere for the batched mass points."""
    lat = np.linspace(0.0, np.pi, n_lat + 1)
    lon = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    v = radius * np.stack([np.sin(la) * np.cos(lo), np.sin(la) * np.sin(lo), np.cos(la)], -1).reshape(-1, 3)
    faces = []
    for i in range(n_lat):
        for j in range(n_lon):
            a, b = i * n_lon + j, i * n_lon + (j + 1) % n_lon
            c, d = a + n_lon, b + n_lon
            faces += [(a, c, b), (b, c, d)]
    return v.astype(np.float32), np.array(faces, dtype=np.uint32)


def release_exaggeration(k: float, t: float, release_time_s: float | None, fade_s: float) -> float:
    """Offset factor at time t: k up to the cut, then a smoothstep from k down to 1 over ``fade_s``."""
    if release_time_s is None or t <= release_time_s:
        return k
    s = min(1.0, (t - release_time_s) / fade_s) if fade_s > 0 else 1.0
    return 1.0 + (k - 1.0) * (1.0 - s * s * (3.0 - 2.0 * s))


def tether_segment_pairs(subspan: np.ndarray) -> np.ndarray:
    """(S, 2) point indices of consecutive tether points on the same sub-span."""
    k = np.arange(len(subspan) - 1)
    return np.column_stack([k, k + 1])[subspan[:-1] == subspan[1:]]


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
        self.mmet = scene.add_frame("/world/mmet", show_axes=False)
        # A map pin: screen-sized, drawn over everything, so the system is found at any zoom.
        self.marker = scene.add_label("/world/mmet/marker", MARKER_TEXT, font_size_mode="screen",
                                      font_screen_scale=1.0, depth_test=False, anchor="bottom-center")

        self.body_handles: dict[int, viser.SceneNodeHandle] = {}
        self.mass_point_index = [i for i, n in enumerate(geometry.body_names)
                                 if geometry.body_shape[i] != "cylinder" and n.startswith("m") and n[1:].isdigit()]
        for i, name in enumerate(geometry.body_names):
            if i in self.mass_point_index:
                continue
            if geometry.body_shape[i] == "cylinder":
                verts, faces = cylinder_mesh(geometry.body_radius_m[i] / SCENE_UNIT_M,
                                             geometry.body_length_m[i] / SCENE_UNIT_M, geometry.body_axis[i])
            else:
                verts, faces = sphere_mesh(POINT_RADIUS_BODY_M / SCENE_UNIT_M)
            colour = PAYLOAD_GREEN if name.startswith("payload") else MOTOR_RED
            self.body_handles[i] = scene.add_mesh_simple(f"/world/mmet/{name}", verts, faces, color=colour,
                                                         cast_shadow=False, receive_shadow=False)
        self.mass_points = None
        if self.mass_point_index:
            verts, faces = sphere_mesh(POINT_RADIUS_MASS_POINT_M / SCENE_UNIT_M)
            n = len(self.mass_point_index)
            self.mass_points = scene.add_batched_meshes_simple(
                "/world/mmet/mass_points", verts, faces, batched_wxyzs=np.tile([1.0, 0, 0, 0], (n, 1)),
                batched_positions=np.zeros((n, 3)), batched_colors=MASS_POINT_BLUE,
                cast_shadow=False, receive_shadow=False)
        self.tether = None
        self.tether_pairs = None
        if geometry.tether_subspan is not None and len(geometry.tether_subspan) >= 2:
            self.tether_pairs = tether_segment_pairs(geometry.tether_subspan)
            self.tether = scene.add_line_segments(
                "/world/mmet/tether", points=np.zeros((len(self.tether_pairs), 2, 3), np.float32),
                colors=TETHER_WHITE, thickness=2.0, thickness_units="screen")
            self._white = np.tile(np.array(TETHER_WHITE, np.uint8), (len(self.tether_pairs), 2, 1))
            self._plain = True
        self.release = geometry.release
        self.release_orbits: dict[str, viser.SceneNodeHandle] = {}
        self.release_fade_s = RELEASE_FADE_ORBITS * (geometry.orbital_period_s or 8000.0)
        if self.release is not None:
            self.release_frame = scene.add_frame("/world/release", show_axes=False)
            for orbit in self.release.orbits:
                self.release_orbits[orbit.body] = scene.add_spline_catmull_rom(
                    f"/world/release/orbit_{orbit.body}", points=orbit.points_m / SCENE_UNIT_M, closed=orbit.closed,
                    color=RELEASE_ORBIT_COLOURS.get(orbit.body, (190, 190, 190)), thickness=2.0,
                    thickness_units="screen", segments=1024, visible=False)
        self._body_scale: float | None = None
        self.layout: ChainLayout | None = None   # set by the player from the run's first pose

    def released(self, t: float) -> bool:
        """True once t is past the cut of a release run (at the cut itself the tether still holds)."""
        return self.release is not None and t > self.release.time_s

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
        self.world.position = -com if settings.body_centred else np.zeros(3)
        self.earth.wxyz = earth_rotation_wxyz(pose.t)
        self.axes.visible = settings.show_axes and not settings.body_centred
        self.marker.visible = settings.show_marker
        self.mmet.position = com
        body_offset, tether_offset = exaggerate_deformation(
            self.layout, pose.body_offset_m, None if released else pose.tether_offset_m, settings.deformation)
        offsets = body_offset * (k / SCENE_UNIT_M)
        body_scale = settings.exaggeration * settings.body_size   # glyph size: not faded after a cut
        for i, handle in self.body_handles.items():
            handle.position = offsets[i]
            handle.wxyz = pose.body_wxyz[i]
            if body_scale != self._body_scale:
                handle.scale = body_scale
        if self.mass_points is not None:
            idx = self.mass_point_index
            self.mass_points.batched_positions = offsets[idx]
            self.mass_points.batched_wxyzs = pose.body_wxyz[idx]
            if body_scale != self._body_scale:
                self.mass_points.batched_scales = np.full(len(idx), body_scale)
        if self.tether is not None:
            # Hidden rather than sent: NaN vertices (the cut tether) would break the browser's bounds.
            has_tether = tether_offset is not None and not released
            if has_tether:
                pts = (tether_offset * (k / SCENE_UNIT_M)).astype(np.float32)
                self.tether.points = pts[self.tether_pairs]
                if tether_colours is not None or not self._plain:   # plain white is sent once
                    self.tether.colors = tether_colours if tether_colours is not None else self._white
                self._plain = tether_colours is None
            self.tether.visible = has_tether
        if self.release is not None:
            self.orbit.visible = not released
            for handle in self.release_orbits.values():
                handle.visible = released
        self._body_scale = body_scale
