"""The long fuzz profile (issue 13): thousands of parameter sets and parameter files, random seeds.

    python bench/fuzz_long.py [--examples 2000] [--seed N]

Runs tests/test_fuzz_*.py under the ``long`` Hypothesis profile (``--examples`` cases per test; each
parameter case builds and runs 3 steps) and prints how many cases ended how, per model: ``ran``,
``ParameterError`` or ``SimulationDiverged``. A failing case is reported by pytest/Hypothesis with its
shrunk example and the seed to reproduce it (``--seed``). Takes about 0.1-0.3 s of CPU per parameter case.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]


class _Report:
    """Prints the outcome counts that tests/fuzz_support.py collected, at the end of the session."""

    def pytest_sessionfinish(self, session):
        from fuzz_support import OUTCOMES
        total = sum(OUTCOMES.values())
        print(f"\n{total} cases:")
        for (what, outcome), count in sorted(OUTCOMES.items()):
            print(f"  {what:<26} {outcome:<20} {count}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=2000, help="cases per fuzz test (default 2000)")
    parser.add_argument("--seed", type=int, help="Hypothesis seed (default: random)")
    parser.add_argument("--profile", choices=("long", "ci"), default="long",
                        help="ci: the CI profile's cases instead (counts them; --examples is then ignored)")
    args = parser.parse_args()
    os.environ["MMET_FUZZ_PROFILE"] = args.profile
    os.environ["MMET_FUZZ_EXAMPLES"] = str(args.examples)
    import pytest
    argv = ["-q", "-p", "no:cacheprovider", "--hypothesis-show-statistics", "-o", "addopts=",
            str(ROOT / "tests" / "test_fuzz_parameters.py"), str(ROOT / "tests" / "test_fuzz_toml.py")]
    if args.seed is not None:
        argv.append(f"--hypothesis-seed={args.seed}")
    start_cpu, start = time.process_time(), time.perf_counter()
    code = pytest.main(argv, plugins=[_Report()])
    print(f"CPU {time.process_time() - start_cpu:.0f} s, wall {time.perf_counter() - start:.0f} s, "
          f"load average {os.getloadavg()[0]:.1f}")
    return int(code)


if __name__ == "__main__":
    sys.exit(main())
