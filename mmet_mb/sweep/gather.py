"""Gathering a sweep: the case files into ``sweep.nc`` (one t grid, a ``case`` dimension) and ``summary.csv``."""

from __future__ import annotations

import datetime as _dt
import json
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..files import atomic_write
from .case import case_path, one_line
from .spec import SweepSpec


@dataclass
class SweepOutcome:
    """What :func:`run_sweep` produced. ``summary`` is the summary.csv table as a pandas DataFrame."""

    name: str
    out_dir: Path
    sweep_path: Path
    summary_path: Path
    summary: Any

    @property
    def failed(self):
        """The rows of cases that did not complete."""
        return self.summary[self.summary["status"] != "complete"]

    @property
    def n_reused(self) -> int:
        return int(self.summary["reused"].sum())


def gather(spec: SweepSpec, out_dir: str | Path, rows: list[dict[str, Any]]) -> SweepOutcome:
    """Write ``sweep.nc`` and ``summary.csv`` (both atomically) from the case files and the per-case rows.

    A finished case whose file cannot be read becomes a failed row. ``rows[i]`` gains ``t_end_s``.
    """
    import pandas as pd
    out_dir = Path(out_dir)
    opened = _open_finished(out_dir, rows)
    try:
        reference, t_ref, included = _reference_grid(opened)
        metrics = [_metrics_and_end_time(opened[i], row) if i in opened else {} for i, row in enumerate(rows)]
        sweep_path = out_dir / "sweep.nc"
        _write_combined(sweep_path, spec, opened, rows, metrics, reference, t_ref, included)
    finally:
        for ds in opened.values():
            ds.close()
    summary = pd.DataFrame(_summary_records(spec, rows, metrics, included))
    summary_path = out_dir / "summary.csv"
    atomic_write(summary_path, lambda tmp: summary.to_csv(tmp, index=False))
    return SweepOutcome(spec.name, out_dir, sweep_path, summary_path, summary)


def _open_finished(out_dir: Path, rows: list[dict]) -> dict:
    """The finished cases' files, opened lazily (dask chunks); an unreadable one turns its row failed."""
    import xarray as xr
    from ..results import NETCDF_ENGINE
    opened = {}
    for i, row in enumerate(rows):
        if row["status"] != "complete":
            continue
        try:
            opened[i] = xr.open_dataset(case_path(out_dir, i), engine=NETCDF_ENGINE, chunks={})
        except Exception as err:   # noqa: BLE001
            row.update(status="failed", message=f"cannot read the case file: {one_line(err)}")
    return opened


def _reference_grid(opened: dict) -> tuple[int | None, np.ndarray, list[int]]:
    """(reference case, its t grid, the cases on that grid): the grid most finished cases share, the
    lowest case number on a tie."""
    grids = {i: ds["t"].values for i, ds in opened.items()}
    counts = Counter(grids[i].tobytes() for i in grids)
    reference = min((i for i in grids if counts[grids[i].tobytes()] == max(counts.values())), default=None)
    t_ref = grids[reference] if reference is not None else np.zeros(0)
    return reference, t_ref, [i for i in opened if np.array_equal(grids[i], t_ref)]


def _metrics_and_end_time(ds, row: dict) -> dict[str, float]:
    """The run's metrics (:mod:`mmet_mb.metrics`) from its scalar series; records its end time in ``row``."""
    from ..metrics import run_metrics
    scalars = ds[[k for k, v in ds.data_vars.items() if v.dims == ("t",)] +
                 [k for k in ("r_com", "v_com") if k in ds]].load()
    row["t_end_s"] = float(scalars["t"].values[-1]) if scalars.sizes["t"] else math.nan
    return run_metrics(scalars)


def _metric_names(metrics: list[dict]) -> list[str]:
    from ..metrics import METRICS
    return [m for m in METRICS if any(m in d for d in metrics)]


