"""Camera placement and follow for every connected browser (scene units, see viewer.scene).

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

from .scene import SCENE_UNIT_M
from .timeline import Pose

FOLLOW_SETTLE_S = 1.0
NEAR = 1e-5    # 10 m: the true-scale view still shows metre-sized bodies
FAR = 500.0    # 500 000 km: the whole orbit from far out


class Cameras:
    """Initial camera, per-view placement and CoM follow over a Timeline-like ``source``."""

    def __init__(self, server: viser.ViserServer, source, current_time: Callable[[], float]):
        self.server = server
        self.source = source
        self.current_time = current_time
        self._hold_until: dict[int, float] = {}

    def targets(self, body_centred: bool) -> tuple[np.ndarray, np.ndarray]:
        """(position, look_at) for a fresh camera in either view."""
        if self.source.t_range() is None:
            return np.array([0.0, -30.0, 15.0]), np.zeros(3)
        t = self.current_time()
        if body_centred:
            pose = self.source.pose_at(t)
            span = 2.0 * float(np.max(np.linalg.norm(pose.body_offset_m, axis=1))) / SCENE_UNIT_M or 0.1
            return np.array([0.45, -0.75, 0.5]) * 1.8 * span, np.zeros(3)
        # Close to the CoM, from above and outside the orbit, a little behind the system: the
        # (exaggerated) tether system in front, the Earth's limb and the orbit arc behind it.
        # Zooming out shows the whole orbit.
        r, v = self.source.com_state(t)
        radial = r / np.linalg.norm(r)
        normal = np.cross(r, v)
        normal /= np.linalg.norm(normal)
        along = np.cross(normal, radial)
        direction = 0.6 * radial - 0.3 * along + 1.0 * normal
        distance = 0.6 * self.source.geometry.earth_radius_m / SCENE_UNIT_M
        com = r / SCENE_UNIT_M
        return com + direction / np.linalg.norm(direction) * distance, com

    def set_initial(self) -> None:
        """What new clients (and "Reset view") start from: the Earth-centred view."""
        position, look_at = self.targets(False)
        cam = self.server.initial_camera
        # Unlike a client camera, the initial camera takes look_at first (the other order left
        # the client at look_at - (5, 0, 0)).
        cam.look_at = look_at
        cam.position = position
        cam.up = (0.0, 0.0, 1.0)
        cam.fov = math.radians(50.0)
        cam.near = NEAR
        cam.far = FAR

    def on_connect(self, client: viser.ClientHandle, body_centred: bool) -> None:
        self._hold(client.client_id)
        cam = client.camera
        cam.near = NEAR
        cam.far = FAR
        cam.min_orbit_distance = NEAR
        cam.max_orbit_distance = 200.0
        if body_centred:
            self.place(cam, True)

    def place(self, camera, body_centred: bool) -> None:
        position, look_at = self.targets(body_centred)
        camera.position = position
        camera.look_at = look_at
        self._hold(camera.client.client_id)

    def place_all(self, body_centred: bool) -> None:
        for client in self.server.get_clients().values():
            self.place(client.camera, body_centred)

    def follow(self, pose: Pose, body_centred: bool) -> None:
        """Keep each camera's offset from its target and move the target onto the CoM. Absolute,
        not delta-based: viser drops pose steps below 1e-5 of the value, and deltas would lose them."""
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
