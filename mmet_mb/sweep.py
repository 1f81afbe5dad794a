"""Parameter sweeps: many separate simulations of one model, gathered into one NetCDF and a summary table.

A sweep file (TOML)::

    [sweep]
    model = "dumbbell_mmet"
    orbits = 0.5                    # Tn of every case (default 4.01)
    name = "torque"                 # default output folder (default: the file's stem)

    [base]                          # overrides for every case, any section of Parameters
    tether.length_m = 20000.0

    [grid]                          # the cartesian product of these lists, last key fastest
    "motor.torque_Nm" = [5e4, 1e5, 2e5]

or, instead of ``[grid]``, a list of cases, each a table of ``section.key = value``::

    [[cases]]
    motor.torque_Nm = 5e4
    [[cases]]
    motor.torque_Nm = 2e5
    tether.length_m = 30000.0

Everything is checked when the file is read (:func:`load_sweep`): table and key names, list values, the
model, Tn, and every case's parameters (ranges and consistency, as :func:`mmet_mb.parameters.validate`),
each with a one-line :class:`ParameterError` naming the key. The workers trust a parsed :class:`SweepSpec`.

:func:`run_sweep` runs each case as its own simulation (:func:`run_case`, a top-level function any process
can unpickle) on a backend:

* ``"local"`` (default): a ``ProcessPoolExecutor`` of spawned processes, one per core unless ``workers``;
* ``"dask"``: the workers of an existing ``dask.distributed`` cluster at ``address`` (``tcp://host:port``).
  The workers need mmet_mb installed and ``out_dir`` on a filesystem they share with this process;
* ``"serial"``: a loop in this process (debugging, and the baseline of ``bench/bench_sweep.py``).

The local pool spawns fresh interpreters, so a script calling :func:`run_sweep` needs the usual
``if __name__ == "__main__":`` guard. Each process pays its imports (≈1 s) once; see BENCHMARKS.md.

Output folder::

    out_dir/cases/case_0000.nc       one Results file per finished case (atomic), its overrides in the attrs
    out_dir/cases/case_0003.partial.nc  the samples of a case that diverged (or was stopped), for diagnosis
    out_dir/sweep.nc                 the scalar time series (dims ("t",)) of all cases on a "case" dimension
    out_dir/summary.csv              one row per case: swept parameters, status, message, wall time, metrics

A failed case (any exception in the worker, :class:`SimulationDiverged` included, or a lost worker) gets its
status and a one-line message in the summary and does not stop the others. Rerunning the same sweep into the
same folder reuses every case file whose model, Tn and overrides are the same and whose run completed; the
rest run again.

``sweep.nc``: coordinate ``case`` (0 … n−1), one ``case`` coordinate per swept parameter (its value in that
case; lists as JSON text), ``t`` of the reference case (the t grid shared by most finished cases, the
lowest-numbered on a tie; attribute ``t_reference_case``), each scalar time series as (case, t), and per case
``status``, ``wall_s``, ``orbital_period_s`` and the metrics of :mod:`mmet_mb.metrics`. A case that failed,
or whose t grid differs from the reference one (a swept orbit or sampling parameter changes the period or
the samples), has NaN rows there (``in_sweep_nc`` = False in the summary); its own case file holds its series.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import functools
import itertools
import json
import math
import os
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import numpy as np

from .errors import MmetError, ParameterError, SimulationDiverged
from .parameters import Parameters, read_toml, set_parameter, validate

BACKENDS = ("local", "dask", "serial")
MAX_CASES = 100_000
CASE_KEY_ATTR = "sweep_case_key"        # JSON {model, orbits, overrides}: what makes a case file reusable
TABLES = ("sweep", "base", "grid", "cases")
SWEEP_KEYS = ("model", "orbits", "name")
SECTIONS = tuple(f.name for f in dataclasses.fields(Parameters))


# -- the sweep specification ------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep. ``cases[i]`` holds case i's own overrides (coerced to the parameter types)."""

    model: str
    orbits: float
    name: str
    base: dict[str, Any] = field(default_factory=dict)
    cases: tuple[dict[str, Any], ...] = ()
    grid: dict[str, list] | None = None      # the [grid] the cases came from, None for [[cases]]

    @property
    def swept(self) -> list[str]:
        """The parameters that vary between cases: the grid's keys, or every key any case sets."""
        if self.grid is not None:
            return list(self.grid)
        return list(dict.fromkeys(k for case in self.cases for k in case))

    def overrides(self, index: int) -> dict[str, Any]:
        """Every override of case ``index``: the base, then the case's own."""
        return {**self.base, **self.cases[index]}

    def value(self, index: int, key: str):
        """The value ``section.key`` has in case ``index`` (its override, else the default)."""
        merged = self.overrides(index)
        return merged[key] if key in merged else _default(key)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"sweep": {"model": self.model, "orbits": self.orbits, "name": self.name}}
        if self.base:
            out["base"] = dict(self.base)
        if self.grid is not None:
            out["grid"] = {k: list(v) for k, v in self.grid.items()}
        else:
            out["cases"] = [dict(c) for c in self.cases]
        return out

    def to_toml(self) -> str:
        import tomli_w
        return tomli_w.dumps(self.to_dict())