def _write_combined(path: Path, spec: SweepSpec, opened: dict, rows: list[dict], metrics: list[dict],
                    reference: int | None, t_ref: np.ndarray, included: list[int]) -> None:
    """sweep.nc: every scalar series of the cases on the reference grid as (case, t), NaN rows for the
    others, and per case its status, wall time, orbital period and metrics."""
    import dask
    import dask.array as da
    import xarray as xr
    from ..metrics import METRICS
    from ..results import NETCDF_ENGINE, versions
    n = len(spec.cases)
    names: list[str] = []
    var_attrs: dict[str, dict] = {}
    for i in included:
        for name, v in opened[i].data_vars.items():
            if v.dims == ("t",) and v.dtype.kind in "fiu" and name not in var_attrs:
                names.append(name)
                var_attrs[name] = dict(v.attrs)
    blank = da.full(len(t_ref), np.nan, chunks=max(1, len(t_ref)))
    data_vars = {}
    for name in names:
        stacked = da.stack([opened[i][name].data.astype(float) if i in included and name in opened[i] else blank
                            for i in range(n)]) if n else da.zeros((0, len(t_ref)))
        data_vars[name] = (("case", "t"), stacked.rechunk((1, max(1, len(t_ref)))), var_attrs[name])
    data_vars["status"] = ("case", np.array([r["status"] for r in rows], dtype=object))
    data_vars["wall_s"] = ("case", np.array([r.get("wall_s", math.nan) for r in rows], float), {"units": "s"})
    data_vars["orbital_period_s"] = ("case", np.array([float(opened[i].attrs["orbital_period_s"]) if i in opened
                                                       else math.nan for i in range(n)]), {"units": "s"})
    for m in _metric_names(metrics):
        unit, doc = METRICS[m]
        data_vars[m] = ("case", np.array([d.get(m, math.nan) for d in metrics], float),
                        {"units": unit, "long_name": doc})
    coords = {"case": ("case", np.arange(n)), "t": ("t", t_ref, {"units": "s"})}
    for key in spec.swept:
        coords[key] = ("case", _coordinate([spec.value(i, key) for i in range(n)]))
    combined = xr.Dataset(data_vars, coords=coords)
    combined.attrs.update(
        sweep_name=spec.name, model=spec.model, orbits=spec.orbits, sweep_toml=spec.to_toml(),
        t_reference_case=-1 if reference is None else int(reference),
        note=("time series of cases that failed or whose t grid differs from case t_reference_case's "
              "are NaN; each case's own file is out_dir/cases/case_NNNN.nc"),
        created_utc=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), **versions())
    encoding = {name: {"zlib": True, "complevel": 4, "chunksizes": (1, max(1, len(t_ref)))}
                for name in names if n and len(t_ref)}
    with dask.config.set(scheduler="synchronous"):   # read the case files here, never on a cluster
        atomic_write(path, lambda tmp: combined.to_netcdf(tmp, engine=NETCDF_ENGINE, encoding=encoding))


def _summary_records(spec: SweepSpec, rows: list[dict], metrics: list[dict], included: list[int]) -> list[dict]:
    """summary.csv's rows: swept values (lists as JSON), status, message, times, reuse, metrics."""
    metric_names = _metric_names(metrics)
    table = []
    for i, (row, m) in enumerate(zip(rows, metrics)):
        record = {"case": i}
        for key in spec.swept:
            value = spec.value(i, key)
            record[key] = json.dumps(value) if isinstance(value, list) else value
        record.update(status=row["status"], message=row.get("message", ""), wall_s=row.get("wall_s", math.nan),
                      t_end_s=row.get("t_end_s", math.nan), reused=bool(row.get("reused", False)),
                      in_sweep_nc=i in included)
        record.update({name: m.get(name, math.nan) for name in metric_names})
        table.append(record)
    return table


def _coordinate(values: list) -> np.ndarray:
    """A case coordinate: numbers and booleans as themselves, text as text, lists as JSON text."""
    if any(isinstance(v, list) for v in values):
        return np.array([json.dumps(v) for v in values], dtype=object)
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=object)
    return np.array(values)


def summary_lines(outcome: SweepOutcome) -> Iterable[str]:
    """Human-readable lines about a finished sweep (the CLI prints them): a headline, then each failed case."""
    s = outcome.summary
    n_failed = len(outcome.failed)
    yield (f"sweep {outcome.name}: {len(s)} cases, {len(s) - n_failed - outcome.n_reused} run, "
           f"{outcome.n_reused} reused, {n_failed} failed → {outcome.sweep_path}, {outcome.summary_path}")
    for _, row in outcome.failed.iterrows():
        yield f"  case {row['case']}: {row['status']}: {row['message']}"
