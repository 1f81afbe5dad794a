"""The orbits after a release: the Earth, the osculating conics at the cut and the payloads' tracks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure   # Agg canvas; no pyplot global state
from matplotlib.patches import Circle

from ..orbit import conic_points_from_elements, perifocal_to_eci, state_from_elements
from ..parameters import REENTRY_MARGIN_M
from ..release.summary import release_summary
from ..results import Results


def plot_release_orbits(results: Results, path: str | Path) -> Path:
    """PNG of the Earth and the osculating orbits at release (facility, both payloads, pre-release system),
    drawn in the pre-release orbital plane, with the post-release tracks of the payloads."""
    s = release_summary(results)
    p = results.params
    mu = s["release_mu"]
    plane = perifocal_to_eci(p.orbit.inclination_rad, p.orbit.raan_rad, p.orbit.arg_perigee_rad)
    fig = Figure(figsize=(7, 7))
    ax = fig.add_subplot()
    R_E = p.orbit.earth_radius_m / 1e3
    ax.add_patch(Circle((0, 0), R_E, color="#9cc3e6", zorder=0, label="Earth"))
    ax.add_patch(Circle((0, 0), s["release_perigee_floor_m"] / 1e3, fill=False, ls=":", color="0.5",
                            label=f"Earth radius + {REENTRY_MARGIN_M / 1e3:g} km"))
    styles = {"system": ("0.4", "--"), "facility": ("k", "-"), "payload1": ("tab:red", "-"), "payload2": ("tab:blue", "-")}
    extent = R_E
    for key in str(s["release_rows"]).split(","):
        xy = _orbit_xy(s, key, plane)
        color, ls = styles.get(key, ("0.5", "-"))
        label = ("pre-release orbit (system CoM)" if key == "system" else
                 f"{key} (a = {s[f'release_{key}_a_m'] / 1e3:.0f} km, e = {s[f'release_{key}_e']:.4f})")
        ax.plot(xy[:, 0], xy[:, 1], color=color, ls=ls, lw=1.0, label=label)
        extent = max(extent, np.abs(xy).max())
    if "body_position" in results:
        t_pose = results["t_pose"].values
        after = t_pose >= s["release_time_s"]
        for key in ("payload1", "payload2"):
            if key in results.ds["body"].values and after.sum() > 1:
                track = results["body_position"].sel(body=key).values[after] @ plane[:, :2] / 1e3
                ax.plot(track[:, 0], track[:, 1], ".", ms=2, color=styles[key][0], alpha=0.6)
    r_release, _ = state_from_elements(*(s[f"release_system_{k}"] for k in ("a_m", "e", "i_rad", "raan_rad", "argp_rad",
                                                                          "nu_rad")), mu)
    x, y = np.asarray(r_release) @ plane[:, :2] / 1e3
    ax.plot([x], [y], "k*", ms=10, label="release point")
    finish_orbit_axes(ax, extent)
    ax.set_title(f"{results.model}: orbits after release at t = {s['release_time_s']:.1f} s "
                 f"(Tn = {s['release_orbits']:.4f})", fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path


def finish_orbit_axes(ax, extent_km: float) -> None:
    """Square, equal-aspect axes to 1.08 × the largest extent (km) in the pre-release orbital plane."""
    lim = 1.08 * extent_km
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (perigee direction) [km]")
    ax.set_ylabel("y [km]")
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def _orbit_xy(s: dict, key: str, plane: np.ndarray) -> np.ndarray:
    """In-plane points (km) of the osculating conic of summary row ``key``, closed when it is an ellipse."""
    points, closed = conic_points_from_elements(s[f"release_{key}_a_m"], s[f"release_{key}_e"], s[f"release_{key}_i_rad"],
                                                s[f"release_{key}_raan_rad"], s[f"release_{key}_argp_rad"], n_points=721)
    if closed:
        points = np.vstack([points, points[:1]])
    return points @ plane[:, :2] / 1e3