@functools.lru_cache(maxsize=1)
def _defaults() -> Parameters:
    return Parameters()


def _default(key: str):
    section, _, name = key.partition(".")
    value = getattr(getattr(_defaults(), section), name)
    return list(value) if isinstance(value, list) else value


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (TOML); the output folder name defaults to the file's stem."""
    path = Path(path)
    return parse_sweep(read_toml(path, "sweep file"), default_name=path.stem)


def parse_sweep(data: dict[str, Any], *, default_name: str = "sweep") -> SweepSpec:
    """Validate a sweep given as the dict a TOML sweep file parses to (see the module docstring)."""
    from .builders import MODELS
    for table in data:
        if table not in TABLES:
            raise ParameterError(f"unknown table [{table}] in the sweep file; "
                                 "allowed: [sweep], [base], [grid], [[cases]]")
    head = data.get("sweep")
    if not isinstance(head, dict):
        raise ParameterError("the sweep file has no [sweep] table (model = \"...\", orbits = ...)")
    for key in head:
        if key not in SWEEP_KEYS:
            raise ParameterError(f"unknown key [sweep] {key}; allowed: {', '.join(SWEEP_KEYS)}")
    model = head.get("model")
    if model is None:
        raise ParameterError(f"[sweep] model is missing; choose one of: {', '.join(MODELS)}")
    if model not in MODELS:
        raise ParameterError(f"[sweep] model = {model!r} is unknown; choose one of: {', '.join(MODELS)}")
    orbits = head.get("orbits", 4.01)
    if isinstance(orbits, bool) or not isinstance(orbits, (int, float)):
        raise ParameterError(f"[sweep] orbits = {orbits!r} is not a number")
    if not (math.isfinite(orbits) and 0 < orbits <= 1e5):
        raise ParameterError(f"[sweep] orbits = {orbits!r} is outside the allowed range (0, 1e5]")
    name = head.get("name", default_name)
    if not isinstance(name, str) or not name.strip() or "/" in name or "\\" in name or name in (".", ".."):
        raise ParameterError(f"[sweep] name = {name!r} must be a folder name (no path separators)")

    base = _coerce_table(_flatten(data.get("base", {}), "[base]"), "[base]")
    grid = None
    if "grid" in data and "cases" in data:
        raise ParameterError("the sweep file has both [grid] and [[cases]]; give one of them")
    if "grid" in data:
        raw = _flatten(data["grid"], "[grid]")
        if not raw:
            raise ParameterError("[grid] is empty; give at least one parameter and its values, "
                                 'e.g. "motor.torque_Nm" = [5e4, 1e5]')
        for key, values in raw.items():
            if not isinstance(values, list):
                raise ParameterError(f"[grid] {key} = {values!r} must be a list of values, e.g. [{values!r}]")
            if not values:
                raise ParameterError(f"[grid] {key} is an empty list; give at least one value")
        size = math.prod(len(v) for v in raw.values())
        if size > MAX_CASES:
            raise ParameterError(f"[grid] makes {size} cases; at most {MAX_CASES} are allowed")
        grid = {key: [_coerce_one(key, v, "[grid]") for v in values] for key, values in raw.items()}
        cases = tuple(dict(zip(grid, combo)) for combo in itertools.product(*grid.values()))
    elif "cases" in data:
        raw_cases = data["cases"]
        if not isinstance(raw_cases, list) or not all(isinstance(c, dict) for c in raw_cases):
            raise ParameterError("cases must be an array of tables: write each case as [[cases]] followed by "
                                 "its section.key = value lines")
        if not raw_cases:
            raise ParameterError("[[cases]] is empty; give at least one case")
        if len(raw_cases) > MAX_CASES:
            raise ParameterError(f"[[cases]] has {len(raw_cases)} cases; at most {MAX_CASES} are allowed")
        cases = tuple(_coerce_table(_flatten(c, f"[[cases]] #{i}"), f"[[cases]] #{i}")
                      for i, c in enumerate(raw_cases))
    else:
        raise ParameterError("the sweep file needs a [grid] table or [[cases]] tables naming the swept parameters")

    spec = SweepSpec(model=model, orbits=float(orbits), name=name.strip(), base=base, cases=cases, grid=grid)
    for i in range(len(spec.cases)):
        try:
            case_parameters(spec.overrides(i))
        except ParameterError as err:
            raise ParameterError(f"sweep case {i} ({describe_case(spec.cases[i])}): {err}") from None
    return spec


