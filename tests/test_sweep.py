"""Parameter sweeps: the sweep file's checks, the local pool and a Dask LocalCluster giving the same bits,
reuse of finished cases, failed cases, the gathered NetCDF and summary, the CLI and the example."""

import dataclasses
import importlib.util
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from mmet_mb import ParameterError, Parameters, SimulationDiverged
from mmet_mb.builders.rigid import payload_arm_m
from mmet_mb.cli import main
from mmet_mb.metrics import METRICS
from mmet_mb.sweep import load_sweep, parse_sweep, run_sweep
from png_support import COLOUR_CYCLE, colour_pixels

TORQUE_SWEEP = """
[sweep]
model = "dumbbell_mmet"
orbits = 0.1
name = "torque"

[base]
tether.length_m = 20000.0

[grid]
"motor.torque_Nm" = [5e4, 1e5, 2e5]
"""
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as local_cluster:
        yield local_cluster


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "torque.toml"
    path.write_text(TORQUE_SWEEP)
    return path


@pytest.fixture(scope="module")
def spec(sweep_file):
    return load_sweep(sweep_file)


@pytest.fixture(scope="module")
def local_run(spec, tmp_path_factory):
    return run_sweep(spec, tmp_path_factory.mktemp("local") / "torque", workers=2, progress=False)


@pytest.fixture(scope="module")
def dask_run(spec, cluster, tmp_path_factory):
    return run_sweep(spec, tmp_path_factory.mktemp("dask") / "torque", backend="dask",
                     address=cluster.scheduler_address, progress=False)


def case_files(outcome):
    return sorted((outcome.out_dir / "cases").glob("case_*.nc"))


# -- the sweep file ----------------------------------------------------------------------------------------
def test_grid_expands_to_the_cartesian_product_last_key_fastest():
    spec = parse_sweep({"sweep": {"model": "cylindrical_mmet", "orbits": 1},
                        "grid": {"motor": {"torque_Nm": [1e5, 2e5]}, "tether.length_m": [2e4, 3e4, 4e4]}})
    assert spec.swept == ["motor.torque_Nm", "tether.length_m"] and len(spec.cases) == 6
    assert spec.cases[1] == {"motor.torque_Nm": 1e5, "tether.length_m": 3e4}
    assert spec.cases[3] == {"motor.torque_Nm": 2e5, "tether.length_m": 2e4}
    assert parse_sweep(tomllib.loads(spec.to_toml()), default_name="x") == spec


def test_cases_tables_with_values_coerced_and_defaults_filled_in():
    spec = parse_sweep(tomllib.loads("""
        [sweep]
        model = "cylindrical_mmet"
        [base]
        tether.length_m = 20000
        [[cases]]
        motor.torque_Nm = 50000
        [[cases]]
        "motor.reaction" = "stator"
        "motor.torque_Nm" = 1e5
    """), default_name="from_file_stem")
    assert spec.name == "from_file_stem" and spec.orbits == 4.01
    assert spec.swept == ["motor.torque_Nm", "motor.reaction"]
    assert spec.base == {"tether.length_m": 20000.0} and isinstance(spec.base["tether.length_m"], float)
    assert spec.value(0, "motor.reaction") == "external"       # not overridden: the default
    assert spec.overrides(1) == {"tether.length_m": 2e4, "motor.reaction": "stator", "motor.torque_Nm": 1e5}


GOOD = '[sweep]\nmodel = "dumbbell_mmet"\norbits = 0.1\n'
GRID = '[grid]\n"motor.torque_Nm" = [1.0]\n'


