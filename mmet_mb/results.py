"""The one results object: an xarray Dataset (layout in docs/results_schema.md), saved as NetCDF."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path

import numpy as np
import xarray as xr

from .errors import MmetError
from .files import atomic_write
from .parameters import Parameters
from .scene import Scene
from .version import __version__

NETCDF_ENGINE = "netcdf4"


class ResultsFileError(MmetError, ValueError):
    """A results file is missing or is not an mmet_mb results file."""


def versions() -> dict[str, str]:
    import exudyn
    return {"mmet_mb_version": __version__, "exudyn_version": exudyn.__version__,
            "xarray_version": xr.__version__, "numpy_version": np.__version__}


def static_dataset(scene: Scene) -> xr.Dataset:
    """Coordinates, body geometry and attributes of a scene: what a viewer needs before the first sample."""
    p = scene.params
    bodies = scene.bodies
    ds = xr.Dataset(
        {
            "body_mass": ("body", np.array([b.mass_kg for b in bodies]), {"units": "kg"}),
            "body_shape": ("body", np.array([b.shape for b in bodies], dtype=object)),
            "body_radius": ("body", np.array([b.radius_m for b in bodies]), {"units": "m"}),
            "body_length": ("body", np.array([b.length_m for b in bodies]), {"units": "m"}),
            "body_axis": (("body", "xyz"), np.array([b.axis_local for b in bodies], float).reshape(len(bodies), 3)),
        },
        coords={"body": [b.name for b in bodies], "xyz": ["x", "y", "z"], "wxyz": ["w", "x", "y", "z"]},
    )
    if scene.tether_points:
        ds = ds.assign_coords(tether_point=[tp.name for tp in scene.tether_points])
        ds["tether_subspan"] = ("tether_point", np.array([tp.subspan for tp in scene.tether_points], np.int32))
    ds.attrs.update(
        model=scene.model, description=scene.description.strip().splitlines()[0],
        mu=p.orbit.mu, earth_radius_m=p.orbit.earth_radius_m, orbital_period_s=p.orbit.period_s,
        parameters_toml=p.to_toml(), created_utc=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        **versions())
    return ds


UNITS = {
    "R": "m", "theta": "rad", "psi": "rad", "psi_dot": "rad/s", "psi_inertial": "rad", "alpha": "rad",
    "gamma": "rad", "L1": "m", "L2": "m", "L_cmd": "m", "tension_max": "N", "stress_max": "Pa",
    "E_kin": "J", "E_grav": "J", "E_elastic": "J", "W_motor": "J", "E_dissipated": "J", "P_motor": "W",
    "H": "kg m^2/s", "r_com": "m", "v_com": "m/s", "body_position": "m", "tether_position": "m",
    "theta_dot": "rad/s", "e": "rad", "ec": "rad/s", "u_ctrl": "m", "s": "rad/s", "V": "rad^2/s^2",
    "V_dot": "rad^2/s^3", "reel_rate": "m/s", "W_reel": "J",
    "E_grav_J2": "J", "P_drag": "W", "W_drag": "J", "drag_force_max": "N", "density_com": "kg/m^3",
}
# Families of observables named by body: prefix → unit.
UNIT_PREFIXES = {"axial_": "m", "torsion_": "rad", "pendular_": "rad", "eps_": "J/kg", "h_": "m^2/s"}


def unit_of(name: str) -> str | None:
    if name in UNITS:
        return UNITS[name]
    return next((u for prefix, u in UNIT_PREFIXES.items() if name.startswith(prefix)), None)


class Results:
    """Results of one run. ``results.ds`` is the xarray Dataset; ``results["psi"]`` a DataArray."""

    def __init__(self, ds: xr.Dataset):
        self.ds = ds

    # -- construction --------------------------------------------------------------------------------
    @classmethod
    def from_arrays(cls, scene: Scene, t: np.ndarray, scalars: dict, t_pose: np.ndarray, poses: dict,
                    attrs: dict) -> "Results":
        ds = static_dataset(scene)
        ds = ds.assign_coords(t=("t", t, {"units": "s"}), t_pose=("t_pose", t_pose, {"units": "s"}))
        variables = {}      # added in one merge: one ds[name] = ... each re-aligns the whole Dataset
        for name, values in scalars.items():
            dims = ("t",) if values.ndim == 1 else ("t", "xyz")
            variables[name] = (dims, values, {"units": unit_of(name)} if unit_of(name) else {})
        for name, values in poses.items():
            second = {"body_position": "body", "body_quaternion": "body", "tether_position": "tether_point"}[name]
            last = "wxyz" if name == "body_quaternion" else "xyz"
            variables[name] = (("t_pose", second, last), values, {"units": unit_of(name)} if unit_of(name) else {})
        ds = ds.assign(variables)
        ds.attrs.update(attrs)
        return cls(ds)

    # -- access ----------------------------------------------------------------------------------------
    def __getitem__(self, name: str) -> xr.DataArray:
        return self.ds[name]

    def __contains__(self, name: str) -> bool:
        return name in self.ds

    @property
    def model(self) -> str:
        return self.ds.attrs["model"]

    @property
    def params(self) -> Parameters:
        return Parameters.from_toml_string(self.ds.attrs["parameters_toml"])

    @property
    def t(self) -> np.ndarray:
        return self.ds["t"].values

    @property
    def orbits(self) -> np.ndarray:
        """Time in orbits, Tn = t/T."""
        return self.t / self.ds.attrs["orbital_period_s"]

    def to_pandas(self):
        """The scalar time series (dimension ``t`` only) as a pandas DataFrame indexed by t."""
        names = [n for n, v in self.ds.data_vars.items() if v.dims == ("t",)]
        return self.ds[names].to_dataframe()

    # -- files -----------------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write compressed NetCDF atomically (:func:`mmet_mb.files.atomic_write`)."""
        encoding = {name: {"zlib": True, "complevel": 4} for name, v in self.ds.data_vars.items()
                    if v.dtype.kind == "f"}
        return atomic_write(path, lambda tmp: self.ds.to_netcdf(tmp, engine=NETCDF_ENGINE, encoding=encoding))

    @classmethod
    def load(cls, path: str | Path) -> "Results":
        path = Path(path)
        if path.is_dir():
            raise ResultsFileError(f"results file {path} is a directory; give a results file such as run.nc")
        if not path.is_file():
            raise ResultsFileError(f"results file {path} does not exist")
        try:
            ds = xr.load_dataset(path, engine=NETCDF_ENGINE)
        except Exception as err:  # any decoder error means: not a NetCDF file we can read
            raise ResultsFileError(f"results file {path} is not a readable NetCDF file ({type(err).__name__})") from None
        missing = [k for k in ("model", "parameters_toml", "orbital_period_s") if k not in ds.attrs]
        if missing or "t" not in ds.coords:
            what = ", ".join(missing) if missing else "the time coordinate t"
            raise ResultsFileError(f"results file {path} is not an mmet_mb results file (missing {what})")
        return cls(ds)

    def __repr__(self) -> str:
        return (f"<Results model={self.model} samples={self.ds.sizes.get('t', 0)} "
                f"Tn={self.orbits[-1]:.4g}>")