def _flatten(table, where: str) -> dict[str, Any]:
    """``{"tether": {"length_m": 1}, "motor.torque_Nm": 2}`` → ``{"tether.length_m": 1, "motor.torque_Nm": 2}``."""
    if not isinstance(table, dict):
        raise ParameterError(f"{where} must be a table of section.key = value entries")
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            if "." in key or key not in SECTIONS:
                raise ParameterError(f"{where} unknown parameter section {key!r}; sections: {', '.join(SECTIONS)}")
            for sub, v in value.items():
                if isinstance(v, dict):
                    raise ParameterError(f"{where} {key}.{sub} is a table; parameters are section.key = value")
                flat[f"{key}.{sub}"] = v
        elif "." not in key:
            raise ParameterError(f"{where} {key} = {value!r}: write parameters as section.key, "
                                 f"sections: {', '.join(SECTIONS)}")
        else:
            flat[key] = value
    return flat


def _coerce_one(key: str, value, where: str):
    """The value as the parameter's type (checks the key exists), with a one-line error naming the table."""
    scratch = Parameters()
    try:
        set_parameter(scratch, key, value, validate_now=False)
    except ParameterError as err:
        raise ParameterError(f"{where} {err}") from None
    section, _, name = key.partition(".")
    return getattr(getattr(scratch, section), name)


def _coerce_table(flat: dict[str, Any], where: str) -> dict[str, Any]:
    return {key: _coerce_one(key, value, where) for key, value in flat.items()}


def case_parameters(overrides: dict[str, Any]) -> Parameters:
    """Parameters with ``section.key`` overrides applied to the defaults, validated."""
    params = Parameters()
    for key, value in overrides.items():
        set_parameter(params, key, value, validate_now=False)
    return validate(params)


def describe_case(case: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v!r}" for k, v in case.items()) or "base"


# -- one case, in a worker ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CaseTask:
    """Everything a worker needs for one case (picklable; paths absolute)."""

    index: int
    model: str
    orbits: float
    overrides: dict[str, Any]       # base + the case's own
    case_overrides: dict[str, Any]  # the case's own (recorded in the file)
    key: str                        # CASE_KEY_ATTR value
    path: str                       # out_dir/cases/case_NNNN.nc
    sweep_name: str

    @property
    def partial_path(self) -> str:
        return str(Path(self.path).with_suffix(".partial.nc"))


def case_key(model: str, orbits: float, overrides: dict[str, Any]) -> str:
    return json.dumps({"model": model, "orbits": orbits, "overrides": overrides}, sort_keys=True)


def case_path(out_dir: Path, index: int) -> Path:
    return out_dir / "cases" / f"case_{index:04d}.nc"


