"""Poses and series at any time: interpolation between the stored samples.

Poses are stored on the coarse ``t_pose`` grid (default 100 per orbit) while the tether
spins about six times per orbit, i.e. ~20° per sample. Linear interpolation of
positions would shrink the tether by ~1.7 % between samples, so offsets from the centre
of mass are interpolated in a *spin frame* (tether axis, orbit normal) that is itself
slerped; body attitudes are slerped. The centre of mass comes from the finer ``t`` grid
with cubic Hermite interpolation on (r_com, v_com), which keeps it on the orbit.

After the cut of a release run the bodies fly freely under central gravity, so between two
post-release pose samples each body's ECI position is the cubic whose end accelerations are
the two-body ones, −μ r/|r|³ (a spline segment with known second derivatives): the chord of
an 80 s pose interval at 6.5 km/s sags ~5 km below the orbit, this cubic stays within metres.
The tether is NaN there (docs/results_schema.md) and the pose has no tether.

A frame lies between two pose samples, and playback dwells many frames in one interval, so the
per-sample work (the CoM there, the offsets, the spin frame and the offsets in it) is kept for the
last few samples (:data:`SAMPLE_CACHE`); a frame then costs one Hermite step and two slerps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .data import Geometry

SAMPLE_CACHE = 8    # pose samples whose derived arrays are kept (a frame needs two)

# --- quaternions (w, x, y, z), rotation body -> ECI -------------------------------------------

def _rotation_rows(w, x, y, z):
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions -> (..., 3, 3) rotation matrices."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 1:      # one quaternion (every frame's spin frame): Python floats, no ufunc overhead
        return np.array(_rotation_rows(*q.tolist()))
    return np.stack([np.stack(row, -1) for row in _rotation_rows(*np.moveaxis(q, -1, 0))], -2)


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """(3, 3) rotation matrix -> (4,) unit quaternion (Shepperd's method, stable for all angles)."""
    m = np.asarray(m, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def slerp(q0: np.ndarray, q1: np.ndarray, f: float) -> np.ndarray:
    """Shortest-arc spherical interpolation of (..., 4) quaternions at fraction f."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    if q0.ndim == 1:     # one quaternion: the same weights in Python floats (no ufunc overhead)
        dot = float(q0 @ q1)
        if dot < 0:
            q1, dot = -q1, -dot   # q and -q are the same rotation: take the short way
        theta = math.acos(min(dot, 1.0))
        sin_theta = math.sin(theta)
        if sin_theta < 1e-9:
            w0, w1 = 1.0 - f, f
        else:
            w0, w1 = math.sin((1.0 - f) * theta) / sin_theta, math.sin(f * theta) / sin_theta
        q = w0 * q0 + w1 * q1
        return q / math.sqrt(float(q @ q))
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)  # q and -q are the same rotation: take the short way
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin_theta = np.sin(theta)
    small = sin_theta < 1e-9
    safe = np.where(small, 1.0, sin_theta)
    w0 = np.where(small, 1.0 - f, np.sin((1.0 - f) * theta) / safe)
    w1 = np.where(small, f, np.sin(f * theta) / safe)
    q = w0 * q0 + w1 * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


# --- poses ----------------------------------------------------------------------------------

@dataclass
class Pose:
    """Everything drawn at one instant; offsets are from the system CoM, ECI axes, m."""

    t: float
    com_m: np.ndarray            # (3,)
    com_velocity_m_s: np.ndarray  # (3,)
    body_offset_m: np.ndarray    # (B, 3)
    body_wxyz: np.ndarray        # (B, 4)
    tether_offset_m: np.ndarray | None  # (P, 3); None without a tether (also after a release's cut)


def hermite(t: float, ts: np.ndarray, r: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite position and velocity at t from samples (ts, r, v), clamped to the range."""
    n = len(ts)
    if n == 1 or t <= ts[0]:
        return r[0].copy(), v[0].copy()
    if t >= ts[-1]:
        return r[-1].copy(), v[-1].copy()
    i = int(np.searchsorted(ts, t, side="right")) - 1
    h = ts[i + 1] - ts[i]
    s = (t - ts[i]) / h
    s2, s3 = s * s, s * s * s
    pos = ((2 * s3 - 3 * s2 + 1) * r[i] + (s3 - 2 * s2 + s) * h * v[i]
           + (-2 * s3 + 3 * s2) * r[i + 1] + (s3 - s2) * h * v[i + 1])
    vel = ((6 * s2 - 6 * s) * r[i] + (3 * s2 - 4 * s + 1) * h * v[i]
           + (-6 * s2 + 6 * s) * r[i + 1] + (3 * s2 - 2 * s) * h * v[i + 1]) / h
    return pos, vel


def _spin_frame(axis_vector: np.ndarray, normal: np.ndarray) -> np.ndarray | None:
    """Columns (u, n × u, n'): u along the tether, n' the orbit normal made orthogonal to u."""
    u_norm = np.linalg.norm(axis_vector)
    if u_norm == 0:
        return None
    u = axis_vector / u_norm
    n = normal - (normal @ u) * u
    n_norm = np.linalg.norm(n)
    if n_norm < 1e-6 * np.linalg.norm(normal):
        return None  # tether along the orbit normal: no well-defined spin frame
    n = n / n_norm
    return np.column_stack([u, np.cross(n, u), n])


def decimate_envelope(t: np.ndarray, ys: list[np.ndarray], max_points: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Min/max per bucket (two points each) so oscillations keep their envelope when thinned."""
    n = len(t)
    if n <= max_points:
        return t, ys
    n_buckets = max(1, max_points // 2)
    starts = np.linspace(0, n, n_buckets, endpoint=False).astype(int)
    ends = np.append(starts[1:], n) - 1
    t_out = np.column_stack([t[starts], t[ends]]).reshape(-1)
    out = []
    for y in ys:
        lo = np.fmin.reduceat(y, starts)
        hi = np.fmax.reduceat(y, starts)
        out.append(np.column_stack([lo, hi]).reshape(-1))
    return t_out, out


@dataclass
class _Sample:
    """What :meth:`Timeline.pose_at` derives from one pose sample (read-only once made)."""

    body: np.ndarray                     # (B, 3) offsets from the CoM, m
    tether: np.ndarray | None            # (P, 3), None when cut
    frame: np.ndarray | None             # spin frame (columns u, n × u, n), None when undefined
    frame_wxyz: np.ndarray | None = None
    body_local: np.ndarray | None = None     # offsets in the spin frame
    tether_local: np.ndarray | None = None

    def in_spin_frame(self) -> None:
        """The spin frame's quaternion and the offsets in it, made when a frame first interpolates."""
        if self.body_local is None:
            self.frame_wxyz = matrix_to_quat(self.frame)
            self.tether_local = None if self.tether is None else self.tether @ self.frame
            self.body_local = self.body @ self.frame    # last: it marks the sample complete


class Timeline:
    """Read-only view over a run's arrays (see :func:`viewer.data.arrays_from_dataset`)."""

    def __init__(self, geometry: Geometry, series: dict[str, np.ndarray], poses: dict[str, np.ndarray]):
        self.geometry = geometry
        self.series = series
        self.poses = poses
        self._i_p1 = geometry.body_index("payload1")
        self._i_p2 = geometry.body_index("payload2")
        self._t_release = geometry.release.time_s if geometry.release is not None else None
        self._samples: dict[int, _Sample] = {}

    version = 0  # a saved run never changes (live sources bump theirs per chunk)

    # -- ranges and scalars
    def t_range(self) -> tuple[float, float] | None:
        tp = self.poses["t_pose"]
        return float(tp[0]), float(tp[-1])

    def names(self) -> list[str]:
        return [k for k, v in self.series.items() if k != "t" and v.ndim == 1]

    def value_at(self, name: str, t: float) -> float | None:
        y = self.series.get(name)
        if y is None or y.ndim != 1:
            return None
        return float(np.interp(t, self.series["t"], y))

    def values_at(self, names, t: float) -> np.ndarray:
        """Several series at t in one search (as :meth:`value_at`; NaN for a missing name or None)."""
        ts = self.series["t"]
        n = len(ts)
        if n == 1 or t <= ts[0]:
            i, f = 0, 0.0
        elif t >= ts[-1]:
            i, f = n - 2, 1.0
        else:
            i = int(np.searchsorted(ts, t, side="right")) - 1
            f = float((t - ts[i]) / (ts[i + 1] - ts[i]))
        out = np.full(len(names), np.nan)
        for j, name in enumerate(names):
            y = self.series.get(name) if name is not None else None
            if y is not None and y.ndim == 1:
                out[j] = y[0] if n == 1 else (1.0 - f) * y[i] + f * y[i + 1]
        return out

    def com_state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return hermite(t, self.series["t"], self.series["r_com"], self.series["v_com"])

    def series_window(self, names: list[str], t0: float, t1: float, max_points: int) -> tuple[np.ndarray, list[np.ndarray]]:
        ts = self.series["t"]
        sl = slice(int(np.searchsorted(ts, t0, side="left")), int(np.searchsorted(ts, t1, side="right")))
        return decimate_envelope(ts[sl], [self.series[n][sl] for n in names], max_points)

    def com_path(self, t0: float, t1: float, max_points: int) -> np.ndarray:
        """CoM positions (m) from t0 to t1, thinned to max_points and ending exactly at t1."""
        ts = self.series["t"]
        a, b = int(np.searchsorted(ts, t0)), int(np.searchsorted(ts, t1, side="right"))
        idx = np.arange(a, b)
        if len(idx) > max_points - 1:
            idx = idx[np.linspace(0, len(idx) - 1, max_points - 1).astype(int)]
        end = self.com_state(t1)[0]
        return np.vstack([self.series["r_com"][idx], end[None, :]])

    # -- poses
    def _sample(self, k: int) -> "_Sample":
        """Offsets from the CoM at pose sample k, the spin frame there and the offsets in it (cached)."""
        cached = self._samples.get(k)
        if cached is not None:
            return cached
        t_k = float(self.poses["t_pose"][k])
        com, vel = self.com_state(t_k)
        body = self.poses["body_position"][k] - com
        tether = self.poses["tether_position"][k] - com if "tether_position" in self.poses else None
        if tether is not None and not np.isfinite(tether).any():
            tether = None   # cut (release run): nothing to draw; a break leaves the other sub-span (NaN: the broken one)
        if self._i_p1 is not None and self._i_p2 is not None:
            axis = body[self._i_p1] - body[self._i_p2]
        elif tether is not None and len(tether) >= 2:
            axis = tether[-1] - tether[0]
        else:
            axis = None
        frame = None if axis is None else _spin_frame(axis, np.cross(com, vel))
        sample = _Sample(body, tether, frame)
        if len(self._samples) >= SAMPLE_CACHE:
            self._samples.clear()   # atomic: a reader on another thread just recomputes
        self._samples[k] = sample
        return sample

    def pose_at(self, t: float) -> Pose:
        tp = self.poses["t_pose"]
        n = len(tp)
        t = min(max(float(t), float(tp[0])), float(tp[-1]))
        i = 0 if n == 1 else min(int(np.searchsorted(tp, t, side="right")) - 1, n - 2)
        f = 0.0 if n == 1 else float((t - tp[i]) / (tp[i + 1] - tp[i]))
        com, vel = self.com_state(t)
        if f <= 0.0 or f >= 1.0:
            k = i if f <= 0.0 else i + 1
            s = self._sample(k)
            return Pose(t, com, vel, s.body.copy(), self.poses["body_quaternion"][k].copy(),
                        None if s.tether is None else s.tether.copy())
        wxyz = slerp(self.poses["body_quaternion"][i], self.poses["body_quaternion"][i + 1], f)
        if self._t_release is not None and tp[i] >= self._t_release:
            body = self._free_flight(i, f) - com
            return Pose(t, com, vel, body, wxyz, None)
        s0, s1 = self._sample(i), self._sample(i + 1)
        with_tether = s0.tether is not None and s1.tether is not None
        if s0.frame is None or s1.frame is None:
            body = (1 - f) * s0.body + f * s1.body
            tether = (1 - f) * s0.tether + f * s1.tether if with_tether else None
            return Pose(t, com, vel, body, wxyz, tether)
        for sample in (s0, s1):
            sample.in_spin_frame()
        frame_t = quat_to_matrix(slerp(s0.frame_wxyz, s1.frame_wxyz, f)).T

        def blend(a_local: np.ndarray, b_local: np.ndarray) -> np.ndarray:
            return ((1 - f) * a_local + f * b_local) @ frame_t

        tether = blend(s0.tether_local, s1.tether_local) if with_tether else None
        return Pose(t, com, vel, blend(s0.body_local, s1.body_local), wxyz, tether)

    def _free_flight(self, i: int, f: float) -> np.ndarray:
        """(B, 3) ECI body positions at fraction f of pose interval i after the cut: the cubic through
        both samples with the two-body accelerations there as its second derivatives."""
        tp = self.poses["t_pose"]
        h = float(tp[i + 1] - tp[i])
        p0, p1 = self.poses["body_position"][i], self.poses["body_position"][i + 1]
        mu = self.geometry.mu
        a0 = -mu * p0 / np.linalg.norm(p0, axis=1, keepdims=True) ** 3
        a1 = -mu * p1 / np.linalg.norm(p1, axis=1, keepdims=True) ** 3
        g, s = 1.0 - f, f
        return g * p0 + s * p1 - (h * h / 6.0) * ((g - g**3) * a0 + (s - s**3) * a1)
