"""Reading a results Dataset (docs/results_schema.md) into the arrays the viewer draws.

The viewer reads only what the schema promises and checks it once here, so that a
missing or malformed file fails with one line naming the file and what is wrong,
and the rest of ``viewer/`` can trust the arrays.

A release run (docs/results_schema.md, "Release runs") is recognised by its
``release_time_s`` attribute. Its new osculating orbits come from the flat
``release_<body>_<element>`` attributes of ``payload1``, ``payload2`` and ``facility``
(whichever ``release_rows`` lists): elements → state with
``mmet_mb.orbit.state_from_elements`` → points with ``mmet_mb.orbit.conic_points``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from mmet_mb.orbit import conic_points, state_from_elements
from mmet_mb.results import ResultsFileError as _CoreResultsFileError

log = logging.getLogger(__name__)

# Pose variables live on `t_pose`; everything else with a `t` dimension is a series.
POSE_VARIABLES = ("body_position", "body_quaternion", "tether_position")
GEOMETRY_VARIABLES = ("body_shape", "body_radius", "body_length", "body_axis")
REQUIRED_ATTRS = ("mu", "earth_radius_m")
# Bodies whose new orbits a release run describes (mmet_mb.release: release_<body>_a_m, ...).
RELEASE_ORBIT_BODIES = ("payload1", "payload2", "facility")
RELEASE_ELEMENT_KEYS = ("a_m", "e", "i_rad", "raan_rad", "argp_rad", "nu_rad")
RELEASE_ORBIT_POINTS = 512   # even: the samples include perigee and apogee exactly


class ResultsFileError(_CoreResultsFileError):
    """A results file (or Dataset) is unreadable or lacks what the viewer needs.

    A ``mmet_mb.results.ResultsFileError`` (so ``MmetError`` and ``ValueError``): the CLI prints
    its one-line message."""


class ResultsFileNotFoundError(ResultsFileError, FileNotFoundError):
    """The results file does not exist."""


@dataclass(frozen=True)
class ReleaseOrbit:
    """The osculating orbit of one body just after the cut, from the release attributes."""

    body: str                   # payload1 | payload2 | facility
    elements: dict              # a_m, e, i_rad, raan_rad, argp_rad, nu_rad (+ r_per_m, r_apo_m when stored)
    points_m: np.ndarray        # (n, 3) ECI points of the conic, m
    closed: bool                # False for an escape (hyperbolic) orbit


@dataclass(frozen=True)
class Release:
    """Where a release run cuts the tether and what orbits the bodies get."""

    time_s: float
    orbits: tuple[ReleaseOrbit, ...]
    one_subspan: bool = False   # a tether break (release_kind "break"): only the broken sub-span is cut


@dataclass(frozen=True)
class Geometry:
    """The static part of a run: body shapes, tether layout, orbit constants."""

    body_names: tuple[str, ...]
    body_shape: tuple[str, ...]      # "cylinder" | "point"
    body_radius_m: np.ndarray        # (B,)
    body_length_m: np.ndarray        # (B,)
    body_axis: np.ndarray            # (B, 3) unit vectors, body frame
    tether_subspan: np.ndarray | None  # (P,) 1 or 2; None when the run has no tether polyline
    mu: float                        # m^3/s^2
    earth_radius_m: float
    orbital_period_s: float | None   # None until known (live mode may compute it later)
    model: str
    description: str
    release: Release | None = None   # a release run (mmet_mb.release); None otherwise
    tether_names: tuple[str, ...] = ()  # names of the tether points ("1:rim", "1:m1", ..., "2:payload")
    parameters_toml: str = ""        # every parameter of the run (mmet_mb.parameters), "" if unknown

    def body_index(self, name: str) -> int | None:
        return self.body_names.index(name) if name in self.body_names else None


def _as_seconds(values: Any) -> np.ndarray:
    """Times as float seconds, also when xarray decoded them to timedelta64."""
    arr = np.asarray(values)
    if np.issubdtype(arr.dtype, np.timedelta64):
        return arr / np.timedelta64(1, "s")
    return arr.astype(float)


def _label(source: str | Path | None) -> str:
    return str(source) if source is not None else "results dataset"


def open_results(path: str | Path) -> xr.Dataset:
    """Load a results NetCDF file fully into memory (the file is closed afterwards)."""
    path = Path(path)
    if not path.exists():
        raise ResultsFileNotFoundError(f"{path}: no such results file")
    if path.is_dir():
        raise ResultsFileError(f"{path}: is a directory, not a results file")
    try:
        # Raw seconds: a `units = "s"` attribute must not turn times into timedelta64.
        with xr.open_dataset(path, decode_times=False, decode_timedelta=False) as ds:
            return ds.load()
    except Exception as exc:  # netCDF4/h5netcdf raise many types; the user needs one line
        first = (str(exc).strip().splitlines() or [""])[0][:160]
        raise ResultsFileError(f"{path}: cannot be read as a NetCDF results file ({type(exc).__name__}: {first})") from exc


def as_dataset(results: Any, source: str | Path | None = None) -> xr.Dataset:
    """Accept a path, an ``xarray.Dataset`` or a ``mmet_mb.results.Results`` (anything with ``.ds``)."""
    if isinstance(results, (str, Path)):
        return open_results(results)
    if isinstance(results, xr.Dataset):
        return results
    ds = getattr(results, "ds", None)
    if isinstance(ds, xr.Dataset):
        return ds
    raise ResultsFileError(f"{_label(source)}: expected a results file path, Dataset or Results, got {type(results).__name__}")


def geometry_from_dataset(ds: xr.Dataset, source: str | Path | None = None) -> Geometry:
    """Static geometry and constants; raises :class:`ResultsFileError` naming what is missing."""
    label = _label(source)
    missing = [name for name in GEOMETRY_VARIABLES if name not in ds.variables]
    if "body" not in ds.coords and "body" not in ds.dims:
        missing.insert(0, "body")
    missing_attrs = [name for name in REQUIRED_ATTRS if name not in ds.attrs]
    if missing or missing_attrs:
        parts = []
        if missing:
            parts.append("variables " + ", ".join(missing))
        if missing_attrs:
            parts.append("attributes " + ", ".join(missing_attrs))
        raise ResultsFileError(f"{label}: not a viewable results file (missing {'; '.join(parts)})")

    names = tuple(str(n) for n in np.asarray(ds["body"].values))
    shapes = tuple(str(s) for s in np.asarray(ds["body_shape"].values))
    axis = np.asarray(ds["body_axis"].transpose("body", ...).values, dtype=float).reshape(len(names), 3)
    norms = np.linalg.norm(axis, axis=1, keepdims=True)
    axis = np.where(norms > 0, axis / np.where(norms > 0, norms, 1.0), np.array([0.0, 0.0, 1.0]))
    subspan = None
    if "tether_subspan" in ds.variables and ds["tether_subspan"].size > 0:
        subspan = np.asarray(ds["tether_subspan"].values, dtype=int).reshape(-1)
    try:
        mu = float(ds.attrs["mu"])
        earth_radius = float(ds.attrs["earth_radius_m"])
    except (TypeError, ValueError) as exc:
        raise ResultsFileError(f"{label}: attributes mu / earth_radius_m are not numbers ({exc})") from exc
    if not (mu > 0 and earth_radius > 0):
        raise ResultsFileError(f"{label}: attributes mu and earth_radius_m must be positive")
    period = ds.attrs.get("orbital_period_s")
    period = float(period) if period is not None and math.isfinite(float(period)) and float(period) > 0 else None
    release = release_from_attrs(ds.attrs, mu, label)
    return Geometry(
        body_names=names,
        body_shape=shapes,
        body_radius_m=np.asarray(ds["body_radius"].values, dtype=float).reshape(-1),
        body_length_m=np.asarray(ds["body_length"].values, dtype=float).reshape(-1),
        body_axis=axis,
        tether_subspan=subspan,
        mu=mu,
        earth_radius_m=earth_radius,
        orbital_period_s=period,
        model=str(ds.attrs.get("model", "")),
        description=str(ds.attrs.get("description", "")),
        release=release,
        tether_names=tuple(str(n) for n in np.asarray(ds["tether_point"].values)) if "tether_point" in ds.coords else (),
        parameters_toml=str(ds.attrs.get("parameters_toml", "")),
    )


def release_from_attrs(attrs: dict, mu: float, source: str | Path | None = None) -> Release | None:
    """The release of a release run (None without ``release_time_s``): its time and the new orbits.

    A body whose elements are missing or unusable (e.g. a parabolic e = 1) is left out with a
    logged warning; a non-numeric release time is a :class:`ResultsFileError`.
    """
    if "release_time_s" not in attrs:
        return None
    label = _label(source)
    try:
        time_s = float(attrs["release_time_s"])
    except (TypeError, ValueError):
        time_s = math.nan
    if not math.isfinite(time_s):
        raise ResultsFileError(f"{label}: attribute release_time_s = {attrs['release_time_s']!r} "
                               "is not a finite number")
    mu = float(attrs.get("release_mu", mu))
    rows = [r.strip() for r in str(attrs.get("release_rows", ",".join(RELEASE_ORBIT_BODIES))).split(",")]
    orbits = []
    for body in (b for b in RELEASE_ORBIT_BODIES if b in rows):
        keys = RELEASE_ELEMENT_KEYS + ("r_per_m", "r_apo_m")
        try:
            el = {k: float(attrs[f"release_{body}_{k}"]) for k in keys if f"release_{body}_{k}" in attrs}
        except (TypeError, ValueError):
            el = {}
        a, e = el.get("a_m", math.nan), el.get("e", math.nan)
        usable = (all(k in el and math.isfinite(el[k]) for k in RELEASE_ELEMENT_KEYS)
                  and e >= 0.0 and a * (1.0 - e * e) > 0.0)
        if not usable:
            log.warning("%s: release elements of %s are missing or unusable; its orbit is not drawn", label, body)
            continue
        r, v = state_from_elements(el["a_m"], el["e"], el["i_rad"], el["raan_rad"], el["argp_rad"], el["nu_rad"], mu)
        points, closed = conic_points(r, v, mu, RELEASE_ORBIT_POINTS)
        orbits.append(ReleaseOrbit(body, el, np.asarray(points, float), bool(closed)))
    return Release(time_s, tuple(orbits), str(attrs.get("release_kind", "")) == "break")


def _ordered(ds: xr.Dataset, name: str, dims: tuple[str, ...]) -> np.ndarray:
    return np.asarray(ds[name].transpose(*dims).values, dtype=float)


def arrays_from_dataset(ds: xr.Dataset, source: str | Path | None = None) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """(series, poses): plain numpy arrays keyed as in the streaming chunks of the schema.

    ``series`` holds ``t`` and every variable on ``t`` (``r_com``/``v_com``/``H`` as (n, 3));
    ``poses`` holds ``t_pose``, ``body_position``, ``body_quaternion`` and, when present,
    ``tether_position``.
    """
    label = _label(source)
    missing = [n for n in ("t", "t_pose", "r_com", "v_com", "body_position", "body_quaternion") if n not in ds.variables]
    if missing:
        raise ResultsFileError(f"{label}: not a viewable results file (missing variables {', '.join(missing)})")
    series: dict[str, np.ndarray] = {"t": _as_seconds(ds["t"].values)}
    for name, var in ds.data_vars.items():
        if var.dims == ("t",) and np.issubdtype(var.dtype, np.number):
            series[str(name)] = np.asarray(var.values, dtype=float)
        elif set(var.dims) == {"t", "xyz"}:
            series[str(name)] = _ordered(ds, str(name), ("t", "xyz"))
    poses: dict[str, np.ndarray] = {
        "t_pose": _as_seconds(ds["t_pose"].values),
        "body_position": _ordered(ds, "body_position", ("t_pose", "body", "xyz")),
        "body_quaternion": _ordered(ds, "body_quaternion", ("t_pose", "body", "wxyz")),
    }
    if "tether_position" in ds.variables:
        poses["tether_position"] = _ordered(ds, "tether_position", ("t_pose", "tether_point", "xyz"))
    n_t, n_pose = len(series["t"]), len(poses["t_pose"])
    if n_t == 0 or n_pose == 0:
        raise ResultsFileError(f"{label}: results hold no samples (t: {n_t}, t_pose: {n_pose})")
    if np.any(np.diff(series["t"]) <= 0) or np.any(np.diff(poses["t_pose"]) <= 0):
        raise ResultsFileError(f"{label}: time coordinates t / t_pose are not strictly increasing")
    for key in ("body_position", "body_quaternion"):
        if not np.all(np.isfinite(poses[key])):
            raise ResultsFileError(f"{label}: {key} holds non-finite values")
    return series, poses