@pytest.mark.parametrize("text, message", [
    ("[sweep]\norbits = 1\n" + GRID, r"\[sweep\] model is missing; choose one of: .*dumbbell_mmet"),
    ('[sweep]\nmodel = "nope"\n' + GRID, r"model = 'nope' is unknown"),
    (GOOD.replace("0.1", "-2") + GRID, r"\[sweep\] orbits = -2 is outside the allowed range"),
    (GOOD.replace("0.1", '"long"') + GRID, r"orbits = 'long' is not a number"),
    (GOOD + "[grid]\n", r"\[grid\] is empty"),
    (GOOD + '[grid]\n"motor.torque_Nm" = 1e5', r"\[grid\] motor.torque_Nm = 100000.0 must be a list"),
    (GOOD + '[grid]\n"motor.torque_Nm" = []', r"\[grid\] motor.torque_Nm is an empty list"),
    (GOOD + '[grid]\n"motor.torqe_Nm" = [1.0]', r"\[grid\] unknown parameter motor.torqe_Nm; allowed in \[motor\]"),
    (GOOD + "[base]\nmotr.mass_kg = 3.0\n" + GRID, r"\[base\] unknown parameter section 'motr'"),
    (GOOD + "[base]\nlength_m = 3.0\n" + GRID, r"\[base\] length_m = 3.0: write parameters as section.key"),
    (GOOD + '[grid]\n"motor.torque_Nm" = ["strong"]', r"\[grid\] motor.torque_Nm = 'strong' is not a valid float"),
    (GOOD + '[grid]\n"motor.torque_Nm" = [1e5, 2e9]',
     r"sweep case 1 \(motor.torque_Nm=2e\+09\): motor.torque_Nm = 2000000000.0 N m is outside the allowed range"),
    (GOOD + '[grid]\n"tether.length_m" = [1e6]', r"sweep case 0 .*below the Earth's surface"),
    (GOOD, r"needs a \[grid\] table or \[\[cases\]\]"),
    ("cases = []\n" + GOOD, r"\[\[cases\]\] is empty"),
    ("cases = 3\n" + GOOD, r"cases must be an array of tables"),
    (GOOD + GRID + '[[cases]]\n"motor.torque_Nm" = 1.0', r"both \[grid\] and \[\[cases\]\]"),
    (GOOD.replace("orbits", "orbit") + GRID, r"unknown key \[sweep\] orbit; allowed"),
    ('[sweeps]\nmodel = "x"', r"unknown table \[sweeps\]"),
    ("[sweep\nmodel = 1", r"is not valid TOML"),
])
def test_sweep_file_errors_are_one_line_and_name_the_key(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=message) as err:
        load_sweep(path)
    assert "\n" not in str(err.value)


# -- running ------------------------------------------------------------------------------------------------
def test_local_pool_and_dask_cluster_give_identical_results(local_run, dask_run):
    """Acceptance (issue 6): the same cases on the local pool and on a LocalCluster, bit for bit."""
    local, remote = case_files(local_run), case_files(dask_run)
    assert [p.name for p in local] == [p.name for p in remote] == ["case_0000.nc", "case_0001.nc", "case_0002.nc"]
    for a_path, b_path in zip(local, remote):
        a, b = xr.load_dataset(a_path), xr.load_dataset(b_path)
        numeric = [n for n, v in a.data_vars.items() if v.dtype.kind == "f"]
        assert set(numeric) == {n for n, v in b.data_vars.items() if v.dtype.kind == "f"}
        for name in numeric:
            assert np.array_equal(a[name].values, b[name].values), (a_path.name, name)
        assert a.attrs["sweep_case_key"] == b.attrs["sweep_case_key"]
    a, b = xr.load_dataset(local_run.sweep_path), xr.load_dataset(dask_run.sweep_path)
    series = [n for n, v in a.data_vars.items() if v.dims == ("case", "t")]
    assert "psi_dot" in series
    for name in series:
        assert np.array_equal(a[name].values, b[name].values), name
    metric_columns = [c for c in local_run.summary.columns if c in METRICS]
    assert local_run.summary[metric_columns].equals(dask_run.summary[metric_columns])


def test_combined_netcdf_has_the_case_dimension_and_coordinates(local_run):
    ds = xr.load_dataset(local_run.sweep_path)
    assert ds.sizes["case"] == 3 and list(ds["case"].values) == [0, 1, 2]
    assert list(ds["motor.torque_Nm"].values) == [5e4, 1e5, 2e5] and ds["motor.torque_Nm"].dims == ("case",)
    assert ds["psi_dot"].dims == ("case", "t") and ds["psi_dot"].attrs["units"] == "rad/s"
    assert np.isfinite(ds["psi_dot"].values).all() and ds.attrs["t_reference_case"] == 0
    assert list(ds["status"].values) == ["complete"] * 3
    single = xr.load_dataset(case_files(local_run)[1])
    assert np.array_equal(ds["psi_dot"].sel(case=1).values, single["psi_dot"].values)
    assert np.array_equal(ds["t"].values, single["t"].values)
    assert "motor.torque_Nm" in single.attrs["sweep_overrides"]
    recorded = parse_sweep(tomllib.loads(ds.attrs["sweep_toml"]))       # the sweep travels in the attributes
    assert recorded.cases == tuple({"motor.torque_Nm": v} for v in (5e4, 1e5, 2e5))


def test_summary_csv_has_one_row_per_case_with_the_metrics(local_run):
    table = pd.read_csv(local_run.summary_path)
    assert len(table) == 3 and list(table["motor.torque_Nm"]) == [5e4, 1e5, 2e5]
    assert {"case", "status", "message", "wall_s", "t_end_s", "reused", "in_sweep_nc",
            "psi_dot_end", "spin_rate_inertial_end", "energy_drift"} <= set(table.columns)
    assert (table["status"] == "complete").all() and (table["wall_s"] > 0).all()
    assert (table["energy_drift"] < 1e-8).all()          # rigid model: the books balance (measured ~3e-11)


