"""Camera placement and follow for every connected browser (scene units, see viewer.scene).

Two places a camera goes in the Earth-centred view:

* **overview** (at load and on "Back to overview"): the whole osculating orbit and the Earth,
  seen from 35° off the orbit normal with the major axis across the canvas, at the distance that
  fits every orbit point and the Earth's limb into the canvas with a margin (:func:`fit_view`);
* **system** ("Fly to system"): close to the centre of mass, from above and outside the orbit,
  at a few (exaggerated) tether spans; camera follow keeps it on the system while playing.

The body-centred view looks at the origin of the floating frame from a few tether spans away.

Two viser 1.1.1 facts shape this module: a client camera's ``position`` setter moves its
``look_at`` along (so set position first, then look_at), and a client keeps reporting its old
camera for a moment after being moved (a new one first reports a default camera), so follow
waits a settling time after every placement instead of copying a stale offset back.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np
import viser

from mmet_mb.orbit import conic_points

from .scene import SCENE_UNIT_M
from .timeline import Pose

FOLLOW_SETTLE_S = 1.0
NEAR = 1e-5    # 10 m: the true-scale view still shows metre-sized bodies
FAR = 500.0    # 500 000 km: the whole orbit from far out
FOV_RAD = math.radians(50.0)   # vertical field of view
DEFAULT_ASPECT = 0.85          # canvas width / height before a browser reports its own (panels docked)
OVERVIEW_TILT_RAD = math.radians(35.0)  # from the orbit normal: flat enough to read the ellipse
FIT_MARGIN = 0.85              # the framed points use at most 85 % of the half-width and half-height
UP = np.array([0.0, 0.0, 1.0])
OVERVIEW, SYSTEM = "overview", "system"


def fit_view(points: np.ndarray, direction: np.ndarray, aspect: float, fov: float = FOV_RAD,
             margin: float = FIT_MARGIN) -> tuple[np.ndarray, np.ndarray]:
    """(position, look_at) of a pinhole camera looking along −``direction`` that shows every point.

    The target is centred on the points' extent across the view; the distance is the smallest at
    which each point lies within ``margin`` of the half-angles (vertical ``fov``, horizontal from
    ``aspect``): for a point at lateral offsets (x, y) and depth z towards the camera,
    d ≥ z + |x| / tan(h/2) and d ≥ z + |y| / tan(v/2).
    """
    direction = direction / np.linalg.norm(direction)
    forward = -direction
    right = np.cross(forward, UP)
    if np.linalg.norm(right) < 1e-9:   # looking straight along the up axis
        right = np.cross(forward, np.array([0.0, 1.0, 0.0]))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    x, y = points @ right, points @ up
    centre = points.mean(axis=0)
    centre = centre + right * (0.5 * (x.max() + x.min()) - centre @ right) + up * (0.5 * (y.max() + y.min()) - centre @ up)
    rel = points - centre
    x, y, z = rel @ right, rel @ up, rel @ direction
    tan_v = math.tan(fov / 2.0) * margin
    tan_h = math.tan(fov / 2.0) * aspect * margin
    distance = float(np.max(np.maximum(z + np.abs(x) / tan_h, z + np.abs(y) / tan_v)))
    return centre + direction * distance, centre


def earth_outline(radius: float, n: int = 24) -> np.ndarray:
    """Points on a sphere of ``radius`` about the origin (latitude-longitude grid): what the Earth
    must keep inside the frame."""
    lat = np.linspace(-np.pi / 2, np.pi / 2, n // 2 + 1)
    lon = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    return radius * np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], -1).reshape(-1, 3)


class Cameras:
    """Overview, system and body-centred placement and CoM follow over a Timeline-like ``source``.

    ``half_span_scene`` returns the drawn (exaggerated) half-span of the tether system in scene
    units, which sets the distance of the system view.
    """

    def __init__(self, server: viser.ViserServer, source, current_time: Callable[[], float],
                 half_span_scene: Callable[[], float]):
        self.server = server
        self.source = source
        self.current_time = current_time
        self.half_span_scene = half_span_scene
        self.mode = OVERVIEW
        self.body_centred = False
        self._hold_until: dict[int, float] = {}
        self._placed_aspect: dict[int, float] = {}

    def overview_targets(self, aspect: float) -> tuple[np.ndarray, np.ndarray]:
        r, v = self.source.com_state(self.current_time())
        points, _ = conic_points(r, v, self.source.geometry.mu, 256)
        points = np.asarray(points, float) / SCENE_UNIT_M
        if not np.all(np.isfinite(points)) or np.max(np.linalg.norm(points, axis=1)) > FAR / 4:
            # An escape branch runs to infinity: frame the Earth and the system's surroundings instead.
            reach = 3.0 * np.linalg.norm(r) / SCENE_UNIT_M
            points = points[np.isfinite(points).all(axis=1) & (np.linalg.norm(points, axis=1) < reach)]
        normal = np.cross(r, v)
        normal /= np.linalg.norm(normal)
        # The apse line (from the conic's centre to its farthest point) across the canvas; for a
        # near-circular orbit any in-plane direction does.
        centre = points.mean(axis=0)
        far = points[np.argmax(np.linalg.norm(points - centre, axis=1))] - centre
        major = far - (far @ normal) * normal
        major = major / np.linalg.norm(major) if np.linalg.norm(major) > 0 else np.cross(normal, UP)
        minor = np.cross(normal, major)
        direction = math.cos(OVERVIEW_TILT_RAD) * normal - math.sin(OVERVIEW_TILT_RAD) * minor
        if direction @ UP < 0:   # look from the upper side, so the scene's up stays up on screen
            direction = math.cos(OVERVIEW_TILT_RAD) * -normal - math.sin(OVERVIEW_TILT_RAD) * minor
        earth = earth_outline(self.source.geometry.earth_radius_m / SCENE_UNIT_M)
        return fit_view(np.vstack([points, earth]), direction, aspect)

    def system_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """Close to the CoM, from above and outside the orbit, a little behind the system: the
        (exaggerated) tether system in front, the Earth's limb and the orbit arc behind it."""
        r, v = self.source.com_state(self.current_time())
        radial = r / np.linalg.norm(r)
        normal = np.cross(r, v)
        normal /= np.linalg.norm(normal)
        along = np.cross(normal, radial)
        direction = 0.6 * radial - 0.3 * along + 1.0 * normal
        # The whole drawn span fills about half of the canvas height.
        distance = max(2.0 * self.half_span_scene() / (math.tan(FOV_RAD / 2.0) * 0.5), 10 * NEAR)
        com = r / SCENE_UNIT_M
        return com + direction / np.linalg.norm(direction) * distance, com

    def body_targets(self) -> tuple[np.ndarray, np.ndarray]:
        span = 2.0 * self.half_span_scene() or 0.1
        return np.array([0.45, -0.75, 0.5]) * 1.8 * span, np.zeros(3)

    def targets(self, body_centred: bool, aspect: float = DEFAULT_ASPECT) -> tuple[np.ndarray, np.ndarray]:
        """(position, look_at) for a camera in the current view and mode."""
        if self.source.t_range() is None:
            return np.array([0.0, -30.0, 15.0]), np.zeros(3)
        if body_centred:
            return self.body_targets()
        return self.system_targets() if self.mode == SYSTEM else self.overview_targets(aspect)

    def set_initial(self) -> None:
        """What new clients start from: the overview of the Earth-centred view."""
        position, look_at = self.targets(False)
        cam = self.server.initial_camera
        # Unlike a client camera, the initial camera takes look_at first (the other order left
        # the client at look_at - (5, 0, 0)).
        cam.look_at = look_at
        cam.position = position
        cam.up = tuple(UP)
        cam.fov = FOV_RAD
        cam.near = NEAR
        cam.far = FAR

    def on_connect(self, client: viser.ClientHandle, body_centred: bool) -> None:
        cam = client.camera
        cam.near = NEAR
        cam.far = FAR
        cam.min_orbit_distance = NEAR
        cam.max_orbit_distance = 200.0
        self.body_centred = body_centred
        self.place(cam, body_centred)
        # A new page first reports the whole window as its canvas, and only then the canvas
        # between the docked panels: the overview is framed again when the aspect settles
        # (and after any resize of the window).
        cam.on_update(self._on_camera_update)

    def _on_camera_update(self, camera) -> None:
        placed = self._placed_aspect.get(camera.client.client_id)
        if placed is None or self.mode != OVERVIEW or self.body_centred:
            return
        if abs(camera.aspect - placed) > 0.03 * placed:
            self.place(camera, False)

    def place(self, camera, body_centred: bool) -> None:
        try:
            aspect = camera.aspect
        except AssertionError:   # no camera report yet
            aspect = DEFAULT_ASPECT
        position, look_at = self.targets(body_centred, aspect)
        self._placed_aspect[camera.client.client_id] = aspect
        camera.position = position
        camera.look_at = look_at
        self._hold(camera.client.client_id)

    def place_all(self, body_centred: bool) -> None:
        self.body_centred = body_centred
        for client in self.server.get_clients().values():
            self.place(client.camera, body_centred)

    def fly_to(self, mode: str, body_centred: bool) -> None:
        """"Fly to system" / "Back to overview": switch the mode and move every camera there."""
        self.mode = mode
        self.place_all(body_centred)

    def follow(self, pose: Pose, body_centred: bool) -> None:
        """Keep each camera's offset from its target and move the target onto the CoM (the system
        view and the body-centred view; the overview stays put). Absolute, not delta-based: viser
        drops pose steps below 1e-5 of the value, and deltas would lose them."""
        if not body_centred and self.mode != SYSTEM:
            return
        target = np.zeros(3) if body_centred else pose.com_m / SCENE_UNIT_M
        now = time.perf_counter()
        for client_id, client in self.server.get_clients().items():
            if self._hold_until.get(client_id, 0.0) > now:
                continue
            cam = client.camera
            offset = np.asarray(cam.position) - np.asarray(cam.look_at)
            cam.position = target + offset  # translates look_at by the same step...
            cam.look_at = target            # ...so this only corrects rounding

    def _hold(self, client_id: int) -> None:
        self._hold_until[client_id] = time.perf_counter() + FOLLOW_SETTLE_S
