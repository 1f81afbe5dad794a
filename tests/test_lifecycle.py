"""A run's life cycle (issue 13): real signals, outputs that cannot be written, locks, stale files, divergence.

Signals are sent to a CLI subprocess whose SIGINT handler is reset to the default first (a shell that
starts a job in the background leaves SIGINT ignored, and an ignored SIGINT stays ignored).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mmet_mb import Parameters, Results, build, checkpoints, simulate
from mmet_mb.cli import main
from mmet_mb.errors import SimulationDiverged
from mmet_mb.files import OutputLock

CLI = [sys.executable, "-m", "mmet_mb.cli"]
# A cheap checkpointed run (cylindrical MMET, 0.25 s steps as in test_checkpoint.py): ≈ 4 s of CPU.
CHEAP = ["--model", "cylindrical_mmet", "--orbits", "3.01", "--set", "solver.max_step_s=0.25", "--no-progress"]


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(args, cwd):
    return subprocess.Popen([*CLI, *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)


def wait_for(path: Path, proc, timeout_s=240.0):
    deadline = time.time() + timeout_s
    while not path.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    assert path.exists(), f"{path} did not appear (rc {proc.poll()})"


def assert_same_run(a: Results, b: Results):
    assert np.array_equal(a.t, b.t)
    for name, var in a.ds.data_vars.items():
        assert np.array_equal(var.values, b.ds[name].values), name


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_integration_stops_cleanly(tmp_path, sig, code):
    """Issue 13, rows 'Ctrl-C (a real SIGINT) during integration' and 'SIGTERM during a run': the issue's
    command, signalled after its first checkpoint. It stops with 130 / 143 and one line naming the
    results and the --resume command; int.nc holds the samples so far (status interrupted, not diverged),
    the checkpoint is intact, and the resumed run completes and leaves no stale file."""
    args = ["run", "--model", "discrete_flexible", "--orbits", "3", "--checkpoint-every", "1", "--out", "int.nc",
            "--no-progress"]
    proc = start(args, tmp_path)
    wait_for(tmp_path / "int.checkpoint", proc)
    time.sleep(0.5)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert "int.nc" in lines[0] and lines[0].endswith(" --resume") and signal.Signals(sig).name in lines[0]
    partial = Results.load(tmp_path / "int.nc")
    assert partial.ds.attrs["status"] == "interrupted" and partial.ds.attrs["interrupted_by"] == signal.Signals(sig).name
    assert 1.0 <= partial.orbits[-1] < 3.0 and np.isfinite(partial["psi"].values).all()
    assert not (tmp_path / "int.partial.nc").exists()
    saved = checkpoints.read(tmp_path / "int.checkpoint")
    assert saved["k0"] % 400 == 0                              # a whole orbit (400 samples): Tn = 1 or 2
    resumed = subprocess.run([*CLI, *args, "--resume"], cwd=tmp_path, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    done = Results.load(tmp_path / "int.nc")
    assert done.ds.attrs["status"] == "complete" and done.orbits[-1] == pytest.approx(3.0)
    assert np.array_equal(done.t[:len(partial.t)], partial.t)
    assert np.array_equal(done["psi"].values[:len(partial.t)], partial["psi"].values)   # same samples, bit for bit
    assert sorted(p.name for p in tmp_path.iterdir()) == ["int.nc"]


def test_signal_handlers_are_restored_and_no_exception_reaches_exudyn():
    """In-process: a SIGINT delivered inside the solve ends the run as 'interrupted' at a sample (not a
    divergence), and simulate() puts the previous handler back."""
    before = signal.getsignal(signal.SIGINT)
    sent = []

    def torque(t, omega_rel):               # runs inside Exudyn's step: the signal arrives mid-solve
        if t > 3000.0 and not sent:
            sent.append(t)
            os.kill(os.getpid(), signal.SIGINT)
        return 1e5
    r = simulate(build("dumbbell_mmet", Parameters(), torque_function=torque), 1.0)
    assert r.ds.attrs["status"] == "interrupted" and r.ds.attrs["interrupted_by"] == "SIGINT"
    dt = r.ds.attrs["sample_interval_s"]
    assert sent[0] - dt < r.t[-1] <= sent[0] + dt          # stopped at the next sample
    assert np.allclose(np.diff(r.t), dt)
    assert signal.getsignal(signal.SIGINT) is before


def test_resume_removes_stale_partial_and_temporary_files(tmp_path, monkeypatch):
    """Issue 13, rows 'SIGKILL during a checkpoint write' (a hidden .checkpoint.*.tmp of 3 MB) and 'a stale
    .partial.nc stays after a successful --resume': the resumed run removes both."""
    common = ["run", *CHEAP, "--out", "run.nc", "--checkpoint-every", "0.5"]
    proc = start(common, tmp_path)
    wait_for(tmp_path / "run.checkpoint", proc)
    proc.kill()
    proc.communicate()
    tmp = tmp_path / ".run.checkpoint.0123456789ab.tmp"       # what a kill inside atomic_write leaves
    tmp.write_bytes(b"\0" * 3_000_000)
    (tmp_path / ".run.nc.a1b2c3d4e5f6.tmp").write_bytes(b"\0")
    (tmp_path / "run.partial.nc").write_bytes(b"old")
    other = tmp_path / ".run.checkpoint.notours.tmp"           # not a name atomic_write makes: kept
    other.write_bytes(b"x")
    monkeypatch.chdir(tmp_path)
    assert main([*common, "--resume"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [other.name, "run.nc"]


@pytest.fixture
def read_only_dir(tmp_path):
    """A folder nobody may write into: chmod for a normal user; root ignores modes, so chattr +i for root."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() == 0:
        if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode:
            pytest.skip("running as root without chattr +i: no folder is read-only")
        yield folder
        subprocess.run(["chattr", "-i", str(folder)], check=True)
    else:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)


@pytest.mark.parametrize("option", ["--out", "--checkpoint", "--figures"])
def test_unwritable_outputs_are_refused_before_integration(option, read_only_dir, tmp_path, capsys, monkeypatch):
    """Issue 13, row '--out / --checkpoint / --figures in a read-only folder': one line naming the option,
    exit 2, and no integration at all (simulate is never called)."""
    import mmet_mb.simulation
    monkeypatch.setattr(mmet_mb.simulation, "simulate", lambda *a, **k: pytest.fail("integration started"))
    paths = {"--out": str(tmp_path / "run.nc"), "--checkpoint": str(tmp_path / "run.checkpoint"),
             "--figures": str(tmp_path / "figs")}
    paths[option] = str(read_only_dir / ("figs" if option == "--figures" else "x" + Path(paths[option]).suffix))
    argv = ["run", "--model", "rigid_mmet", "--orbits", "400", "--checkpoint-every", "10", "--no-progress"]
    for name, value in paths.items():
        argv += [name, value]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith(f"mmet-mb: error: {option} ") and "cannot be written" in err


def test_a_failed_final_write_keeps_the_results_in_a_fallback(read_only_dir, capsys, monkeypatch):
    """The folder becomes read-only while the run computes: the results go to the temporary folder (beside
    the output is read-only too), the one-line error names that file, and it holds the whole run."""
    import tempfile

    import mmet_mb.simulation
    real = mmet_mb.simulation.simulate
    out = read_only_dir / "sub" / "run.nc"
    if os.geteuid() == 0:
        subprocess.run(["chattr", "-i", str(read_only_dir)], check=True)
    else:
        read_only_dir.chmod(0o755)

    def simulate_then_lock_folder(*args, **kwargs):
        results = real(*args, **kwargs)
        if os.geteuid() == 0:
            subprocess.run(["chattr", "+i", str(out.parent)], check=True)
        else:
            out.parent.chmod(0o555)
        return results
    monkeypatch.setattr(mmet_mb.simulation, "simulate", simulate_then_lock_folder)
    fallback = Path(tempfile.gettempdir()) / "mmet-mb-run.fallback.nc"
    fallback.unlink(missing_ok=True)
    try:
        assert main(["run", "--model", "dumbbell_mmet", "--orbits", "0.5", "--out", str(out), "--no-progress"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and f"cannot write {out}" in err and str(fallback) in err
        assert Results.load(fallback).orbits[-1] == pytest.approx(0.5)
    finally:
        fallback.unlink(missing_ok=True)
        if os.geteuid() == 0:
            subprocess.run(["chattr", "-i", str(out.parent)], check=True)
        else:
            out.parent.chmod(0o755)


def test_a_second_run_on_the_same_output_is_refused(tmp_path):
    """Issue 13, row 'two runs with the same --out at once': the second refuses with one line (lock file
    .run.nc.lock, held by the first until it ends, however it ends), also when only the checkpoint is
    shared; the first is unharmed (stopped by SIGTERM here: its samples are saved, its lock is gone)."""
    long_run = ["--model", "cylindrical_mmet", "--orbits", "300", "--set", "solver.max_step_s=0.25", "--no-progress"]
    first = start(["run", *long_run, "--out", "run.nc", "--checkpoint-every", "0.5"], tmp_path)
    try:
        wait_for(tmp_path / "run.checkpoint", first)
        second = subprocess.run([*CLI, "run", *CHEAP, "--out", "run.nc"], cwd=tmp_path, capture_output=True,
                                text=True)
        assert second.returncode == 2
        assert second.stderr.count("\n") == 1 and "--out run.nc is being written by another run" in second.stderr
        third = subprocess.run([*CLI, "run", *CHEAP, "--out", "other.nc", "--checkpoint", "run.checkpoint",
                                "--checkpoint-every", "1"], cwd=tmp_path, capture_output=True, text=True)
        assert third.returncode == 2 and "--checkpoint run.checkpoint is being written by another run" in third.stderr
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=120)
    assert first.returncode == 143
    assert Results.load(tmp_path / "run.nc").ds.attrs["status"] == "interrupted"
    assert not list(tmp_path.glob(".*.lock")) and not (tmp_path / "other.nc").exists()


def test_a_lock_dies_with_its_process(tmp_path):
    """flock: the operating system releases the lock of a killed process, so no stale lock blocks a rerun."""
    code = f"from mmet_mb.files import OutputLock; import time; OutputLock({str(tmp_path / 'run.nc')!r}); print(1, flush=True); time.sleep(60)"
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "1"
    with pytest.raises(OSError, match="being written by another run"):
        OutputLock(tmp_path / "run.nc")
    holder.kill()
    holder.wait()
    with OutputLock(tmp_path / "run.nc"):
        pass


@pytest.mark.parametrize("value", ["nan", "0", "-1", "inf"])
def test_checkpoint_every_out_of_range_is_one_line(value, tmp_path, capsys, monkeypatch):
    """Issue 13, row '--checkpoint-every nan / 0 / -1': one line naming the option and the allowed range."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--model", "rigid_mmet", "--checkpoint-every", value, "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("mmet-mb: error: --checkpoint-every") and "(0, 1e5]" in err
    assert list(tmp_path.iterdir()) == []


def test_a_divergence_in_the_first_chunk_keeps_the_samples_so_far():
    """Issue 13, 'Divergence': a torque law that turns NaN at t = 300 s, inside the first chunk (1/5 orbit
    ≈ 1190 s): the partial results hold the samples up to 300 s (not none), all finite."""
    def bad_torque(t, omega_rel):
        return float("nan") if t > 300.0 else 1e5
    with pytest.raises(SimulationDiverged) as err:
        simulate(build("dumbbell_mmet", Parameters(), torque_function=bad_torque), 1.0)
    partial = err.value.partial
    dt = partial.ds.attrs["sample_interval_s"]
    assert 300.0 - 2 * dt < partial.t[-1] <= 300.0 and len(partial.t) > 10
    assert np.isfinite(partial["psi"].values).all() and np.isfinite(partial["E_kin"].values).all()


def test_a_blow_up_is_cut_before_absurd_values_are_stored():
    """Issue 13, 'Divergence': RK44 at a 9.9 s step on the elastic tether, nine times the model's default
    step (1.1 s, chosen below RK44's stability limit of the axial mode), blows up within a few samples. The partial results stop before the first
    unphysical sample: every stored stress is below the Young's modulus (a strain < 100 %)."""
    p = Parameters()
    p.solver.max_step_s = 14.9
    with pytest.raises(SimulationDiverged) as err:
        simulate(build("massless_axial", p), 1.0)
    assert "\n" not in str(err.value)
    partial = err.value.partial
    assert len(partial.t) >= 1
    assert np.all(np.abs(partial["stress_max"].values) < p.tether.youngs_modulus_Pa)


@pytest.mark.slow
def test_kill_loop_five_moments(tmp_path):
    """Issue 13, acceptance 'kill loop' (small): bench/kill_loop.py with 5 seeded moments (SIGINT, SIGTERM,
    SIGKILL) of a checkpointed massless_axial run: every output readable, every --resume bit-identical to
    the uninterrupted run, no stale file left. The 20-moment figures are in BENCHMARKS.md."""
    script = Path(__file__).resolve().parent.parent / "bench" / "kill_loop.py"
    proc = subprocess.run([sys.executable, str(script), "--moments", "5", "--seed", "5", "--folder",
                           str(tmp_path / "loop")], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "outputs readable: 5/5" in proc.stdout and "resumes identical (bit for bit): 5/5" in proc.stdout
