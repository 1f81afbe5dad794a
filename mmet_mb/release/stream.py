"""A release run streamed to a caller's ``on_chunk`` (live mode): the tethered run, then the free flight,
on one time axis (docs/results_schema.md, "Streaming a release run").

Streaming only reads the chunks: what a release run computes is the same with or without a caller.
"""

from __future__ import annotations

import numpy as np

from .merge import bodies_in_layout

POSE_KEYS = ("t", "t_pose", "body_position", "body_quaternion", "tether_position")


class Tee:
    """``on_chunk`` that feeds a phase's own watcher and then the caller; stops when either says stop.

    The caller sees every chunk, also the one on which the watcher stops (the search's event chunk);
    ``caller_stopped`` tells a stop the caller asked for from one the watcher asked for."""

    def __init__(self, watcher, caller):
        self.watcher, self.caller = watcher, caller
        self.caller_stopped = False

    def __call__(self, chunk) -> bool:
        keep_going = self.watcher(chunk) is not False
        if self.caller is not None and self.caller(chunk) is False:
            self.caller_stopped = True
        return keep_going and not self.caller_stopped


class FreeFlightChunks:
    """The free flight's chunks as the caller sees them: times from the cut on (t + t_release), bodies in
    the tethered run's layout (as :func:`mmet_mb.release.merge.merge` stores them), the tether points NaN,
    and ``release``: the release attributes (``release_time_s``, the new orbits' elements, …)."""

    def __init__(self, caller, t_release: float, pre_ds, flying: list[str], flying_mass_kg, summary: dict):
        self.caller, self.t_release, self.summary = caller, t_release, summary
        self.bodies = list(pre_ds["body"].values)
        self.flying, self.flying_mass_kg = flying, np.asarray(flying_mass_kg, float)
        self.last_quaternion = pre_ds["body_quaternion"].transpose("t_pose", "body", "wxyz").values[-1]
        self.tether_points = pre_ds.sizes.get("tether_point", 0) if "tether_position" in pre_ds else 0

    def __call__(self, chunk) -> bool:
        out = {k: v for k, v in chunk.items() if k not in POSE_KEYS}
        out["t"] = np.asarray(chunk["t"], float) + self.t_release
        t_pose = chunk.get("t_pose")
        if t_pose is not None and len(t_pose) and "body_position" in chunk:
            out["t_pose"] = np.asarray(t_pose, float) + self.t_release
            out["body_position"], out["body_quaternion"] = bodies_in_layout(
                self.bodies, self.flying, self.flying_mass_kg, chunk["body_position"], chunk["body_quaternion"],
                self.last_quaternion)
            if self.tether_points:
                out["tether_position"] = np.full((len(t_pose), self.tether_points, 3), np.nan)   # cut
        out["release"] = self.summary
        return self.caller(out)