def test_higher_torque_spins_up_faster_by_eulers_law(local_run):
    """The swept torque reaches the physics: Δψ̇ between cases = Δτ·t/I, I = 2 m_P d² (dumbbell point
    masses; the motor point mass adds no inertia). Gravity-gradient differences between the cases are
    ~1e-3 of that over Tn = 0.1 (measured agreement 2e-4); tolerance 1 %."""
    s = local_run.summary
    assert s["psi_dot_end"].is_monotonic_increasing and s["spin_rate_inertial_end"].is_monotonic_increasing
    p = Parameters()
    p.tether.length_m = 20e3
    inertia = 2 * p.payload.mass_kg * payload_arm_m(p) ** 2
    t_end = s["t_end_s"].iloc[0]
    gains = np.diff(s["psi_dot_end"].values)
    expected = np.diff(s["motor.torque_Nm"].values) * t_end / inertia
    np.testing.assert_allclose(gains, expected, rtol=1e-2)


def test_rerun_skips_finished_cases_and_reruns_changed_ones(local_run, spec, tmp_path):
    out = tmp_path / "torque"
    shutil.copytree(local_run.out_dir, out)
    before = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    again = run_sweep(spec, out, workers=2, progress=False)
    assert again.n_reused == 3 and list(again.summary["reused"]) == [True] * 3
    assert {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()} == before
    assert list(again.summary["wall_s"]) == list(local_run.summary["wall_s"])   # recorded in the case files
    changed = dataclasses.replace(spec, cases=spec.cases[:2] + ({"motor.torque_Nm": 3e5},))
    third = run_sweep(changed, out, backend="serial", progress=False)
    assert list(third.summary["reused"]) == [True, True, False]
    after = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    assert after["case_0000.nc"] == before["case_0000.nc"] and after["case_0002.nc"] != before["case_0002.nc"]
    assert third.summary["psi_dot_end"].iloc[2] > local_run.summary["psi_dot_end"].iloc[2]


def test_a_failing_case_is_reported_and_the_others_finish(spec, cluster, tmp_path):
    """A value that passed parsing but fails validation in the worker (the spec is edited after parsing)."""
    bad = dataclasses.replace(spec, cases=(spec.cases[0], {"motor.torque_Nm": 2e9}, spec.cases[2]))
    outcome = run_sweep(bad, tmp_path / "bad", backend="dask", address=cluster.scheduler_address, progress=False)
    s = outcome.summary
    assert list(s["status"]) == ["complete", "failed", "complete"]
    assert "motor.torque_Nm = 2000000000.0 N m is outside the allowed range" in s["message"].iloc[1]
    assert [p.name for p in case_files(outcome)] == ["case_0000.nc", "case_0002.nc"]
    ds = xr.load_dataset(outcome.sweep_path)
    assert np.isnan(ds["psi_dot"].sel(case=1).values).all() and np.isfinite(ds["psi_dot"].sel(case=2).values).all()
    assert list(s["in_sweep_nc"]) == [True, False, True] and np.isnan(s["psi_dot_end"].iloc[1])
    # the failure is retried on a rerun (it has no case file); the finished ones are reused
    rerun = run_sweep(bad, tmp_path / "bad", backend="serial", progress=False)
    assert list(rerun.summary["reused"]) == [True, False, True] and rerun.summary["status"].iloc[1] == "failed"


def test_a_diverged_case_keeps_its_partial_samples(spec, tmp_path, monkeypatch):
    """SimulationDiverged in a case: status diverged, its message, the partial results beside the cases."""
    import mmet_mb.simulation as simulation
    real = simulation.simulate

    def diverge_for_high_torque(scene, orbits, **kwargs):
        results = real(scene, orbits / 2, **kwargs)
        if scene.params.motor.torque_Nm > 1.5e5:
            raise SimulationDiverged("simulation of dumbbell_mmet diverged: a test's reason", partial=results)
        return real(scene, orbits, **kwargs)
    monkeypatch.setattr(simulation, "simulate", diverge_for_high_torque)
    outcome = run_sweep(spec, tmp_path / "div", backend="serial", progress=False)
    row = outcome.summary.iloc[2]
    assert row["status"] == "diverged" and row["message"].endswith("a test's reason")
    partial = xr.load_dataset(tmp_path / "div" / "cases" / "case_0002.partial.nc")
    half_run_samples = round(spec.orbits / 2 * Parameters().solver.samples_per_orbit) + 1   # t = 0 included
    assert partial.sizes["t"] == half_run_samples and not (tmp_path / "div" / "cases" / "case_0002.nc").exists()
    assert list(outcome.summary["status"][:2]) == ["complete", "complete"]