def make_tasks(spec: SweepSpec, out_dir: str | Path) -> list[CaseTask]:
    out_dir = Path(out_dir).resolve()
    tasks = []
    for i, case in enumerate(spec.cases):
        overrides = spec.overrides(i)
        tasks.append(CaseTask(i, spec.model, spec.orbits, overrides, dict(case),
                              case_key(spec.model, spec.orbits, overrides), str(case_path(out_dir, i)), spec.name))
    return tasks


def run_case(task: CaseTask) -> dict[str, Any]:
    """Build, simulate (no progress bar) and save one case; never raises for the case's own failure.

    Returns ``{"index", "status", "message", "wall_s", "t_end_s"}``; status is ``complete``, ``diverged``,
    ``interrupted``/``stopped`` (as the results' status) or ``failed`` (any other exception).
    """
    from .builders import build
    from .simulation import simulate
    start = time.perf_counter()
    results, message = None, ""
    try:
        results = simulate(build(task.model, case_parameters(task.overrides)), task.orbits, progress=False)
        status = results.ds.attrs.get("status", "complete")
        message = "" if status == "complete" else str(results.ds.attrs.get("status_reason", status))
    except SimulationDiverged as err:
        results, status, message = err.partial, "diverged", one_line(err)
    except Exception as err:   # noqa: BLE001 — a case's failure is data for the summary, not a crash
        status, message = "failed", one_line(err)
    wall_s = time.perf_counter() - start
    row = {"index": task.index, "status": status, "message": message, "wall_s": wall_s, "t_end_s": math.nan}
    try:
        # Files of an earlier run of this case number (maybe other overrides) must not survive this outcome;
        # a complete file is replaced atomically by the new one instead.
        for stale in [task.partial_path] + ([] if status == "complete" else [task.path]):
            Path(stale).unlink(missing_ok=True)
        if results is not None and results.ds.sizes.get("t", 0):
            row["t_end_s"] = float(results.t[-1])
            results.ds.attrs.update({
                CASE_KEY_ATTR: task.key, "sweep_name": task.sweep_name, "sweep_case": task.index,
                "sweep_overrides": json.dumps(task.case_overrides, sort_keys=True), "sweep_wall_s": wall_s})
            results.save(task.path if status == "complete" else task.partial_path)
    except Exception as err:   # noqa: BLE001
        row.update(status="failed", message=f"cannot write the case file: {one_line(err)}")
    return row


def one_line(err: BaseException, limit: int = 300) -> str:
    text = (str(err).strip().splitlines() or [""])[0]
    if not isinstance(err, MmetError):
        text = f"{type(err).__name__}: {text}" if text else type(err).__name__
    return text if len(text) <= limit else text[:limit - 1] + "…"


def reusable_wall_s(task: CaseTask) -> float | None:
    """The recorded wall time if the case file exists, completed, and has the task's key; else None."""
    path = Path(task.path)
    if not path.is_file():
        return None
    import netCDF4
    try:
        with netCDF4.Dataset(path) as nc:
            attrs = {k: nc.getncattr(k) for k in (CASE_KEY_ATTR, "status", "sweep_wall_s") if k in nc.ncattrs()}
    except Exception:   # noqa: BLE001 — unreadable: run the case again
        return None
    if attrs.get(CASE_KEY_ATTR) != task.key or attrs.get("status") != "complete":
        return None
    return float(attrs.get("sweep_wall_s", math.nan))


# -- running --------------------------------------------------------------------------------------------------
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


