"""Every module of mmet_mb and viewer imports: a missing dependency is a failure named after the module.

The modules are found by walking the package folders on disk, not by a list, so a module added or moved
(e.g. into a new sub-package) is covered without editing this file.
"""

import importlib
import importlib.util
from pathlib import Path

import pytest

PACKAGES = ("mmet_mb", "viewer")


def package_dir(top: str) -> Path:
    """The folder `import top` would load, found without importing it."""
    spec = importlib.util.find_spec(top)
    assert spec is not None and spec.submodule_search_locations, f"{top} is not an importable package"
    return Path(list(spec.submodule_search_locations)[0])


def module_files() -> dict[str, Path]:
    """Dotted module name -> source file, for every .py file under the packages."""
    found = {}
    for top in PACKAGES:
        root = package_dir(top)
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root.parent).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


MODULES = module_files()


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_imports(name):
    importlib.import_module(name)


def test_discovery_sees_the_packages():
    """Guards the walk itself: an empty or wrong walk would make the test above pass vacuously."""
    assert {"mmet_mb", "mmet_mb.cli", "mmet_mb.builders", "viewer", "viewer.app"} <= set(MODULES)


@pytest.mark.parametrize("top", PACKAGES)
def test_every_source_folder_is_a_regular_package(top):
    """The wheel's package discovery (setuptools `find`) skips a folder without __init__.py, although
    it imports from the checkout as a namespace package: such a folder would be missing from the wheel."""
    root = package_dir(top)
    folders = {p.parent for p in root.rglob("*.py") if "__pycache__" not in p.parts}
    missing = sorted(str(f.relative_to(root.parent)) for f in folders if not (f / "__init__.py").is_file())
    assert not missing, f"source folders without __init__.py: {missing}"
