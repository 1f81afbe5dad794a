"""One integration chunk: the pre-step recorder, and the chunk's run up to its last good sample.

``simulation.simulate`` calls :func:`run_chunk` for each chunk of whole samples. The recorder keeps the
coordinates at each sample and calls :meth:`Scene.pre_step`. After the solve, every sample is checked
(:mod:`mmet_mb.divergence`) and the scene's stop checks run; a bad sample, or a solver failure, makes the
chunk run again from its start up to the last good sample, so that every part's per-step record (energy
integrals, the controller's log) ends there too.
"""

from __future__ import annotations

import copy
import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .divergence import first_bad_observable, first_bad_state
from .interrupts import StopRequest
from .observables import States, scalar_observables
from .scene import Scene, StepRecord, Stop


class Recorder:
    """Pre-step function: records q, q̇ every ``steps_per_sample`` steps (every step when the scene's
    ``record_steps`` is set, into ``scene.steps``) and runs the scene's pre-step.

    It raises nothing (Exudyn turns an exception in a pre-step function into a solver failure): a stop
    request (a signal, see :mod:`mmet_mb.interrupts`) or a re-run up to a chosen sample ends the solve by
    returning False. Exudyn still takes the step whose pre-step function returns False, so it does that
    on the step that closes a sample: the solve then ends on a sample, as a chunk does.

    Per step it copies from views of Exudyn's coordinate vectors into buffers that last the run, and reads
    the step size from the solver's iteration data, both fetched once per solve (Exudyn makes a new
    solver for every solve; its vectors do not move during one).
    """

    def __init__(self, scene: Scene, n_coordinates: int, stop: StopRequest):
        self.scene = scene
        self.n = n_coordinates
        self.stop = stop
        self.step = 0
        self.every = 1
        self.stride = 1            # steps per recorded row: every (samples only) or 1 (every step)
        self.rows = 1              # sample rows of the chunk
        self.last_row = 0
        self.stop_at_step = None
        self._q = self._q_t = np.empty((0, n_coordinates))
        self._t = np.empty(0)      # s: each recorded step's start (record_steps only)
        self._q_now = self._q_t_now = self._iteration = None

    @property
    def q(self) -> np.ndarray:
        """The chunk's sample rows of q, (samples + 1, n) (a view of the buffer)."""
        return self._q[:self.rows * self._per_sample:self._per_sample][:self.rows]

    @property
    def q_t(self) -> np.ndarray:
        return self._q_t[:self.rows * self._per_sample:self._per_sample][:self.rows]

    @property
    def _per_sample(self) -> int:
        return self.every // self.stride

    def start_chunk(self, n_samples: int, every: int, stop_at_row: int | None = None) -> None:
        per_step = self.scene.record_steps
        self.stride = 1 if per_step else every
        self.step, self.every, self.rows = 0, every, n_samples + 1
        needed = n_samples * (every // self.stride) + 2   # + Exudyn's closing round-off step, if it takes one
        if len(self._q) < needed or per_step != bool(self._t.size):   # reused from chunk to chunk: no view outlives one
            self._q, self._q_t = np.empty((needed, self.n)), np.empty((needed, self.n))
            self._t = np.empty(needed if per_step else 0)
        self.stop_at_step = None if stop_at_row is None else stop_at_row * every
        self.store(0)

    def store(self, row: int) -> None:
        """Copy the system's current state into sample ``row`` (at the chunk's start and end)."""
        data = self.scene.mbs.systemData
        k = row * self._per_sample
        self._q[k] = data.GetODE2Coordinates()
        self._q_t[k] = data.GetODE2Coordinates_t()
        self.last_row = row
        if self.scene.record_steps:
            self.scene.steps = StepRecord(self._t[:k], self._q[:k + 1], self._q_t[:k + 1])

    def __call__(self, mbs, t_end_s) -> bool:
        step = self.step
        if self._iteration is None:              # a new solve
            data = mbs.systemData
            self._q_now, self._q_t_now = data.GetODE2Coordinates(copy=False), data.GetODE2Coordinates_t(copy=False)
            self._iteration = mbs.sys["dynamicSolver"].it
        h = self._iteration.currentStepSize
        if step % self.stride:
            self.scene.pre_step(mbs, t_end_s, h)
        else:
            row = step // self.stride
            self._q[row] = self._q_now
            self._q_t[row] = self._q_t_now
            if step % self.every == 0:
                self.last_row = step // self.every
            # the hooks read this copy (Scene.step_coordinates)
            t_s = self.scene.pre_step(mbs, t_end_s, h, (self._q[row], self._q_t[row]) if self.scene.hooks else ())
            if self._t.size:                     # every step (record_steps): its start time too
                self._t[row] = t_s
        step += 1
        self.step = step
        if step % self.every:
            return True
        return not self.ended()

    def ended(self) -> bool:
        """Whether the solve is to end (or ended) at this sample: a stop request, or the re-run's last row."""
        return self.stop.requested or self.step == self.stop_at_step

    def solve(self, solve, n_steps: int, start_s: float, end_s: float):
        """``solve(n_steps, start_s, end_s)``, one Exudyn solve: its first step fetches the new solver's
        iteration data and the coordinate vectors' views."""
        self._iteration = None
        return solve(n_steps, start_s, end_s)


@dataclass
class Chunk:
    """One integrated chunk: its new samples end at k1 (planned: planned_k1) after ``rows`` samples."""

    k1: int
    planned_k1: int
    rows: int                  # new samples kept
    new: slice                 # the recorder's rows that are new samples
    observables: dict
    diverged: str = ""         # why the run stops here ("" when it goes on)
    stop: Stop | None = None   # a stop check's verdict at the chunk's last kept sample


def run_chunk(scene: Scene, recorder: Recorder, grid, k0: int, solve: Callable[[int, float, float], str | None],
              k_limit: int | None = None) -> Chunk:
    """Integrate the chunk that starts at sample k0; keep only the samples before the first bad one.

    The chunk is ``grid.check_samples`` long, or ends at the first solve segment (``grid.chunk_samples``,
    one Exudyn solve each) that reaches ``k_limit`` (the next checkpoint). The segments are the same
    whatever the chunk's length, so the checks' interval does not change a bit of the integration.
    A bad sample (or a solver failure) makes the chunk run again from its start up to the last good
    sample, so that every part's per-step record (energy integrals, controller log) ends there too.
    A stop request ends the chunk early, at a sample.
    """
    times = grid.sample_times
    last = len(times) - 1
    segment = grid.chunk_samples
    target = k0 + grid.check_samples if k_limit is None else min(k0 + grid.check_samples, k_limit)
    k1 = min(k0 + segment * max(1, math.ceil((target - k0) / segment)), last)
    partial_interval = k1 == last and grid.final_partial_s > 0
    if partial_interval and k1 - 1 > k0:   # finish the whole samples first, then the short interval
        k1, partial_interval = k1 - 1, False
    partial_steps = max(1, math.ceil(grid.final_partial_s / grid.step_s - 1e-9)) if partial_interval else 0
    every = partial_steps if partial_interval else grid.steps_per_sample
    first_new = 1 if k0 else 0
    snapshot = _snapshot(scene)
    stop_at_row, diverged = None, ""
    while True:
        recorder.start_chunk(k1 - k0, every, stop_at_row)
        if stop_at_row == 0:
            error, rows = None, 0                               # nothing to integrate: row 0 is the start
        else:
            error = _solve_segments(solve, recorder, times, k0, k1, segment, partial_steps)
            rows = recorder.last_row if error else recorder.step // every
            if not error:
                recorder.store(rows)
        t = times[k0:k0 + rows + 1]
        q, q_t = recorder.q[:rows + 1], recorder.q_t[:rows + 1]
        bad, why = first_bad_state(scene, t, q, q_t, lambda r: States(scene, t[r], q[r], q_t[r]))
        observables, caught, stop = {}, [], None
        if bad is None and not error:
            new = slice(first_new, rows + 1)
            new_states = States(scene, t[new], q[new], q_t[new])
            with warnings.catch_warnings(record=True) as caught:   # kept only if the samples are
                warnings.simplefilter("always")
                observables = scalar_observables(new_states) if rows >= first_new else {}
            bad, why = first_bad_observable(scene, t[new], observables)
            if bad is not None:
                bad += first_new
            stop = _first_stop(scene, new_states, observables) if observables else None
            if stop is not None and (bad is None or stop.index + first_new < bad):
                bad, rows = None, stop.index + first_new           # the run ends at the stop's sample, kept
                observables = {name: values[:stop.index + 1] for name, values in observables.items()}
                diverged = ""                                      # it came before any divergence
        if bad is None and not error:
            for w in caught:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            return Chunk(k0 + rows, k1, rows + 1 - first_new, slice(first_new, rows + 1), observables, diverged,
                          stop)
        diverged = diverged or error or why
        good = (rows if bad is None else bad - 1)
        if good < first_new or (stop_at_row is not None and good >= stop_at_row):
            _restore(scene, snapshot)
            return Chunk(k0, k1, 0, slice(0, 0), {}, diverged)
        _restore(scene, snapshot)
        stop_at_row = good


def _solve_segments(solve, recorder: Recorder, times, k0: int, k1: int, segment: int, partial_steps: int):
    """Solve [k0, k1] in segments of ``segment`` samples from k0 (the short final interval: one solve of
    ``partial_steps``); stop at a failure (its reason) or where the recorder ended a solve."""
    if partial_steps:
        return recorder.solve(solve, partial_steps, times[k0], times[k1])
    start = k0
    while start < k1:
        end = min(start + segment, k1)
        error = recorder.solve(solve, (end - start) * recorder.every, times[start], times[end])
        if error or recorder.ended():
            return error
        # Exudyn may close a solve with one more, round-off step to reach its end time exactly: the
        # next segment's steps count from the planned ones, so that its samples land on their rows.
        recorder.step = (end - k0) * recorder.every
        start = end
    return None


def _snapshot(scene: Scene):
    """What a chunk changes: the Exudyn state and the stateful parts (copied), to run the chunk again."""
    parts = {name: copy.deepcopy(part.get_state()) for name, part in scene.stateful.items()}
    return scene.mbs.systemData.GetSystemState(), parts, copy.deepcopy(scene.results_attrs)


def _restore(scene: Scene, snapshot) -> None:
    system_state, parts, attrs = snapshot
    scene.restore_state(system_state, {name: copy.deepcopy(state) for name, state in parts.items()})
    scene.results_attrs.clear()
    scene.results_attrs.update(attrs)


def _first_stop(scene: Scene, states: States, obs: dict):
    """The earliest :class:`~mmet_mb.scene.Stop` the scene's stop checks return for a chunk, or None."""
    stops = [stop for stop in (check(states, obs) for check in scene.stop_checks) if stop is not None]
    return min(stops, key=lambda stop: stop.index) if stops else None
