"""Step-halving accuracy of a rigid model over a long run (default dumbbell_mmet, Tn = 400.01).

    python bench/accuracy_rigid_long.py [--model dumbbell_mmet] [--orbits 400.01]
"""

from __future__ import annotations

import argparse

from mmet_mb import build, simulate


def main(model: str = "dumbbell_mmet", orbits: float = 400.01) -> None:
    coarse = simulate(build(model), orbits, progress=False)
    h = coarse.ds.attrs["step_s"]
    fine = simulate(build(model), orbits, max_step_s=h / 2, progress=False)
    for name in ("psi", "psi_dot", "R", "theta"):
        diff = abs(float(fine[name][-1] - coarse[name][-1]))
        print(f"| {model} | {orbits} | {name} | {h:.3f} vs {h / 2:.3f} | {diff:.3e} | {float(coarse[name][-1]):.6g} |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="dumbbell_mmet")
    parser.add_argument("--orbits", type=float, default=400.01)
    args = parser.parse_args()
    main(args.model, args.orbits)
