"""The nodes of one tether system: body meshes, batched mass points and the tether polyline, under a
float64 frame at the centre of mass (local vertices: see :mod:`viewer.scene`).

The viewer draws one for the run and, with a second file, a translucent "ghost" of the other run
in its own colours (:data:`GHOST_STYLE`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

SCENE_UNIT_M = 1.0e6   # one scene unit is 1000 km (viewer.scene)
# Display radii of bodies the model treats as points (m, before the body-size factor).
POINT_RADIUS_MASS_POINT_M = 0.5
POINT_RADIUS_BODY_M = 1.5


@dataclass(frozen=True)
class Style:
    motor: tuple[int, int, int]
    payload: tuple[int, int, int]
    mass_point: tuple[int, int, int]
    tether: tuple[int, int, int]
    opacity: float | None = None


# mass points apart from the tether's colours, so they stand out on it
SYSTEM_STYLE = Style(motor=(225, 60, 45), payload=(70, 210, 90), mass_point=(150, 200, 255), tether=(240, 240, 240))
GHOST_STYLE = Style(motor=(200, 160, 255), payload=(200, 160, 255), mass_point=(200, 160, 255),
                    tether=(190, 140, 255), opacity=0.5)   # one violet for the whole second run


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


def tether_segment_pairs(subspan: np.ndarray) -> np.ndarray:
    """(S, 2) point indices of consecutive tether points on the same sub-span."""
    k = np.arange(len(subspan) - 1)
    return np.column_stack([k, k + 1])[subspan[:-1] == subspan[1:]]


def drawable_segments(segments: np.ndarray) -> np.ndarray:
    """(S, 2, 3) segments with those that have a NaN end (a broken sub-span) collapsed to a point at the
    origin: NaN vertices would break the browser's bounds."""
    out = segments.copy()
    out[~np.isfinite(segments).all(axis=(1, 2))] = 0.0
    return out


class SystemNodes:
    """The bodies and tether of one run under the frame ``root``; :meth:`place` moves them to a pose."""

    def __init__(self, scene, geometry, root: str, style: Style):
        self.frame = scene.add_frame(root, show_axes=False)
        self.body_handles: dict[int, viser.SceneNodeHandle] = {}
        self.mass_point_index = [i for i, n in enumerate(geometry.body_names)
                                 if geometry.body_shape[i] != "cylinder" and n.startswith("m") and n[1:].isdigit()]
        extra = {} if style.opacity is None else {"opacity": style.opacity}
        for i, name in enumerate(geometry.body_names):
            if i in self.mass_point_index:
                continue
            if geometry.body_shape[i] == "cylinder":
                verts, faces = cylinder_mesh(geometry.body_radius_m[i] / SCENE_UNIT_M,
                                             geometry.body_length_m[i] / SCENE_UNIT_M, geometry.body_axis[i])
            else:
                verts, faces = sphere_mesh(POINT_RADIUS_BODY_M / SCENE_UNIT_M)
            colour = style.payload if name.startswith("payload") else style.motor
            self.body_handles[i] = scene.add_mesh_simple(f"{root}/{name}", verts, faces, color=colour,
                                                         cast_shadow=False, receive_shadow=False, **extra)
        self.mass_points = None
        if self.mass_point_index:
            verts, faces = sphere_mesh(POINT_RADIUS_MASS_POINT_M / SCENE_UNIT_M)
            n = len(self.mass_point_index)
            self.mass_points = scene.add_batched_meshes_simple(
                f"{root}/mass_points", verts, faces, batched_wxyzs=np.tile([1.0, 0, 0, 0], (n, 1)),
                batched_positions=np.zeros((n, 3)), batched_colors=style.mass_point,
                cast_shadow=False, receive_shadow=False, **extra)
        self.tether = None
        self.tether_pairs = None
        if geometry.tether_subspan is not None and len(geometry.tether_subspan) >= 2:
            self.tether_pairs = tether_segment_pairs(geometry.tether_subspan)
            self.tether = scene.add_line_segments(
                f"{root}/tether", points=np.zeros((len(self.tether_pairs), 2, 3), np.float32),
                colors=style.tether, thickness=2.0, thickness_units="screen")
            self._plain_colours = np.tile(np.array(style.tether, np.uint8), (len(self.tether_pairs), 2, 1))
            self._sent_colours = self._plain_colours     # what the browser has
        self._body_scale: float | None = None

    def place(self, pose, body_offset_m: np.ndarray, tether_offset_m: np.ndarray | None, k: float, settings,
              tether_colours: np.ndarray | None) -> None:
        """Frame at the CoM, offsets ×k, glyphs ×(exaggeration · body size); ``tether_offset_m`` None hides
        the tether (a cut one: NaN vertices would break the browser's bounds)."""
        # Absolute positions (not deltas): viser drops pose updates below rtol 1e-5 of the value,
        # and an absolute update catches up on the next frame instead of accumulating the error.
        self.frame.position = pose.com_m / SCENE_UNIT_M
        offsets = body_offset_m * (k / SCENE_UNIT_M)
        body_scale = settings.exaggeration * settings.body_size   # glyph size: not faded after a cut
        for i, handle in self.body_handles.items():
            handle.position = offsets[i]
            handle.wxyz = pose.body_wxyz[i]
            if body_scale != self._body_scale:
                handle.scale = body_scale
        if self.mass_points is not None:
            # Positions only: the mass points are spheres, which look the same in any attitude.
            idx = self.mass_point_index
            self.mass_points.batched_positions = offsets[idx]
            if body_scale != self._body_scale:
                self.mass_points.batched_scales = np.full(len(idx), body_scale)
        if self.tether is not None:
            if tether_offset_m is not None:
                pts = (tether_offset_m * (k / SCENE_UNIT_M)).astype(np.float32)
                self.tether.points = drawable_segments(pts[self.tether_pairs])
                colours = tether_colours if tether_colours is not None else self._plain_colours
                if not np.array_equal(colours, self._sent_colours):   # tension colours change slowly
                    self.tether.colors = colours
                    self._sent_colours = colours
            visible = tether_offset_m is not None
            if visible != self.tether.visible:
                self.tether.visible = visible
        self._body_scale = body_scale
