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

from .backends import BACKENDS
from .case import CASE_KEY_ATTR, CaseTask, case_key, case_path, make_tasks, one_line, reusable_wall_s, run_case
from .gather import SweepOutcome, gather, summary_lines
from .run import run_sweep
from .spec import MAX_CASES, SweepSpec, case_parameters, describe_case, load_sweep, parse_sweep

__all__ = ["BACKENDS", "CASE_KEY_ATTR", "MAX_CASES", "CaseTask", "SweepOutcome", "SweepSpec", "case_key", "case_parameters",
           "case_path", "describe_case", "gather", "load_sweep", "make_tasks", "one_line", "parse_sweep",
           "reusable_wall_s", "run_case", "run_sweep", "summary_lines"]
