"""Cost of one control-law evaluation, printed as a markdown table for BENCHMARKS.md.

Each figure is the median over repeats of the mean time per call within a
repeat; the controllers run with their default gains at a mid-range input
(e = 0.04 rad, ec = 2e-4 rad/s, xi_dot = 0.1 m/s).

    python -m bench.bench_controllers      (from the repository root)
"""

from __future__ import annotations

import platform
import statistics
import time
import timeit

import numpy as np
import skfuzzy

from mmet_mb.control import FuzzyController
from mmet_mb.control.flc import _lookup_table
from mmet_mb.control.loop import make_law
from mmet_mb.parameters import Parameters


def per_call_us(stmt: str, namespace: dict, number: int, repeats: int) -> float:
    timer = timeit.Timer(stmt, globals=namespace)
    return statistics.median(t / number for t in timer.repeat(repeat=repeats, number=number)) * 1e6


def main() -> None:
    _lookup_table.cache_clear()  # time the one-off table build too
    start = time.perf_counter()
    control = Parameters().control              # the default gains; fsmc weight beta = 0.5
    flc = FuzzyController(control.K_e, control.K_ec, control.K_u)
    build_ms = (time.perf_counter() - start) * 1e3
    fsmc = make_law(control, Parameters().tether.axial_stiffness_N_m)
    smc = fsmc.smc
    namespace = {"flc": flc, "smc": smc, "fsmc": fsmc, "e": 0.04, "ec": 2e-4, "xi": 0.1}
    flc.evaluate_skfuzzy(0.04, 2e-4)  # build the scikit-fuzzy system outside the timing

    rows = [
        ("FLC, lookup table (`FuzzyController.__call__`)", per_call_us("flc(e, ec)", namespace, 100_000, 7)),
        ("FLC, scikit-fuzzy (`evaluate_skfuzzy`)", per_call_us("flc.evaluate_skfuzzy(e, ec)", namespace, 20, 5)),
        ("SkyhookSMC", per_call_us("smc(e, ec, xi)", namespace, 100_000, 7)),
        ("HybridFSMC, beta = 0.5", per_call_us("fsmc(e, ec, xi)", namespace, 100_000, 7)),
    ]
    print(f"Python {platform.python_version()}, numpy {np.__version__}, scikit-fuzzy {skfuzzy.__version__}, "
          f"{platform.machine()}; lookup table {flc.resolution}x{flc.resolution}, "
          f"built once in {build_ms:.0f} ms\n")
    print("| controller | µs per call (median) |")
    print("|---|---:|")
    for name, us in rows:
        print(f"| {name} | {us:,.2f} |")


if __name__ == "__main__":
    main()
