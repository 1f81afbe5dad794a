"""``simulate(scene, orbits)``: fixed-step integration in chunks, sampling, divergence checks, results.

Solver: explicit Runge–Kutta RK44 at a fixed step (Exudyn ``DynamicSolverType.RK44``) for every model,
with the scene's ``solver_options`` on top (e.g. the linear solver). It is 4th order on the orbit
(4 orbits at h = 5 s: 3 mm) and, below its stability step (≈ 2.8/ω_max), conserves energy to round-off
over the tether's elastic modes. The step is the largest that is ≤ the model's (or the user's) maximum
step and divides the output sample interval exactly, so samples fall on steps and no interpolation is
needed.

Step choice (automatic; ``solver.max_step_s`` or ``max_step_s=`` only lower it): elastic models 0.8 of
RK44's stability limit 2.8/ω_max over the highest mode (builders/tether/modes.py); rigid models by
accuracy, T/800 ≈ 10 s (halving it moves ψ by 3e-7 rad at Tn = 4.01, 0.5 rad over a 400-orbit spin-up),
their stator-mode bearing at the same 0.8 of the limit. RK67 at T/400 (BENCHMARKS.md) is not used: worse
than RK44 once ψ̇·h passes 1.3 rad, and it amplifies undamped oscillations, which RK44 damps.

Integration runs in chunks (``solver.chunks_per_orbit``) of whole samples: between chunks the run
checks for divergence, updates the progress bar, streams to ``on_chunk``, writes checkpoints and can
stop cleanly. A scene whose chunks are cheap (``Scene.check_samples``: the rigid models) joins
several chunks' solves into one chunk of checks unless a caller streams (``on_chunk``); each solve
stays the same, so the results do too.
Inside a chunk a pre-step function records the system coordinates at each sample and calls
:meth:`Scene.pre_step` (the clock, then the named hooks); :mod:`mmet_mb.chunks` runs one chunk.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import exudyn as exu
from scipy.integrate import cumulative_simpson

from . import checkpoints
from .chunks import Recorder, run_chunk
from .errors import ParameterError, SimulationDiverged
from .interrupts import stop_on_signals
from .observables import ANGLES, States, pose_arrays, scalar_observables
from .orbit import spin_angle, time_of_orbits
from .progress import progress_bar
from .results import Results
from .scene import Scene


@dataclass(frozen=True)
class TimeGrid:
    """Sampling and stepping plan of a run (s)."""

    end_time_s: float
    sample_interval_s: float
    steps_per_sample: int
    n_full_samples: int          # samples at k·Δ, k = 0 … n_full_samples − 1
    final_partial_s: float       # > 0: one more sample at end_time_s after a shorter interval
    pose_every: int              # every pose_every-th sample carries poses
    chunk_samples: int           # one Exudyn solve (a segment): the integration's bits depend on it
    samples_per_orbit: int
    check_samples: int = 0       # a chunk's length: checks, progress, streaming (a multiple of chunk_samples)

    @property
    def step_s(self) -> float:
        return self.sample_interval_s / self.steps_per_sample

    @functools.cached_property
    def sample_times(self) -> np.ndarray:
        """All sample times, s: built once (every chunk asks; 160 001 at Tn = 400), read-only."""
        t = np.arange(self.n_full_samples) * self.sample_interval_s
        t = np.append(t, self.end_time_s) if self.final_partial_s > 0 else t
        t.flags.writeable = False
        return t


def plan_time_grid(scene: Scene, orbits: float, max_step_s: float | None = None) -> TimeGrid:
    p = scene.params
    if isinstance(orbits, bool) or not (isinstance(orbits, (int, float)) and math.isfinite(orbits) and 0 < orbits <= 1e5):
        raise ParameterError(f"orbits = {orbits!r} is outside the allowed range (0, 1e5]")
    T = p.orbit.period_s
    end = time_of_orbits(orbits, T)
    dt_sample = T / p.solver.samples_per_orbit
    h_max = max_step_s or p.solver.max_step_s or scene.default_max_step_s
    steps = max(1, math.ceil(dt_sample / h_max - 1e-9))
    k_last = math.floor(end / dt_sample + 1e-9)
    partial = end - k_last * dt_sample
    if partial < 1e-9 * dt_sample:
        partial = 0.0
    pose_every = p.solver.samples_per_orbit // p.solver.pose_samples_per_orbit
    chunk = max(1, round(p.solver.samples_per_orbit / p.solver.chunks_per_orbit))
    check = chunk * max(1, scene.check_samples // chunk)
    return TimeGrid(end, dt_sample, steps, k_last + 1, partial, pose_every, chunk, p.solver.samples_per_orbit,
                    check)


def solver_settings(step_count: int, start: float, end: float, options: dict | None = None) -> exu.SimulationSettings:
    """RK44 at a fixed step over [start, end]; ``options`` (Scene.solver_options) set by dotted path last."""
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.solverType = exu.DynamicSolverType.RK44
    ti.automaticStepSize = False
    ti.explicit.computeEndOfStepAccelerations = False   # +25 % cost and not needed
    ti.explicit.useLieGroupIntegration = True            # required by the rotation-vector nodes
    ti.verboseMode = 0
    ti.startTime, ti.endTime, ti.numberOfSteps = start, end, step_count
    s.solution.file.write = False                        # the default writes every 0.01 s
    s.solution.sensors.writePeriod = 1e30
    for path, value in (options or {}).items():
        *parents, name = path.split(".")
        target = s
        for parent in parents:
            target = getattr(target, parent)
        setattr(target, name, value)
    return s


@dataclass
class Checkpoint:
    """Write restartable state to ``path`` every ``every_orbits`` orbits (at chunk ends; see
    :mod:`mmet_mb.checkpoints`: each one appends the new samples and replaces a small state file).

    ``fsync_every_s``: flush a checkpoint to disk (fsync) at most this often (wall time, s). Every
    checkpoint survives the death of the process at any moment; the flush makes one survive a crash of
    the operating system too, and costs a few ms each (docs/results_schema.md#checkpoints).
    """

    path: str
    every_orbits: float = 10.0
    fsync_every_s: float = 60.0
    at_end: bool = False     # also at the last sample (another scene continues from it: mmet_mb.release.breaks)


def simulate(scene: Scene, orbits: float = 4.01, *, max_step_s: float | None = None, progress: bool | None = None,
             on_chunk=None, checkpoint: Checkpoint | None = None, resume: str | None = None) -> Results:
    """Integrate the scene for ``orbits`` orbital periods (Tn) and return its :class:`Results`.

    ``progress``: a tqdm bar (default: when stderr is a terminal). ``on_chunk(chunk)``: called after each
    chunk with the new samples (see docs/results_schema.md); returning False stops the run.
    ``checkpoint``: write restartable state periodically; ``resume``: continue from such a file (the scene
    must be built from the same model and parameters; the resumed run equals the uninterrupted one).
    Raises :class:`SimulationDiverged` (carrying the partial results, up to the last physical sample) if
    the states become unphysical (:mod:`mmet_mb.divergence`) or the solver fails.
    A stop check of the scene (``scene.stop_checks``, e.g. the tether's strength) ends the run at its first
    offending sample, kept, with its status (``"overstressed"``) and attributes.
    SIGINT or SIGTERM (in the main thread; also a KeyboardInterrupt raised by ``on_chunk``) stop the run
    at the next sample and return the partial results: ``attrs['status'] = 'interrupted'``,
    ``attrs['interrupted_by']`` the signal's name. The last checkpoint stays as it was.
    """
    if not scene.assembled or not scene.mbs.systemIsConsistent:   # e.g. the user added items
        scene.assemble()
    grid = plan_time_grid(scene, orbits, max_step_s)
    if on_chunk is not None:   # a caller (a live viewer, a release search) sees every chunk as it comes
        grid = replace(grid, check_samples=grid.chunk_samples)
    mbs = scene.mbs
    times = grid.sample_times
    run, writer = _RunState(), None
    if resume is not None:
        restored = checkpoints.restore(resume, scene, grid)
        run = _RunState(restored.k0, restored.scalar_chunks, restored.pose_chunks, restored.pose_times)
        writer = restored.writer if checkpoint is not None and Path(checkpoint.path) == Path(resume) else None
    if checkpoint is not None and writer is None:
        writer = checkpoints.Writer(checkpoint.path, fsync_every_s=checkpoint.fsync_every_s)
    next_checkpoint = _next_checkpoint_sample(run.k0, checkpoint, grid)
    bar = progress_bar(grid.end_time_s, progress=progress, unit="s", desc="simulating", initial=times[run.k0],
                       unit_scale=True, leave=False)
    status, reason, by = "complete", "", ""
    with stop_on_signals() as stop:
        recorder = Recorder(scene, len(mbs.systemData.GetODE2Coordinates()), stop)
        mbs.SetPreStepUserFunction(recorder)
        try:
            while run.k0 < len(times) - 1 and not stop.requested:
                k0 = run.k0
                chunk = run_chunk(scene, recorder, grid, k0,
                                  lambda n, t0, t1: _solve_chunk(mbs, n, t0, t1, scene.solver_options),
                                  next_checkpoint)
                end = chunk.stop
                if chunk.rows:
                    index = np.arange(k0, chunk.k1 + 1)[chunk.new]
                    t = times[index]
                    pose_rows = (index % grid.pose_every == 0) | (index == len(times) - 1) | \
                        ((index == chunk.k1) & (end is not None))       # the stop's sample carries a pose
                    q, q_t = recorder.q[chunk.new], recorder.q_t[chunk.new]
                    poses = (pose_arrays(States(scene, t[pose_rows], q[pose_rows], q_t[pose_rows]))
                             if pose_rows.any() else {})
                    run.append(chunk.k1, chunk.observables, t[pose_rows], poses)
                if chunk.diverged:
                    status, reason = "diverged", chunk.diverged
                    break
                if chunk.rows == 0:
                    continue
                if end is not None:
                    status, reason = end.status, end.reason
                    scene.results_attrs.update(end.attrs)
                full = chunk.k1 == chunk.planned_k1 and end is None
                if writer is not None and full and chunk.k1 >= next_checkpoint and chunk.k1 < len(times) - 1:
                    writer.write(scene, grid, run)
                    next_checkpoint = _next_checkpoint_sample(chunk.k1, checkpoint, grid)
                if bar is not None:
                    bar.update(t[-1] - bar.n)
                if on_chunk is not None and on_chunk(_chunk_for_streaming(t, chunk.observables, t[pose_rows],
                                                                          poses)) is False and end is None:
                    status, reason = "stopped", f"stopped by on_chunk at t = {t[-1]:.6g} s"
                    break
                if end is not None:
                    break
            if checkpoint is not None and checkpoint.at_end and run.k0 == len(times) - 1:
                writer.write(scene, grid, run)           # the system is at the last sample
        except KeyboardInterrupt:          # raised by on_chunk, or a signal outside the solve in a thread
            stop.signal_name = stop.signal_name or "SIGINT"
        finally:
            if bar is not None:
                bar.close()
            mbs.SetPreStepUserFunction(0)
        if stop.requested and status == "complete" and run.k0 < len(times) - 1:
            by = stop.signal_name
            status, reason = "interrupted", f"interrupted by {by} at t = {times[run.k0]:.6g} s"
        results = _assemble_results(scene, grid, run, status, reason)   # a signal now is too late to stop it
    if by:
        results.ds.attrs["interrupted_by"] = by
    if status == "diverged":
        raise SimulationDiverged(f"simulation of {scene.model} diverged: {reason}", partial=results)
    return results


@dataclass
class _RunState:
    """What a run has produced so far: the next chunk's first sample and the chunks' arrays."""

    k0: int = 0
    scalar_chunks: list = field(default_factory=list)
    pose_chunks: list = field(default_factory=list)
    pose_times: list = field(default_factory=list)

    def append(self, k1: int, obs: dict, t_pose: np.ndarray, poses: dict) -> None:
        self.k0 = k1
        self.scalar_chunks.append(obs)
        if poses:
            self.pose_chunks.append(poses)
            self.pose_times.append(t_pose)


def _chunk_for_streaming(t, obs, t_pose, poses) -> dict:
    """New samples for ``on_chunk``; angles are wrapped to (−π, π] (the saved results are unwrapped)."""
    chunk = {"t": t, **obs, "t_pose": t_pose, **poses}
    if "psi_inertial" in obs:
        chunk["psi"] = np.angle(np.exp(1j * spin_angle(obs["psi_inertial"], obs["theta"])))
    return chunk


def _next_checkpoint_sample(k: int, checkpoint: Checkpoint | None, grid: TimeGrid) -> int | None:
    """First sample index after k that is a multiple of the checkpoint interval (in samples)."""
    if checkpoint is None:
        return None
    every = max(1, round(checkpoint.every_orbits * grid.samples_per_orbit))
    return (k // every + 1) * every


def _solve_chunk(mbs, n_steps: int, start: float, end: float, options: dict | None = None) -> str | None:
    """Integrate one chunk; a one-line reason if Exudyn fails (it raises when a state blows up)."""
    settings = solver_settings(n_steps, start, end, options)
    printing = exu.config.printToConsole
    exu.config.printToConsole = False            # a failure's banner on stdout: the reason comes back below
    try:
        ok = mbs.SolveDynamic(settings, updateInitialValues=True)
    except (RuntimeError, ValueError) as err:   # exudyn's InternalError derives from RuntimeError
        first = (str(err).strip().splitlines() or [type(err).__name__])[0]
        return f"the Exudyn solver failed between t = {start:.6g} s and {end:.6g} s: {first[:200]}"
    finally:
        exu.config.printToConsole = printing
    return None if ok else f"the Exudyn solver failed between t = {start:.6g} s and {end:.6g} s"


def current_states(scene: Scene, t: float) -> States:
    """The system's current state (the initial one, or what the solver ended on), decoded, as time ``t`` (s).

    Assembles the scene first if needed (then it is the initial state).
    """
    if not scene.assembled:
        scene.assemble()
    data = scene.mbs.systemData
    q = np.asarray(data.GetODE2Coordinates(), float)[None, :]
    q_t = np.asarray(data.GetODE2Coordinates_t(), float)[None, :]
    return States(scene, np.array([float(t)]), q, q_t)


def initial_results(scene: Scene) -> Results:
    """Results holding only the t = 0 sample of the scene, assembled as :func:`simulate` assembles its own."""
    states = current_states(scene, 0.0)
    grid = plan_time_grid(scene, 1e-12)
    run = _RunState()
    run.append(0, scalar_observables(states), states.t, pose_arrays(states))
    return _assemble_results(scene, grid, run, "complete", "")


def _assemble_results(scene, grid, run: "_RunState", status, reason) -> Results:
    scalar_chunks, pose_chunks, pose_times = run.scalar_chunks, run.pose_chunks, run.pose_times
    if scalar_chunks:
        names = scalar_chunks[0].keys()
        scalars = {n: np.concatenate([c[n] for c in scalar_chunks]) for n in names}
        poses = {n: np.concatenate([c[n] for c in pose_chunks]) for n in pose_chunks[0]} if pose_chunks else {}
        t_pose = np.concatenate(pose_times) if pose_times else np.zeros(0)
    else:
        scalars, poses, t_pose = {}, {}, np.zeros(0)
    t = grid.sample_times[:len(scalars.get("R", []))]
    for name in ANGLES:
        if name in scalars:
            scalars[name] = np.unwrap(scalars[name])
    if "psi_inertial" in scalars:
        scalars["psi"] = spin_angle(scalars["psi_inertial"], scalars["theta"])
    if "W_motor" in scalars:   # a builder integrated the motor work at every step itself
        pass
    elif "P_motor" in scalars and len(t) > 2:
        scalars["W_motor"] = cumulative_simpson(scalars["P_motor"], x=t, initial=0.0)
    elif "P_motor" in scalars:
        scalars["W_motor"] = np.zeros_like(scalars["P_motor"])
    if "P_drag" in scalars:   # drag work, integrated over the samples like the motor's (mmet_mb.environment)
        scalars["W_drag"] = (cumulative_simpson(scalars["P_drag"], x=t, initial=0.0) if len(t) > 2
                             else np.zeros_like(scalars["P_drag"]))
    attrs = {"solver": "RK44 (explicit, fixed step)", "step_s": grid.step_s,
             "sample_interval_s": grid.sample_interval_s, "status": status, "status_reason": reason,
             "interrupted": int(status == "interrupted"), "requested_end_time_s": grid.end_time_s}
    attrs.update(scene.results_attrs)
    return Results.from_arrays(scene, t, scalars, t_pose, poses, attrs)
