"""The examples run (python-control style: examples are exercised in CI)."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_kepler_example():
    # metres: the bound of test_rigid_models' Kepler test over Tn = 4.01 (RK44 at the rigid step: 8 cm
    # there, docs/model.md §7.1), which the shorter run here meets a fortiori
    assert load("kepler_check").main(1.0) < 1.0


def test_rigid_spinup_example():
    summary = load("rigid_mmet_spinup").main(0.5)
    key = "spin rate relative to the local vertical, end [rad/s]"
    assert summary[key] > summary["spin rate relative to the local vertical, start [rad/s]"]


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_every_example_has_a_docstring_and_main(path):
    text = path.read_text()
    assert text.lstrip().startswith('"""') and "def main(" in text


def test_beta_sweep_example(tmp_path):
    """The thesis' β comparison as a sweep (short: Tn = 0.3): every controller beats the uncontrolled run."""
    png = load("sweep_beta").main(0.3, tmp_path, workers=2)
    assert png.is_file()
    import pandas as pd
    table = pd.read_csv(tmp_path / "summary.csv").set_index("control.controller")
    for controller in ("flc", "fsmc", "smc"):
        assert table.loc[controller, "e_rms"] < table.loc["none", "e_rms"]


def test_massless_axial_example_balances_the_reel_work():
    """The 1 % reel-in of the example: the energy audit (reel work included) closes to 1e-3 of the reel's
    work, the bound of test_energy_audit (RK44's truncation error in the integrated powers)."""
    summary = load("massless_axial").main(0.3)
    W_reel = abs(summary["work done by the reel [J]"])
    assert W_reel > 0.0
    assert summary["energy audit, largest deviation [J]"] < 1e-3 * W_reel
