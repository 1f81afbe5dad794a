"""Ring buffers for live mode: the last N pose frames (and their series) stay scrubbable.

Storage is twice the capacity and the valid window is always one contiguous, time-sorted
slice, so the renderer reads plain numpy views (searchsorted, interpolation) with no
copying. Appends only ever write past the current window's end, and when the storage is
full the window is copied into *fresh* arrays, so a view handed out under the lock stays
valid after the lock is released: the renderer holds the lock for microseconds only and
``push`` on the simulation thread never waits for a frame to be drawn.
"""

from __future__ import annotations

import dataclasses
import threading

import numpy as np

from .data import Geometry, release_from_attrs
from .timeline import Pose, Timeline


class RingBuffer:
    """Columns of equal length along axis 0, keyed by name; ``time_key`` must increase."""

    def __init__(self, capacity: int, time_key: str):
        if capacity < 2:
            raise ValueError("ring buffer capacity must be at least 2")
        self.capacity = capacity
        self.time_key = time_key
        self._store: dict[str, np.ndarray] = {}
        self._start = 0
        self._end = 0

    def __len__(self) -> int:
        return self._end - self._start

    def append(self, columns: dict[str, np.ndarray]) -> None:
        t_new = np.asarray(columns[self.time_key], dtype=float).reshape(-1)
        if len(self) and t_new.size:
            keep = t_new > self._store[self.time_key][self._end - 1]  # a chunk may repeat its first sample
        else:
            keep = np.ones(t_new.size, bool)
        n = int(keep.sum())
        if n == 0:
            return
        cols = {k: np.asarray(v, dtype=float)[keep] for k, v in columns.items()}
        if not self._store:
            self._store = self._allocate(cols)
        if n >= self.capacity:  # the chunk alone fills the buffer
            fresh = self._allocate(self._store)
            for k, arr in fresh.items():
                arr[: self.capacity] = cols[k][-self.capacity:] if k in cols else np.nan
            self._store, self._start, self._end = fresh, 0, self.capacity
            return
        keep_old = min(len(self), self.capacity - n)
        if self._end + n > len(self._store[self.time_key]):
            fresh = self._allocate(self._store)  # new arrays: views handed out earlier stay intact
            for k, arr in fresh.items():
                arr[:keep_old] = self._store[k][self._end - keep_old: self._end]
            self._store, self._start, self._end = fresh, 0, keep_old
        else:
            self._start = self._end - keep_old
        for k, arr in self._store.items():
            # A variable missing from a chunk (or new in it) is NaN rather than shifting the others.
            arr[self._end: self._end + n] = cols[k] if k in cols else np.nan
        self._end += n

    def drop_after(self, t: float) -> None:
        """Forget the samples after time t (into fresh arrays, so views handed out earlier stay intact)."""
        if not len(self):
            return
        window = self.view()
        keep = int(np.searchsorted(window[self.time_key], t, side="right"))
        fresh = self._allocate(self._store)
        for k, arr in fresh.items():
            arr[:keep] = window[k][:keep]
        self._store, self._start, self._end = fresh, 0, keep

    def _allocate(self, like: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {k: np.empty((2 * self.capacity,) + v.shape[1:]) for k, v in like.items()}

    def view(self) -> dict[str, np.ndarray]:
        """Current window as views; take it under the owner's lock, read it after releasing."""
        return {k: v[self._start: self._end] for k, v in self._store.items()}


class LiveTimeline:
    """A :class:`Timeline` over ring buffers, safe to read from the render thread while
    :meth:`append_chunk` runs on the simulation thread.

    A release run (``mmet_mb.release.simulate_with_release(..., on_chunk=...)``) streams the free flight
    with ``release``, the release attributes: the first such chunk sets ``geometry.release`` (the player
    then draws the new orbits, as playback does) and drops the tethered samples past the cut (a release
    search runs past its event by up to one chunk)."""

    POSE_KEYS = ("t_pose", "body_position", "body_quaternion", "tether_position")

    def __init__(self, geometry: Geometry, max_frames: int, max_samples: int | None = None):
        self.geometry = geometry
        self.lock = threading.Lock()
        self.poses = RingBuffer(max_frames, "t_pose")
        # Series are finer than poses (default 4x); 8x keeps series for the whole pose window.
        self.series = RingBuffer(max_samples or 8 * max_frames, "t")
        self.version = 0  # bumped per chunk: tells the renderer there is something new
        self._snapshot: tuple[int, Timeline] | None = None

    def append_chunk(self, chunk: dict) -> None:
        t = np.asarray(chunk.get("t", ()), dtype=float).reshape(-1)
        series = {"t": t}
        for k, v in chunk.items():
            if k in self.POSE_KEYS or k == "t":
                continue
            arr = np.asarray(v)
            if arr.ndim >= 1 and arr.shape[0] == t.size and arr.dtype.kind in "fiu":
                series[k] = arr
        poses = {k: chunk[k] for k in self.POSE_KEYS if k in chunk and chunk[k] is not None}
        release = None
        if isinstance(chunk.get("release"), dict) and self.geometry.release is None:
            release = release_from_attrs(chunk["release"], self.geometry.mu, "live release")
        with self.lock:
            if release is not None:
                self.geometry = dataclasses.replace(self.geometry, release=release)
                self.poses.drop_after(release.time_s)
                self.series.drop_after(release.time_s)
            if t.size and "r_com" in series and "v_com" in series:
                self.series.append(series)
            if "t_pose" in poses and "body_position" in poses and "body_quaternion" in poses and len(poses["t_pose"]):
                self.poses.append(poses)
            self.version += 1

    def _timeline(self) -> Timeline | None:
        """A Timeline over the current window (see the module doc for why no lock is needed after); one
        per version, so a frame's many reads (and the Timeline's pose-sample cache) share it."""
        with self.lock:
            if len(self.poses) == 0 or len(self.series) == 0:
                return None
            cached = self._snapshot
            if cached is None or cached[0] != self.version:
                cached = self._snapshot = (self.version, Timeline(self.geometry, self.series.view(), self.poses.view()))
            return cached[1]

    # The Timeline interface over a fresh snapshot per call.
    def t_range(self) -> tuple[float, float] | None:
        tl = self._timeline()
        return None if tl is None else tl.t_range()

    def names(self) -> list[str]:
        tl = self._timeline()
        return [] if tl is None else tl.names()

    def pose_at(self, t: float) -> Pose:
        return self._timeline().pose_at(t)

    def value_at(self, name: str, t: float) -> float | None:
        return self._timeline().value_at(name, t)

    def values_at(self, names, t: float) -> np.ndarray:
        return self._timeline().values_at(names, t)

    def com_state(self, t: float):
        return self._timeline().com_state(t)

    def series_window(self, names, t0, t1, max_points):
        return self._timeline().series_window(names, t0, t1, max_points)

    def com_path(self, t0, t1, max_points):
        return self._timeline().com_path(t0, t1, max_points)
