"""The import layers of docs/architecture.md hold: the import-linter contracts in pyproject.toml pass.

Runs ``lint-imports`` on this checkout (not on whatever copy of mmet_mb is installed) and fails with its
report, which names each forbidden import and the line it is on.
"""

import os
import subprocess
import sys
from pathlib import Path

import importlinter  # noqa: F401  (in the test extra: an environment without it fails here, not silently)

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_are_kept():
    env = dict(os.environ)
    # grimp finds the packages on sys.path: put this checkout first.
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    run = subprocess.run(
        [sys.executable, "-c", "from importlinter.cli import lint_imports_command; lint_imports_command()",
         "--no-cache", "--no-logo", str(ROOT / "pyproject.toml")],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, f"import-linter contracts broken:\n{run.stdout}\n{run.stderr}"
    assert "0 broken" in run.stdout, run.stdout      # the contracts were read and checked