def run_sweep(spec: SweepSpec | str | Path, out_dir: str | Path, backend: str = "local", address: str | None = None,
              workers: int | None = None, progress: bool | None = None) -> SweepOutcome:
    """Run every case not already finished in ``out_dir``, then write ``sweep.nc`` and ``summary.csv``.

    ``spec``: a :class:`SweepSpec` or a sweep file. ``backend``: ``local`` (processes, ``workers`` of them,
    default one per core), ``dask`` (the cluster whose scheduler is at ``address``) or ``serial``.
    ``progress``: a tqdm bar over cases (default: when stderr is a terminal). On Ctrl-C the finished cases
    are still gathered (the rest have status ``not run``) and KeyboardInterrupt is re-raised; the local pool's
    workers are stopped, while cases already running on a Dask cluster finish there (a rerun reuses them).
    """
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    if backend not in BACKENDS:
        raise ParameterError(f"backend = {backend!r} is unknown; choose one of: {', '.join(BACKENDS)}")
    if backend == "dask" and not address:
        raise ParameterError("the dask backend needs the scheduler's address, e.g. tcp://127.0.0.1:8786")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError(f"workers = {workers!r} must be a whole number ≥ 1")
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ParameterError(f"sweep output {out_dir} exists and is not a folder")
    (out_dir / "cases").mkdir(parents=True, exist_ok=True)

    tasks = make_tasks(spec, out_dir)
    rows: dict[int, dict[str, Any]] = {}
    pending = []
    for task in tasks:
        wall = reusable_wall_s(task)
        if wall is None:
            pending.append(task)
        else:
            rows[task.index] = {"index": task.index, "status": "complete", "message": "", "wall_s": wall,
                                "reused": True}
    bar = _progress_bar(len(tasks), len(tasks) - len(pending), progress, spec.name)
    interrupted = False
    try:
        failed = 0
        for row in _execute(pending, backend, address, workers):
            rows[row["index"]] = {**row, "reused": False}
            failed += row["status"] != "complete"
            if bar is not None:
                bar.update(1)
                if failed:
                    bar.set_postfix(failed=failed)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    for task in tasks:
        rows.setdefault(task.index, {"index": task.index, "status": "not run", "wall_s": math.nan, "reused": False,
                                     "message": "the sweep was interrupted before this case finished"})
    outcome = gather(spec, out_dir, [rows[i] for i in range(len(tasks))])
    if interrupted:
        raise KeyboardInterrupt
    return outcome


def _execute(tasks: list[CaseTask], backend: str, address: str | None, workers: int | None) -> Iterator[dict]:
    if not tasks:
        return iter(())
    if backend == "serial":
        return (run_case(task) for task in tasks)
    if backend == "local":
        return _run_local(tasks, workers)
    return _run_dask(tasks, address)


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (it stops the pool), not a traceback per worker."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_local(tasks: list[CaseTask], workers: int | None) -> Iterator[dict]:
    import concurrent.futures as cf
    import multiprocessing
    n = min(workers or os.cpu_count() or 1, len(tasks))
    pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_ignore_sigint)
    futures = {pool.submit(run_case, task): task for task in tasks}
    finished = False
    try:
        for future in cf.as_completed(futures):
            yield _row_of(future.result, futures[future])
        finished = True
    finally:
        # Interrupted (Ctrl-C, or the consumer stopped): stop the worker processes this pool started; they
        # ignore SIGINT, and queued cases would otherwise run to the end. (shutdown() forgets _processes.)
        processes = [] if finished else list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=finished, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=10)


def _run_dask(tasks: list[CaseTask], address: str) -> Iterator[dict]:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise MmetError("the dask backend needs dask.distributed: pip install 'dask[distributed]'") from None
    try:
        client = Client(address, timeout="10s", set_as_default=False)
    except Exception as err:   # noqa: BLE001 — bad address, refused, timed out: one line for the user
        raise MmetError(f"cannot reach the Dask scheduler at {address}: {one_line(err)}") from None
    futures = []
    try:
        futures = [client.submit(run_case, task, pure=False) for task in tasks]
        by_key = {f.key: task for f, task in zip(futures, tasks)}
        for future in as_completed(futures, loop=client.loop):
            task = by_key[future.key]
            row = _row_of(future.result, task)
            if row["status"] == "complete" and not Path(task.path).is_file():
                row.update(status="failed", message=f"the worker wrote {task.path} but it is not visible here: "
                                                    "put the sweep folder on a filesystem shared with the workers")
            yield row
    finally:
        if futures:
            client.cancel(futures)
        client.close()


def _row_of(result: Callable[[], dict], task: CaseTask) -> dict:
    """A worker's row, or a failure row when the worker itself was lost (crash, killed, pickling)."""
    try:
        return result()
    except Exception as err:   # noqa: BLE001
        return {"index": task.index, "status": "failed", "message": f"the worker was lost: {one_line(err)}",
                "wall_s": math.nan, "t_end_s": math.nan}


