"""Where the cases run: ``serial`` (this process), ``local`` (a pool of spawned processes), ``dask`` (a cluster).

Each backend yields one summary row per case as the cases finish, a lost worker's case as a failed row.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Callable, Iterator

from ..errors import MmetError
from .case import CaseTask, one_line, run_case

BACKENDS = ("local", "dask", "serial")


def execute(tasks: list[CaseTask], backend: str, address: str | None, workers: int | None) -> Iterator[dict]:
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
    others = set(multiprocessing.active_children())     # child processes that are not this pool's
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
        # ignore SIGINT, and running cases would otherwise go on to the end. The pool's workers are the
        # children started since it was made (multiprocessing.active_children, the public list).
        workers_started = [] if finished else [p for p in multiprocessing.active_children() if p not in others]
        pool.shutdown(wait=finished, cancel_futures=True)
        for process in workers_started:
            process.terminate()
        for process in workers_started:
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

