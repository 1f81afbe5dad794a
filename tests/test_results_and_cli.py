"""Results files (NetCDF, atomic) and the command line: outputs, and one-line errors for bad input."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mmet_mb import Parameters, Results, build, simulate
from mmet_mb.cli import main
from mmet_mb.results import ResultsFileError

PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


@pytest.fixture(scope="module")
def short_run():
    p = Parameters()
    p.tether.length_m = 20e3
    return simulate(build("cylindrical_mmet", p), 0.3)


def test_netcdf_round_trip(short_run, tmp_path):
    path = short_run.save(tmp_path / "run.nc")
    back = Results.load(path)
    for name in ("psi", "R", "gamma", "H", "body_quaternion", "tether_position"):
        assert np.array_equal(back[name].values, short_run[name].values), name
    assert back.params == short_run.params                 # every parameter travels in the attributes
    assert back.params.tether.length_m == 20e3
    assert f'"exudyn=={back.ds.attrs["exudyn_version"]}"' in PYPROJECT.read_text()   # the pinned version
    assert list(back.ds["body"].values) == ["motor", "payload1", "payload2"]
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]   # no temporary left behind
    frame = back.to_pandas()
    assert {"psi", "psi_dot", "R", "E_kin"} <= set(frame.columns) and len(frame) == len(back.t)


def test_failed_save_leaves_nothing(short_run, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(type(short_run.ds), "to_netcdf", broken)
    with pytest.raises(OSError, match="disk full"):
        short_run.save(tmp_path / "run.nc")
    assert list(tmp_path.iterdir()) == []


def test_interrupted_run_keeps_a_valid_partial_file(tmp_path):
    """Ctrl-C (KeyboardInterrupt) during a run returns the samples so far, marked interrupted."""
    calls = []

    def interrupt(chunk):
        calls.append(chunk["t"][-1])
        if len(calls) == 3:
            raise KeyboardInterrupt
    r = simulate(build("dumbbell_mmet"), 1.0, on_chunk=interrupt)
    assert r.ds.attrs["status"] == "interrupted" and r.ds.attrs["interrupted"] == 1
    assert r.t[-1] == pytest.approx(calls[-1])
    back = Results.load(r.save(tmp_path / "partial.nc"))
    assert len(back.t) == len(r.t) and np.isfinite(back["psi"].values).all()


def test_load_rejects_missing_and_foreign_files(tmp_path):
    with pytest.raises(ResultsFileError, match="does not exist"):
        Results.load(tmp_path / "none.nc")
    (tmp_path / "junk.nc").write_text("not netcdf")
    with pytest.raises(ResultsFileError, match="not a readable NetCDF"):
        Results.load(tmp_path / "junk.nc")


def test_cli_run_and_figures(tmp_path, capsys):
    out = tmp_path / "run.nc"
    assert main(["run", "--model", "dumbbell_mmet", "--orbits", "4.01", "--out", str(out), "--no-progress",
                 "--figures", str(tmp_path / "figs")]) == 0
    r = Results.load(out)
    assert r.model == "dumbbell_mmet" and r.orbits[-1] == pytest.approx(4.01)
    names = sorted(p.name for p in (tmp_path / "figs").iterdir())
    # Thesis List of Figures, ch. 3: dumbbell MMET Tn = 4.01 → Figs. 3.18, 3.20, 3.21, 3.24.
    for number in ("3_18", "3_20", "3_21", "3_24"):
        assert any(n.startswith(f"fig_{number}_") for n in names), names
    assert main(["figures", str(out), "--out", str(tmp_path / "again")]) == 0
    assert len(list((tmp_path / "again").iterdir())) == len(names)


@pytest.mark.parametrize("argv, words", [
    (["run", "--model", "rigid_mmet", "--set", "orbit.eccentricity=1.5"], ["orbit.eccentricity", "[0, 1)"]),
    (["run", "--model", "rigid_mmet", "--set", "payload.mass_kg=0"], ["payload.mass_kg", "(0, inf)"]),
    (["run", "--model", "rigid_mmet", "--set", "tether.colour=red"], ["unknown parameter tether.colour"]),
    (["run", "--model", "rigid_mmet", "--set", "tether.length_m"], ["section.key=value"]),
    (["run", "--model", "rigid_mmet", "--out", "run.txt"], ["--out", ".nc"]),
    (["run", "--model", "rigid_mmet", "--params", "missing.toml"], ["cannot read parameter file"]),
    (["figures", "missing.nc"], ["missing.nc", "does not exist"]),
])
def test_cli_bad_input_one_line_error(argv, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("mmet-mb: error:")
    for word in words:
        assert word in err
    assert not list(tmp_path.glob("*.nc"))                  # nothing half-written


def test_cli_bad_orbits_and_model_are_usage_errors(tmp_path):
    """argparse reports these itself (exit 2, no traceback)."""
    for argv in (["run", "--model", "nope"], ["run", "--model", "rigid_mmet", "--orbits", "-1"]):
        proc = subprocess.run([sys.executable, "-m", "mmet_mb.cli", *argv], capture_output=True, text=True,
                              cwd=tmp_path)
        assert proc.returncode == 2 and "Traceback" not in proc.stderr
