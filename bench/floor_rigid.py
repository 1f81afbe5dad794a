"""The floor of a rigid model's run: what Exudyn's cheapest items cost per step, and where a run's CPU goes.

1. **Items.** One rigid body (Lie-group rotation-vector node, the rigid models' node) on a circular orbit,
   with nothing, or with one class of the rigid models' items: a gravity connector at the node, one at a
   body-fixed point, seven (one at the node, six off it: rigid_mmet's set), the motor torque as a
   body-fixed torque vector on a body marker or as a load on the node's local ω_z coordinate. CPU time
   per RK44 step of one solve, no Python called back; variants interleaved, medians of ``--repeats``.
2. **A run.** ``simulate`` of each model over ``--orbits``, split into: the bare integration (the same
   steps in one solve with no pre-step function, timed separately), the pre-step recorder and hooks
   (the solves' time less the bare one), the Python between solves (checks, observables, poses,
   progress), and the results' assembly (xarray, once). Medians of ``--repeats``.

    python bench/floor_rigid.py [--orbits 100.01] [--repeats 3] [--models rigid_mmet,dumbbell_tether]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np                                                    # noqa: E402
import exudyn as exu                                                  # noqa: E402
from exudyn.itemInterface import (LoadCoordinate, LoadTorqueVector, MarkerBodyPosition,  # noqa: E402
                                  MarkerBodyRigid, MarkerNodeCoordinate, MarkerNodePosition, ObjectGround)
from exudyn.utilities import RigidBodyInertia                         # noqa: E402

from mmet_mb import build, simulate, simulation                       # noqa: E402
from mmet_mb.builders.common import LOCAL_OMEGA_Z                     # noqa: E402
from mmet_mb.gravity import add_gravity_connector                     # noqa: E402

MU = 3.986e14            # m³/s², a circular orbit at R_M
R_M = 6.9e6
ARM_M = 5e4              # gravity points and spread along the body's x axis, as the tether's
ITEMS = {"body alone": (0, 0, None), "+ gravity at the node": (1, 0, None), "+ gravity at a body point": (0, 1, None),
         "+ 7 gravity (1 at the node, 6 off it)": (1, 6, None), "+ torque vector (body-fixed)": (0, 0, "vector"),
         "+ torque on the ω_z coordinate": (0, 0, "coordinate")}


def item_system(at_node: int, off_node: int, torque: str | None):
    mbs = exu.SystemContainer().AddSystem()
    earth = mbs.AddMarker(MarkerBodyPosition(bodyNumber=mbs.AddObject(ObjectGround())))
    body = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=1e4, inertiaTensor=np.diag([1e3, 1e12, 1e12])),
                               referencePosition=[R_M, 0.0, 0.0], initialVelocity=[0.0, (MU / R_M) ** 0.5, 0.0],
                               initialAngularVelocity=[0.0, 0.0, 1e-2], nodeType=exu.NodeType.RotationRotationVector,
                               create2D=False)
    node = mbs.GetObject(body)["nodeNumber"]
    markers = [mbs.AddMarker(MarkerNodePosition(nodeNumber=node)) for _ in range(at_node)]
    markers += [mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[ARM_M * (k + 1) / off_node, 0.0, 0.0]))
                for k in range(off_node)]
    for marker in markers:
        add_gravity_connector(mbs, earth, marker, 1e4 / len(markers), MU)
    if torque == "vector":
        mbs.AddLoad(LoadTorqueVector(markerNumber=mbs.AddMarker(MarkerBodyRigid(bodyNumber=body)),
                                     loadVector=[0.0, 0.0, 1e5], bodyFixed=True))
    elif torque == "coordinate":
        mbs.AddLoad(LoadCoordinate(markerNumber=mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node,
                                                                                   coordinate=LOCAL_OMEGA_Z)), load=1e5))
    mbs.Assemble()
    return mbs


def cpu_per_step_us(mbs, steps: int, step_s: float) -> float:
    settings = simulation.solver_settings(steps, 0.0, steps * step_s)
    c0 = time.process_time()
    mbs.SolveDynamic(settings)
    return (time.process_time() - c0) / steps * 1e6


def items_table(repeats: int, steps: int = 8000) -> None:
    runs = {name: [] for name in ITEMS}
    for _ in range(repeats):
        for name, config in ITEMS.items():
            runs[name].append(cpu_per_step_us(item_system(*config), steps, 9.94))
    print(f"Items: one rigid body, RK44, {steps} steps of 9.94 s in one solve, median of {repeats}")
    print("| items | µs/step |\n|---|---:|")
    for name, values in runs.items():
        print(f"| {name} | {statistics.median(values):.2f} |")


class _Timed:
    """Wraps a function of mmet_mb.simulation, adding up its CPU time."""

    def __init__(self, name: str):
        self.name, self.original, self.cpu, self.calls = name, getattr(simulation, name), 0.0, 0

    def __enter__(self):
        def timed(*args, **kwargs):
            c0 = time.process_time()
            self.calls += 1
            try:
                return self.original(*args, **kwargs)
            finally:
                self.cpu += time.process_time() - c0
        setattr(simulation, self.name, timed)
        return self

    def __exit__(self, *exc):
        setattr(simulation, self.name, self.original)


def bare_integration(model: str, orbits: float) -> tuple[float, int]:
    """(CPU s, steps) of the model's integration over ``orbits`` at its default step in one solve, no Python."""
    scene = build(model)
    scene.assemble()
    grid = simulation.plan_time_grid(scene, orbits)
    steps = round(grid.sample_times[-1] / grid.step_s)
    return cpu_per_step_us(scene.mbs, steps, grid.step_s) * steps * 1e-6, steps


def run_split(model: str, orbits: float) -> dict:
    scene = build(model)
    grid = simulation.plan_time_grid(scene, orbits)
    bare, steps = bare_integration(model, orbits)
    with _Timed("_solve_chunk") as solves, _Timed("_assemble_results") as assembly, _Timed("run_chunk") as chunks:
        c0 = time.process_time()
        simulate(scene, orbits, progress=False)
        total = time.process_time() - c0
    return dict(total=total, bare=bare, recorder=solves.cpu - bare, between=total - solves.cpu - assembly.cpu,
                assembly=assembly.cpu, steps=steps, samples=len(grid.sample_times), chunks=chunks.calls)


def runs_table(models, orbits: float, repeats: int) -> None:
    simulate(build(models[0]), 0.2, progress=False)             # imports and caches
    results = {model: [run_split(model, orbits) for _ in range(repeats)] for model in models}
    print(f"A run: simulate over Tn = {orbits}, CPU seconds, median of {repeats}, load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print("| model | simulate | bare integration | recorder and hooks (per step) | between solves (per chunk) "
          "| assembly |\n|---|---:|---:|---:|---:|---:|")
    for model, runs in results.items():
        m = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        print(f"| {model} | {m['total']:.3f} | {m['bare']:.3f} ({m['bare'] / m['steps'] * 1e6:.2f} µs/step) "
              f"| {m['recorder']:.3f} ({m['recorder'] / m['steps'] * 1e6:.2f} µs) "
              f"| {m['between']:.3f} ({m['between'] / m['chunks'] * 1e3:.2f} ms; {m['between'] / m['samples'] * 1e6:.1f} µs/sample) "
              f"| {m['assembly']:.3f} |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=float, default=100.01)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--models", default="rigid_mmet,dumbbell_tether")
    args = parser.parse_args()
    items_table(args.repeats)
    runs_table(args.models.split(","), args.orbits, args.repeats)
