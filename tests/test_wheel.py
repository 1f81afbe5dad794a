"""The wheel is complete: built from the source tree, installed into a brand-new virtual environment, it
lists the models and runs a short simulation from a folder outside the checkout.

Slow (about 1-3 min): the new environment installs the dependencies from the package index.
"""

import os
import shutil
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

from mmet_mb import MODELS

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1200)]

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("mmet_mb", "viewer")
# Not part of the source: caches anywhere, and build output, run outputs and environments at the top
# (only there: mmet_mb/figures/ is a package, ./figures/ is the README main command's output).
CACHES = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", ".pytest_cache")
TOP_LEVEL_OUTPUT = {".git", "build", "dist", "out", "figures", "venv", ".venv"}


def not_source(folder, names):
    ignored = set(CACHES(folder, names))
    if Path(folder) == ROOT:
        ignored |= TOP_LEVEL_OUTPUT.intersection(names) | {n for n in names if n.endswith(".nc")}
    return ignored


def run(cmd, cwd, env, timeout_s=900):
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout_s)
    assert done.returncode == 0, f"{cmd} failed ({done.returncode}):\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def package_files() -> set[str]:
    """Every file under the package folders (sources and any data they read), as wheel paths."""
    return {p.relative_to(ROOT).as_posix() for top in PACKAGES for p in (ROOT / top).rglob("*")
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(wheel, venv python, venv bin folder, environment, a work folder outside the checkout)."""
    tmp = tmp_path_factory.mktemp("wheel")
    # Build from a copy: setuptools keeps build/lib between builds, so a module deleted from the checkout
    # could survive in a wheel built in place, and the checkout stays free of build output.
    source = tmp / "source"
    shutil.copytree(ROOT, source, ignore=not_source)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    run([sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "-w", str(tmp / "dist")], source, env)
    wheel, = (tmp / "dist").glob("mmet_mb-*.whl")

    env_dir = tmp / "venv"
    venv.EnvBuilder(with_pip=True, system_site_packages=False).create(env_dir)
    bin_dir = env_dir / "bin"
    python = bin_dir / "python"
    run([str(python), "-m", "pip", "install", "-q", str(wheel)], tmp, env)
    work = tmp / "elsewhere"
    work.mkdir()
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    return wheel, python, bin_dir, env, work


def test_wheel_holds_every_package_file(installed):
    wheel = installed[0]
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    missing = sorted(package_files() - names)
    assert not missing, f"files of the source tree missing from {wheel.name}: {missing}"
    assert any(n.endswith(".dist-info/entry_points.txt") for n in names)


def test_installed_wheel_is_consistent_and_imports_from_the_venv(installed):
    _, python, _, env, work = installed
    run([str(python), "-m", "pip", "check"], work, env)
    where = run([str(python), "-c", "import mmet_mb, viewer; print(mmet_mb.__file__); print(viewer.__file__)"],
                work, env).split()
    env_dir = python.parent.parent
    assert all(Path(p).resolve().is_relative_to(env_dir.resolve()) for p in where), where


def test_installed_wheel_imports_every_module(installed):
    """Every module shipped in the wheel imports with only the wheel's declared dependencies."""
    wheel, python, _, env, work = installed
    with zipfile.ZipFile(wheel) as archive:
        modules = sorted(n[:-3].replace("/", ".").removesuffix(".__init__") for n in archive.namelist()
                         if n.endswith(".py") and n.split("/")[0] in PACKAGES)
    script = ("import importlib, sys\nfailed = []\n"
              f"for name in {modules!r}:\n"
              "    try:\n        importlib.import_module(name)\n"
              "    except Exception as exc:\n        failed.append(f'{name}: {exc!r}')\n"
              "print('\\n'.join(failed)); sys.exit(1 if failed else 0)\n")
    run([str(python), "-c", script], work, env)


def test_installed_cli_lists_the_models_and_runs(installed):
    _, python, bin_dir, env, work = installed
    cli = str(bin_dir / "mmet-mb")
    listing = run([cli, "models"], work, env)
    assert all(name in listing for name in MODELS), listing
    run([cli, "run", "--model", "rigid_mmet", "--orbits", "0.1", "--out", "run.nc", "--figures", "figs"],
        work, env)
    end_orbits = run([str(python), "-c", "from mmet_mb import Results; print(Results.load('run.nc').orbits[-1])"],
                     work, env)
    assert float(end_orbits) == pytest.approx(0.1, abs=1e-9)   # the requested span, to float round-off
    assert list((work / "figs").glob("*.png"))
