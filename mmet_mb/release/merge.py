"""One :class:`Results` over the whole release run: the pre-release samples, then the free flight's."""

from __future__ import annotations

import numpy as np

from ..results import Results
from ..scene import Scene
from .condition import TWO_PI


UNITS = {"eps_payload1": "J/kg", "eps_payload2": "J/kg", "eps_facility": "J/kg",
         "h_payload1": "m^2/s", "h_payload2": "m^2/s", "h_facility": "m^2/s"}


def _hold(name: str) -> bool:
    """Accumulated work and dissipation (W_motor, W_reel, E_dissipated) stay at their release values."""
    return name.startswith("W_") or name == "E_dissipated"


def _zero(name: str) -> bool:
    """Powers and the elastic energy are 0 after the cut: no motor, no reel, no tether."""
    return name.startswith("P_") or name == "E_elastic"


def bodies_in_layout(bodies: list, flying: list, flying_mass_kg: np.ndarray, position: np.ndarray,
                     quaternion: np.ndarray, last_quaternion: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The free flight's (n, flying, 3|4) poses in the tethered run's body layout (n, bodies, 3|4): a massless
    marker (not flying) follows the CoM of the flying bodies and keeps its last orientation ``last_quaternion``
    (bodies, 4). Used by :func:`merge` and by the live stream (:mod:`mmet_mb.release.stream`)."""
    n = position.shape[0]
    out_position, out_quaternion = np.empty((n, len(bodies), 3)), np.empty((n, len(bodies), 4))
    for j, body in enumerate(bodies):
        if body in flying:
            k = flying.index(body)
            out_position[:, j], out_quaternion[:, j] = position[:, k], quaternion[:, k]
        else:
            out_position[:, j] = np.einsum("b,nbi->ni", flying_mass_kg, position) / flying_mass_kg.sum()
            out_quaternion[:, j] = last_quaternion[j]
    return out_position, out_quaternion


def merge(pre: Results, post: Results, t_release: float, scene: Scene, summary: dict, after: float) -> Results:
    a, b = pre.ds, post.ds
    n_post, np_post = b.sizes["t"] - 1, b.sizes["t_pose"] - 1       # the first post sample repeats the release
    t = np.concatenate([a["t"].values, b["t"].values[1:] + t_release])
    t_pose = np.concatenate([a["t_pose"].values, b["t_pose"].values[1:] + t_release])
    ds = a.drop_dims(["t", "t_pose"])
    ds = ds.assign_coords(t=("t", t, {"units": "s"}), t_pose=("t_pose", t_pose, {"units": "s"}))
    for name, var in a.data_vars.items():
        if "t" in var.dims:
            values = var.values
            if name in b:
                after_values = b[name].values[1:]
                if name == "theta":   # keep the unwrapped branch
                    after_values = after_values + TWO_PI * round((values[-1] - b[name].values[0]) / TWO_PI)
                elif _hold(name):     # accumulated in both phases (W_drag): the free flight's starts at 0
                    after_values = after_values + values[-1]
            elif _hold(name):
                after_values = np.repeat(values[-1:], n_post, axis=0)
            elif _zero(name):
                after_values = np.zeros((n_post,) + values.shape[1:])
            else:
                after_values = np.full((n_post,) + values.shape[1:], np.nan)
            ds[name] = (var.dims, np.concatenate([values, after_values]), dict(var.attrs))
    for name in b.data_vars:    # only in the free flight (none today, but keep whatever it adds)
        if "t" in b[name].dims and name not in ds:
            values = b[name].values
            ds[name] = (b[name].dims, np.concatenate([np.full((a.sizes["t"],) + values.shape[1:], np.nan), values[1:]]))
    positions, quaternions = bodies_in_layout(
        list(a["body"].values), list(b["body"].values), b["body_mass"].values,
        b["body_position"].transpose("t_pose", "body", "xyz").values[1:],
        b["body_quaternion"].transpose("t_pose", "body", "wxyz").values[1:],
        a["body_quaternion"].transpose("t_pose", "body", "wxyz").values[-1])
    for name, post_values in (("body_position", positions), ("body_quaternion", quaternions)):
        pre_values = a[name].transpose("t_pose", "body", ...).values
        ds[name] = (("t_pose", "body", a[name].dims[-1]), np.concatenate([pre_values, post_values]), dict(a[name].attrs))
    if "tether_position" in a:
        values = a["tether_position"].transpose("t_pose", "tether_point", "xyz").values
        ds["tether_position"] = (("t_pose", "tether_point", "xyz"),
                                 np.concatenate([values, np.full((np_post,) + values.shape[1:], np.nan)]),
                                 dict(a["tether_position"].attrs))
    for name, unit in UNITS.items():
        if name in ds:
            ds[name].attrs["units"] = unit
    status = a.attrs.get("status", "complete")
    after_status = b.attrs.get("status", "complete")
    ds.attrs.update(summary)
    ds.attrs.update(after_orbits=after, after_step_s=b.attrs["step_s"], after_sample_interval_s=b.attrs["sample_interval_s"],
                    after_status=after_status, after_status_reason=b.attrs.get("status_reason", ""),
                    after_model=b.attrs.get("model", "free_flight"),
                    requested_end_time_s=t_release + float(b.attrs["requested_end_time_s"]),
                    status=status if status != "complete" else after_status,
                    interrupted=int(after_status == "interrupted" or status == "interrupted"))
    return Results(ds)