def _progress_bar(total: int, done: int, progress: bool | None, name: str):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm
    return tqdm(total=total, initial=done, unit="case", desc=f"sweep {name}")


# -- gathering ------------------------------------------------------------------------------------------------
def gather(spec: SweepSpec, out_dir: str | Path, rows: list[dict[str, Any]]) -> SweepOutcome:
    """Write ``sweep.nc`` and ``summary.csv`` (both atomically) from the case files and the per-case rows."""
    import dask
    import dask.array as da
    import pandas as pd
    import xarray as xr
    from .metrics import METRICS, run_metrics
    from .results import NETCDF_ENGINE, versions

    out_dir = Path(out_dir)
    n = len(spec.cases)
    opened: dict[int, xr.Dataset] = {}
    try:
        for i, row in enumerate(rows):
            if row["status"] != "complete":
                continue
            try:
                opened[i] = xr.open_dataset(case_path(out_dir, i), engine=NETCDF_ENGINE, chunks={})
            except Exception as err:   # noqa: BLE001
                row.update(status="failed", message=f"cannot read the case file: {one_line(err)}")

        # The reference t grid: the one most finished cases share (the lowest case number on a tie).
        grids = {i: ds["t"].values for i, ds in opened.items()}
        counts = Counter(grids[i].tobytes() for i in grids)
        reference = min((i for i in grids if counts[grids[i].tobytes()] == max(counts.values())), default=None)
        t_ref = grids[reference] if reference is not None else np.zeros(0)
        included = [i for i in opened if np.array_equal(grids[i], t_ref)]

        names: list[str] = []
        var_attrs: dict[str, dict] = {}
        for i in included:
            for name, v in opened[i].data_vars.items():
                if v.dims == ("t",) and v.dtype.kind in "fiu" and name not in var_attrs:
                    names.append(name)
                    var_attrs[name] = dict(v.attrs)

        metrics: list[dict[str, float]] = []
        for i, row in enumerate(rows):
            if i in opened:
                ds = opened[i]
                scalars = ds[[k for k, v in ds.data_vars.items() if v.dims == ("t",)] +
                             [k for k in ("r_com", "v_com") if k in ds]].load()
                metrics.append(run_metrics(scalars))
                row["t_end_s"] = float(scalars["t"].values[-1]) if scalars.sizes["t"] else math.nan
            else:
                metrics.append({})
        metric_names = [m for m in METRICS if any(m in d for d in metrics)]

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
        for m in metric_names:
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
        sweep_path = out_dir / "sweep.nc"
        with dask.config.set(scheduler="synchronous"):   # read the case files here, never on a cluster
            _atomic_write(sweep_path, lambda tmp: combined.to_netcdf(tmp, engine=NETCDF_ENGINE, encoding=encoding))
    finally:
        for ds in opened.values():
            ds.close()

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
    summary = pd.DataFrame(table)
    summary_path = out_dir / "summary.csv"
    _atomic_write(summary_path, lambda tmp: summary.to_csv(tmp, index=False))
    return SweepOutcome(spec.name, out_dir, sweep_path, summary_path, summary)


def _coordinate(values: list) -> np.ndarray:
    """A case coordinate: numbers and booleans as themselves, text as text, lists as JSON text."""
    if any(isinstance(v, list) for v in values):
        return np.array([json.dumps(v) for v in values], dtype=object)
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=object)
    return np.array(values)


def _atomic_write(path: Path, write: Callable[[str], Any]) -> None:
    """``write(tmp)`` to a temporary file in the same folder, then rename it over ``path``."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def summary_lines(outcome: SweepOutcome) -> Iterable[str]:
    """Human-readable lines about a finished sweep (the CLI prints them): a headline, then each failed case."""
    s = outcome.summary
    n_failed = len(outcome.failed)
    yield (f"sweep {outcome.name}: {len(s)} cases, {len(s) - n_failed - outcome.n_reused} run, "
           f"{outcome.n_reused} reused, {n_failed} failed → {outcome.sweep_path}, {outcome.summary_path}")
    for _, row in outcome.failed.iterrows():
        yield f"  case {row['case']}: {row['status']}: {row['message']}"
