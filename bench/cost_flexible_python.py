"""The Python a flexible run adds per RK44 step, part by part: the pre-step recorder (the same solve with
and without simulate's Recorder as its pre-step function, back to back), and the chunk-end work timed
directly (the step energy integrals, the other observables, the divergence checks); then ``simulate``
CPU per step minus the solver alone (the same steps, no pre-step function, no observables), whose
difference carries the noise of two separate runs on a shared machine. Rounds interleave; the least
and the median of each part (the recorder: the least of interleaved solves).

    python bench/cost_flexible_python.py [--points 5] [--orbits 1.0] [--rounds 3]

Run it from another checkout's root (``PYTHONPATH=... python bench/...``) to compare two versions.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from mmet_mb import Parameters, build  # noqa: E402
from mmet_mb import chunks  # noqa: E402
from mmet_mb.builders.tether import energy  # noqa: E402
from mmet_mb.interrupts import StopRequest  # noqa: E402
from mmet_mb.simulation import plan_time_grid, simulate, solver_settings  # noqa: E402


def scene_of(points: int):
    p = Parameters()
    p.discretisation.points_per_subspan = points
    scene = build("discrete_flexible", p)
    scene.assemble()
    return scene


class Timers:
    """CPU seconds spent in a few module functions (wrapped; each call is long, the wrapper's cost is not)."""

    def __init__(self):
        self.seconds: dict[str, float] = {}
        self._undo = []

    def wrap(self, owner, name: str, label: str):
        original = getattr(owner, name)

        def timed(*args, **kwargs):
            start = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds[label] = self.seconds.get(label, 0.0) + time.process_time() - start
        setattr(owner, name, timed)
        self._undo.append((owner, name, original))

    def restore(self):
        for owner, name, original in reversed(self._undo):
            setattr(owner, name, original)


def solve_seconds(scene, steps: int, start_s: float, recorder=None) -> float:
    """CPU seconds of one solve of ``steps`` default steps from start_s, with ``recorder`` as pre-step function."""
    h = scene.default_max_step_s
    settings = solver_settings(steps, start_s, start_s + steps * h, scene.solver_options)
    scene.mbs.SetPreStepUserFunction(recorder if recorder is not None else 0)
    start = time.process_time()
    solve = lambda *_: scene.mbs.SolveDynamic(settings, updateInitialValues=True)  # noqa: E731
    if hasattr(recorder, "solve"):                # the recorder learns of each new solve (older ones did not ask)
        recorder.solve(solve, steps, start_s, start_s + steps * h)
    else:
        solve()
    seconds = time.process_time() - start
    scene.mbs.SetPreStepUserFunction(0)
    return seconds


def recorder_us_per_step(points: int, steps: int = 1000, every: int = 20, pairs: int = 7) -> float:
    """The recorder's cost per step: solves with and without it, interleaved; the least of each (the CPU
    time a solve takes when nothing else disturbs it), so other jobs on the machine drop out."""
    scene = scene_of(points)
    recorder = chunks.Recorder(scene, scene.mbs.systemData.ODE2Size(), StopRequest())
    h, t, bare, recorded = scene.default_max_step_s, 0.0, [], []
    for _ in range(pairs):
        bare.append(solve_seconds(scene, steps, t))
        t += steps * h
        recorder.start_chunk(steps // every, every)
        recorded.append(solve_seconds(scene, steps, t, recorder))
        t += steps * h
    return 1e6 * (min(recorded) - min(bare)) / steps


def one_round(points: int, orbits: float) -> dict[str, float]:
    recorder = recorder_us_per_step(points)
    scene = scene_of(points)
    grid = plan_time_grid(scene, orbits)
    steps = round(grid.end_time_s / grid.step_s)
    start = time.process_time()
    scene.mbs.SolveDynamic(solver_settings(steps, 0.0, grid.end_time_s, scene.solver_options), updateInitialValues=True)
    solver = time.process_time() - start
    scene = scene_of(points)
    timers = Timers()
    timers.wrap(energy.StepIntegrals, "at_samples", "step energy integrals")
    timers.wrap(chunks, "scalar_observables", "observables (with the integrals)")
    timers.wrap(chunks, "first_bad_state", "divergence checks")
    try:
        start = time.process_time()
        simulate(scene, orbits, progress=False)
        total = time.process_time() - start
    finally:
        timers.restore()
    per_step = {"solver alone": solver, "simulate": total, "Python (simulate − solver)": total - solver}
    per_step.update(timers.seconds)
    per_step["other observables"] = (per_step.pop("observables (with the integrals)")
                                     - per_step["step energy integrals"])
    out = {name: 1e6 * seconds / steps for name, seconds in per_step.items()}
    out["pre-step recorder (paired solves)"] = recorder
    out["sum of the parts (recorder, integrals, observables, checks)"] = (
        recorder + out["step energy integrals"] + out["other observables"] + out["divergence checks"])
    return out


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=5, help="mass points per sub-span")
    ap.add_argument("--orbits", type=float, default=1.0)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    simulate(scene_of(args.points), 0.02, progress=False)            # imports and first-call costs
    rounds = [one_round(args.points, args.orbits) for _ in range(args.rounds)]
    lines = [f"discrete_flexible, N = {args.points} per sub-span, Tn = {args.orbits}: µs per step (CPU) over "
             f"{args.rounds} rounds; the least is what a part costs undisturbed on a shared machine", "",
             "| part | least | median | rounds |", "|---|---:|---:|---|"]
    for name in rounds[0]:
        values = [r[name] for r in rounds]
        lines.append(f"| {name} | {min(values):.1f} | {statistics.median(values):.1f} | "
                     f"{', '.join(f'{v:.1f}' for v in values)} |")
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main()
