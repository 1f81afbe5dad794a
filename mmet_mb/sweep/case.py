"""One case of a sweep, as a worker runs it: the picklable task, the run, its file, and reuse of a finished file."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import MmetError, SimulationDiverged
from .spec import SweepSpec, case_parameters

CASE_KEY_ATTR = "sweep_case_key"        # JSON {model, orbits, overrides}: what makes a case file reusable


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
    ``interrupted``/``stopped``/``overstressed`` (as the results' status) or ``failed`` (any other exception).
    """
    from ..models import build
    from ..simulation import simulate   # looked up at call time (tests replace it)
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

