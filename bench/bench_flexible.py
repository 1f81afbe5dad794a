"""Wall time and real-time factor of the six flexible models; cost against N and against stiffness.

Each case runs in its own process (so peak RSS is that run's). Tn = 4.01 is repeated and the median
quoted; the long discrete_flexible run (Tn = 400.01) runs once. Prints markdown tables and, with
``--write``, replaces the "Flexible models" section of BENCHMARKS.md (other sections are left alone).

    python bench/bench_flexible.py [--repeats 3] [--long] [--write]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

MODELS = ["massless_axial", "massless_axial_torsional", "massless_flexible",
          "discrete_axial", "discrete_axial_torsional", "discrete_flexible"]
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from mmet_mb.builders.tether import RK44_STABILITY, STEP_FRACTION  # noqa: E402
SECTION = "## Flexible models (issue 3)"

CASE = r"""
import json, os, resource, sys, time, warnings
from mmet_mb import Parameters, build, simulate
from mmet_mb.energy import audit_deviation_J
model, orbits, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
points, stiffness = int(sys.argv[4]), float(sys.argv[5])
p = Parameters()
p.discretisation.points_per_subspan = points
p.tether.youngs_modulus_Pa *= stiffness
scene = build(model, p)
t0, c0 = time.perf_counter(), time.process_time()
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    r = simulate(scene, orbits, progress=False)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
size = 0.0
if out != "-":
    r.save(out)
    size = os.path.getsize(out) / 1e6
d = r.ds
steps = r.t[-1] / d.attrs["step_s"]
print(json.dumps(dict(wall=wall, cpu=cpu, sim=float(r.t[-1]), steps=steps, step=d.attrs["step_s"],
                      rss_MB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, size_MB=size,
                      audit_J=audit_deviation_J(r), stress=float(d.attrs["stress_peak_Pa"]),
                      dofs=len(scene.mbs.systemData.GetODE2Coordinates()))))
"""


def run_case(model: str, orbits: float, points: int = 5, stiffness: float = 1.0, save: bool = True) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.nc") if save else "-"
        proc = subprocess.run([sys.executable, "-c", CASE, model, str(orbits), out, str(points), str(stiffness)],
                              capture_output=True, text=True, check=True, cwd=ROOT)
        return json.loads(proc.stdout.strip().splitlines()[-1])


def median_case(model, orbits, repeats, **kw) -> dict:
    runs = [run_case(model, orbits, **kw) for _ in range(repeats)]
    out = dict(runs[0])
    out["wall"] = statistics.median(r["wall"] for r in runs)
    out["cpu"] = statistics.median(r["cpu"] for r in runs)
    out["rss_MB"] = max(r["rss_MB"] for r in runs)
    return out


def models_table(repeats: int, long: bool) -> list[str]:
    lines = ["| model | Tn | step [s] | wall [s] | CPU [s] | real-time factor (CPU) | µs/step (CPU) | "
             "peak RSS [MB] | file [MB] | audit [J] | peak stress [Pa] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    cases = [(m, 4.01, repeats) for m in MODELS] + ([("discrete_flexible", 400.01, 1)] if long else [])
    for model, orbits, n in cases:
        r = median_case(model, orbits, n)
        lines.append(f"| {model} | {orbits} | {r['step']:.3f} | {r['wall']:.2f} | {r['cpu']:.2f} | "
                     f"{r['sim'] / r['cpu']:,.0f} | {1e6 * r['cpu'] / r['steps']:.0f} | {r['rss_MB']:.0f} | "
                     f"{r['size_MB']:.2f} | {r['audit_J']:.3g} | {r['stress']:.3g} |")
        print(lines[-1], flush=True)
    return lines


def points_table(repeats: int, orbits: float = 0.5) -> list[str]:
    lines = ["| N per sub-span | ODE2 coordinates | step [s] | µs/step (CPU) | CPU per orbit [s] | "
             "Tn = 4.01 [s] (extrapolated) | Tn = 400.01 [min] (extrapolated) |",
             "|---|---|---|---|---|---|---|"]
    for n_points in (5, 10, 20, 40):
        r = median_case("discrete_flexible", orbits, repeats, points=n_points, save=False)
        per_orbit = r["cpu"] / orbits
        lines.append(f"| {n_points} | {r['dofs']} | {r['step']:.3f} | {1e6 * r['cpu'] / r['steps']:.0f} | "
                     f"{per_orbit:.2f} | {4.01 * per_orbit:.1f} | {400.01 * per_orbit / 60:.1f} |")
        print(lines[-1], flush=True)
    return lines


def stiffness_table(repeats: int, orbits: float = 0.25) -> list[str]:
    lines = ["| E × | highest mode [rad/s] | step [s] | µs/step (CPU) | CPU per orbit [s] |",
             "|---|---|---|---|---|"]
    for factor in (1.0, 10.0, 100.0):
        r = median_case("discrete_flexible", orbits, repeats, stiffness=factor, save=False)
        w_axial = STEP_FRACTION * RK44_STABILITY / r["step"]
        lines.append(f"| {factor:g} | {w_axial:.2f} | {r['step']:.3f} | {1e6 * r['cpu'] / r['steps']:.0f} | "
                     f"{r['cpu'] / orbits:.2f} |")
        print(lines[-1], flush=True)
    return lines


def write_section(text: str) -> None:
    path = ROOT / "BENCHMARKS.md"
    old = path.read_text() if path.exists() else "# Benchmarks\n"
    pattern = re.compile(re.escape(SECTION) + r".*?(?=\n## |\Z)", re.S)
    new = pattern.sub(lambda _: text.rstrip() + "\n", old) if pattern.search(old) else old.rstrip() + "\n\n" + text
    path.write_text(new)


def main(repeats: int = 3, long: bool = False, write: bool = False) -> str:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    models = models_table(repeats, long)
    points = points_table(repeats)
    stiff = stiffness_table(repeats)
    text = "\n".join([SECTION, "", "`python bench/bench_flexible.py --long --write` (regenerates these tables).",
                      "", *models, "", "Cost against the number of mass points (discrete_flexible, Tn = 0.5):", "",
                      *points, "", "Cost against the axial stiffness (discrete_flexible, N = 5, Tn = 0.25; the "
                      "step follows the highest axial mode):", "", *stiff, ""])
    if write:
        write_section(text)
    return text


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--long", action="store_true", help="also discrete_flexible at Tn = 400.01")
    parser.add_argument("--write", action="store_true", help="replace the section in BENCHMARKS.md")
    args = parser.parse_args()
    main(args.repeats, args.long, args.write)
