"""The floor of drag on discrete_flexible: what the cheapest Exudyn items that could carry it cost per step.

Drag on a rigid node needs its attitude (the tether halves' and cylinders' directions) and its absolute
state (the wind). Each variant takes the plain model (environment off) and adds one way of seeing that
for all of its rigid nodes, with a force law that returns zero, so only the item's own cost counts:

* the drag as built (``environment.drag = true``): one symbolic rigid-body spring-damper per node;
* one ``ObjectConnectorRigidBodySpringDamper`` per node to the Earth's centre with a symbolic *zero* law
  (the attitude alone, what the adopted drag pays before any law);
* one ``ObjectGenericODE2`` over all rigid nodes with a Python force function (Exudyn 1.13.6 cannot build
  a symbolic one over more than one rigid node): it returns a constant zero vector, or first converts
  q and q̇ (Python lists) to numpy arrays, which any numpy or compiled law needs. Exudyn has no per-body
  mass-matrix inverse with this item, so these two variants also solve with the whole sparse mass matrix.

CPU time per RK44 step of one solve at the default step, no pre-step Python (the solver alone); variants
interleaved, medians of ``--repeats``. The goal (drag ≤ +30 % of a plain run) is judged on whole runs per
orbit (bench_environment.py); this script shows which items could fit in it.

    python bench/floor_drag.py [--steps 4000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np                                                    # noqa: E402
import exudyn as exu                                                  # noqa: E402
from exudyn.itemInterface import ObjectGenericODE2, VObjectGenericODE2  # noqa: E402

from mmet_mb import Parameters, build                                 # noqa: E402
from mmet_mb.environment.connectors import add_body_frame_force       # noqa: E402
from cost_flexible import print_table, us_per_step                                 # noqa: E402

VARIANTS = ("plain (drag off)", "drag as built (13 symbolic rigid-body spring-dampers)",
            "+ 13 rigid-body spring-dampers, symbolic zero law", "+ one Python ObjectGenericODE2, zero vector returned",
            "+ the same, q and q̇ converted to numpy arrays")


def variant_scene(variant: str):
    p = Parameters()
    p.environment.drag = variant.startswith("drag as built")
    scene = build("discrete_flexible", p)
    mbs = scene.mbs
    rigid = [node for node in scene.nodes if node.kind == "rigid"]
    keep: list = []
    if "zero law" in variant:
        def zero_law(r, v, omega, pole, distance):
            return exu.symbolic.Vector([0.0 * r[0]] * 6)
        for node in rigid:
            add_body_frame_force(scene, node.body, zero_law, keep)
    elif "ObjectGenericODE2" in variant or "converted" in variant:
        size = 6 * len(rigid)
        zero = np.zeros(size)
        if "converted" in variant:
            def force(mbs_, t, item, q, q_t):
                np.asarray(q)
                np.asarray(q_t)
                return zero
        else:
            def force(mbs_, t, item, q, q_t):
                return zero
        keep.append(force)
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node.node for node in rigid], massMatrix=np.zeros((size, size)),
                                        forceUserFunction=force, visualization=VObjectGenericODE2(show=False)))
        # Exudyn 1.13.6 has no per-body mass-matrix inverse for an ObjectGenericODE2: the solve falls back to
        # the sparse factorisation of the whole mass matrix, part of this route's cost
        scene.solver_options.pop("timeIntegration.explicit.computeMassMatrixInversePerBody", None)
    mbs.Assemble()
    return scene, keep, len(rigid)


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    times: dict[str, list[float]] = {v: [] for v in VARIANTS}
    nodes = 0
    for _ in range(args.repeats):
        for variant in VARIANTS:
            scene, keep, nodes = variant_scene(variant)
            times[variant].append(us_per_step(scene, args.steps))
            del keep
    title = f"discrete_flexible ({nodes} rigid nodes), solver alone, {args.steps} RK44 steps, median of {args.repeats}"
    return print_table(title, times, VARIANTS[0], "µs/step (CPU)", "over plain [µs/step]")


if __name__ == "__main__":
    main()
