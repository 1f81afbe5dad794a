"""``run_sweep``: the cases not yet finished in the output folder on a backend, then the gathered files."""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import ParameterError
from ..progress import progress_bar
from .backends import BACKENDS, execute
from .case import make_tasks, reusable_wall_s
from .gather import SweepOutcome, gather
from .spec import SweepSpec, load_sweep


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
    bar = progress_bar(len(tasks), progress=progress, unit="case", desc=f"sweep {spec.name}",
                       initial=len(tasks) - len(pending))
    interrupted = False
    try:
        failed = 0
        for row in execute(pending, backend, address, workers):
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
