"""Where a flexible model's step goes: the CPU time per RK44 step with one class of items switched off
(or replaced) at a time, against the full model (issue 15's cost attribution).

Each variant builds the model, switches a class of Exudyn items off (``activeConnector``; the
straight-line element's force function removed) and integrates a fixed number of steps at the default
step with the scene's solver options, from the same initial state. The dynamics of a variant are wrong
by design; only its cost per step counts. Variants run interleaved, ``--repeats`` rounds, medians.

    python bench/cost_flexible.py [--model discrete_flexible] [--points 5] [--steps 4000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from mmet_mb import Parameters, build  # noqa: E402
from mmet_mb.simulation import solver_settings  # noqa: E402

BODIES = ("Ground", "RigidBody", "MassPoint")
# variant: (classes switched off, axial springs made native)
VARIANTS = {
    "full model": ((), False),
    "no gravity connectors": (("gravity: rotor", "gravity: single points"), False),
    "no rotor gravity points": (("gravity: rotor",), False),
    "no axial springs": (("axial spring",), False),
    "axial springs native (as they start while the command is at L0)": ((), True),
    "no bending/twist/alignment spring-dampers": (("bending/twist spring-damper",), False),
    "no root clamp": (("root clamp (symbolic)",), False),
    "no straight-line element": (("straight-line element",), False),
    "bodies only": (None, False),
    "bodies + native axial springs (the floor)": (None, True),
}


def item_classes(scene) -> dict[str, list[int]]:
    """The scene's Exudyn objects by class."""
    mbs = scene.mbs
    rotor = int(scene.node("rotor").body)
    rotor_node = int(scene.node("rotor").node)
    classes: dict[str, list[int]] = {}
    for item in range(mbs.systemData.NumberOfObjects()):
        data = mbs.GetObject(item)
        kind = data["objectType"]
        if kind == "ConnectorGravity":
            marker = mbs.GetMarker(data["markerNumbers"][1])
            on_rotor = (int(marker.get("bodyNumber", -1)) == rotor or int(marker.get("nodeNumber", -1)) == rotor_node)
            kind = "gravity: rotor" if on_rotor else "gravity: single points"
        elif kind == "ConnectorSpringDamper":
            kind = "axial spring"
        elif kind == "ConnectorRigidBodySpringDamper":
            user = data.get("springForceTorqueUserFunction", 0)
            kind = "root clamp (symbolic)" if user not in (0, None) else "bending/twist spring-damper"
        elif kind == "GenericODE2":
            kind = "straight-line element"
        classes.setdefault(kind, []).append(item)
    return classes


def variant_scene(model: str, points: int, variant: str):
    p = Parameters()
    p.discretisation.points_per_subspan = points
    scene = build(model, p)
    mbs = scene.mbs
    classes = item_classes(scene)
    off, native = VARIANTS[variant]
    if off is None:                                        # everything but the bodies (and the axial springs)
        off = [k for k in classes if k not in BODIES and not (native and k.startswith("axial"))]
    for kind in off:
        for item in classes.get(kind, []):
            if kind == "straight-line element":
                mbs.SetObjectParameter(item, "forceUserFunction", 0)
            else:
                mbs.SetObjectParameter(item, "activeConnector", False)
    if native:
        for item in classes.get("axial spring", []):
            mbs.SetObjectParameter(item, "springForceUserFunction", 0)
            mbs.SetObjectParameter(item, "force", 0.0)
    mbs.Assemble()
    return scene, {k: len(v) for k, v in classes.items()}


def us_per_step(scene, steps: int) -> float:
    h = scene.default_max_step_s
    settings = solver_settings(steps, 0.0, steps * h, scene.solver_options)
    start = time.process_time()
    scene.mbs.SolveDynamic(settings, updateInitialValues=True)
    return 1e6 * (time.process_time() - start) / steps


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="discrete_flexible")
    ap.add_argument("--points", type=int, default=5, help="mass points per sub-span")
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    times = {v: [] for v in VARIANTS}
    counts: dict[str, int] = {}
    for _ in range(args.repeats):
        for variant in VARIANTS:
            scene, counts_ = variant_scene(args.model, args.points, variant)
            counts = counts or counts_
            times[variant].append(us_per_step(scene, args.steps))
    title = f"{args.model}, N = {args.points} per sub-span, items: " + ", ".join(f"{k} {n}" for k, n in counts.items())
    return print_table(title, times, "full model", "µs/step (CPU, median)", "change against the full model [µs/step]")


def print_table(title: str, times: dict[str, list[float]], baseline: str, cost_header: str, change_header: str) -> str:
    """Print and return the markdown table of µs/step per variant: median, change against ``baseline``, runs."""
    base = statistics.median(times[baseline])
    lines = [title, "", f"| variant | {cost_header} | {change_header} | runs |", "|---|---:|---:|---|"]
    for variant, runs in times.items():
        med = statistics.median(runs)
        lines.append(f"| {variant} | {med:.1f} | {med - base:+.1f} | {', '.join(f'{r:.0f}' for r in runs)} |")
    text = "\n".join(lines)
    print(text)
    return text


if __name__ == "__main__":
    main()