def test_cases_on_another_time_grid_get_nan_rows(cluster, tmp_path):
    """Documented: sweep.nc holds one t grid; a case sampled differently keeps its series in its own file."""
    spec = parse_sweep({"sweep": {"model": "cylindrical_mmet", "orbits": 0.05},
                        "cases": [{}, {"solver.samples_per_orbit": 800, "solver.pose_samples_per_orbit": 100}, {}]})
    outcome = run_sweep(spec, tmp_path / "grid", backend="dask", address=cluster.scheduler_address, progress=False)
    assert list(outcome.summary["status"]) == ["complete"] * 3
    assert list(outcome.summary["in_sweep_nc"]) == [True, False, True]
    ds = xr.load_dataset(outcome.sweep_path)
    assert list(ds["solver.samples_per_orbit"].values) == [400, 800, 400]
    assert np.isnan(ds["psi"].sel(case=1).values).all() and np.isfinite(ds["psi_dot_end"].sel(case=1).item())


def test_cli_sweep_on_a_cluster_and_one_line_errors(sweep_file, cluster, tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["sweep", str(sweep_file), "--out", str(out), "--dask", cluster.scheduler_address,
                 "--no-progress"]) == 0
    printed = capsys.readouterr().out
    spec = load_sweep(sweep_file)
    n = len(spec.cases)
    assert printed.startswith(f"sweep {spec.name}: {n} cases, {n} run, 0 reused, 0 failed")
    assert (out / "summary.csv").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text(TORQUE_SWEEP.replace("[5e4, 1e5, 2e5]", "5e4"))
    assert main(["sweep", str(bad), "--out", str(tmp_path / "x"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "[grid] motor.torque_Nm = 50000.0 must be a list" in err
    assert main(["sweep", str(sweep_file), "--dask", cluster.scheduler_address, "--workers", "2"]) == 2
    assert "--workers" in capsys.readouterr().err


def test_ctrl_c_stops_the_local_pool_and_gathers_the_finished_cases(spec, tmp_path, monkeypatch):
    """Ctrl-C while the local pool runs: its worker processes are ended (they ignore SIGINT themselves),
    the cases not finished are 'not run' in the summary, and KeyboardInterrupt reaches the caller."""
    import multiprocessing
    import mmet_mb.sweep.backends as backends
    real_row_of = backends._row_of

    def interrupt_after_the_first_case(result, task):
        real_row_of(result, task)
        raise KeyboardInterrupt
    monkeypatch.setattr(backends, "_row_of", interrupt_after_the_first_case)
    before = set(multiprocessing.active_children())
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, tmp_path / "stopped", workers=1, progress=False)
    assert not [p for p in multiprocessing.active_children() if p not in before]   # the pool's worker is gone
    summary = pd.read_csv(tmp_path / "stopped" / "summary.csv")
    assert list(summary["status"]) == ["not run"] * len(spec.cases)   # the interrupted row is not kept


def test_run_sweep_argument_errors(spec, tmp_path):
    with pytest.raises(ParameterError, match="backend = 'mpi' is unknown"):
        run_sweep(spec, tmp_path, backend="mpi")
    with pytest.raises(ParameterError, match="needs the scheduler's address"):
        run_sweep(spec, tmp_path, backend="dask")
    with pytest.raises(ParameterError, match="workers = 0"):
        run_sweep(spec, tmp_path, workers=0)
    (tmp_path / "file").write_text("")
    with pytest.raises(ParameterError, match="is not a folder"):
        run_sweep(spec, tmp_path / "file")


def test_sweep_torque_example(cluster, tmp_path):
    spec = importlib.util.spec_from_file_location("sweep_torque", EXAMPLES / "sweep_torque.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    png = module.main(out_dir=tmp_path / "example", orbits=0.05, dask_address=cluster.scheduler_address)
    summary = pd.read_csv(tmp_path / "example" / "summary.csv")
    # One ψ̇ curve per case across the left panel (~500 px wide), in the colour cycle's order; the
    # right panel adds its own to the first two colours only (measured 640–1360 pixels per colour).
    assert len(summary) <= len(COLOUR_CYCLE)
    for case, colour in zip(summary["case"], COLOUR_CYCLE):
        assert colour_pixels(png, colour) >= 150, f"case {case}: no curve in {png.name}"
    assert (summary["status"] == "complete").all() and summary["psi_dot_end"].is_monotonic_increasing
