"""Checkpoint and resume: the resumed run equals the uninterrupted one bit for bit (RK44, fixed step)."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from mmet_mb import Results, build, simulate
from mmet_mb.checkpoints import CheckpointError
from mmet_mb.simulation import Checkpoint

NAMES = ("psi", "R", "gamma", "E_kin", "W_motor", "H", "body_position")


def assert_identical(a, b):
    assert np.array_equal(a.t, b.t)
    for name in NAMES:
        assert np.array_equal(a[name].values, b[name].values), name


def test_resume_equals_uninterrupted(tmp_path):
    reference = simulate(build("cylindrical_mmet"), 2.01)
    path = tmp_path / "run.checkpoint"
    simulate(build("cylindrical_mmet"), 2.01, checkpoint=Checkpoint(str(path), 0.5))
    assert path.is_file()                                   # the last one, at Tn = 1.5
    resumed = simulate(build("cylindrical_mmet"), 2.01, resume=str(path))
    assert_identical(reference, resumed)


def test_resume_refuses_another_run(tmp_path):
    path = tmp_path / "run.checkpoint"
    simulate(build("cylindrical_mmet"), 1.01, checkpoint=Checkpoint(str(path), 0.5))
    with pytest.raises(CheckpointError, match="another model"):
        simulate(build("dumbbell_mmet"), 1.01, resume=str(path))
    with pytest.raises(CheckpointError, match="does not exist"):
        simulate(build("cylindrical_mmet"), 1.01, resume=str(tmp_path / "none"))


def test_killed_run_resumes_from_its_last_checkpoint(tmp_path):
    """SIGKILL a CLI run after its first checkpoint; --resume then finishes it and equals the clean run."""
    common = ["--model", "cylindrical_mmet", "--orbits", "3.01", "--set", "solver.max_step_s=0.25", "--no-progress"]
    clean = tmp_path / "clean.nc"
    subprocess.run([sys.executable, "-m", "mmet_mb.cli", "run", *common, "--out", str(clean)], check=True)
    out = tmp_path / "killed.nc"
    ckpt = tmp_path / "killed.checkpoint"
    proc = subprocess.Popen([sys.executable, "-m", "mmet_mb.cli", "run", *common, "--out", str(out),
                             "--checkpoint-every", "0.5"])
    deadline = time.time() + 120
    while not ckpt.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert ckpt.exists() and not out.exists()
    subprocess.run([sys.executable, "-m", "mmet_mb.cli", "run", *common, "--out", str(out), "--resume",
                    "--checkpoint-every", "0.5"], check=True)
    assert_identical(Results.load(clean), Results.load(out))
    assert not ckpt.exists()                                # superseded by the complete results file


def test_first_release_checkpoint_resumes():
    """A checkpoint of format 1 (hook states by list position), written by the first release (commit
    9635fbf) from massless_flexible with the reel L = L0 − 0.5 m/s·max(0, t − 300 s) at Tn = 0.2 of
    0.25, is still read and resumed (length command history, step integrals). It was written before the
    flexible models' numerics changed (63ca5ed: rotor gravity on 4 points, EigenSparse), so its first
    Tn = 0.2 are the old numerics' samples: against today's uninterrupted run it agrees to the tolerance
    accepted for that change, 1e-7 of each quantity's largest magnitude (measured: ≤ 3e-9), and the
    commanded length, a pure function of t, exactly. Bit identity of a resume is tested on fresh
    checkpoints (formats 2 and 3) above and below."""
    from pathlib import Path

    from mmet_mb import Parameters

    def reel(t):
        return 50e3 - 0.5 * max(0.0, t - 300.0)
    path = Path(__file__).parent / "data" / "checkpoint_format1_massless_flexible.pkl"
    reference = simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25)
    resumed = simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25, resume=str(path))
    assert np.array_equal(reference.t, resumed.t)
    assert np.array_equal(reference["L_cmd"].values, resumed["L_cmd"].values)
    for name in ("psi", "axial_P1", "E_dissipated", "W_reel", "W_motor", "body_position"):
        a, b = reference[name].values, resumed[name].values
        assert np.max(np.abs(a - b)) <= 1e-7 * np.max(np.abs(a)), name


def test_checkpoint_parts_are_matched_by_name(tmp_path):
    """Stateful parts are saved and restored by name: a scene with a part the checkpoint lacks is refused,
    and two parts (or hooks) cannot share a name."""
    path = tmp_path / "run.checkpoint"
    simulate(build("massless_axial"), 0.25, checkpoint=Checkpoint(str(path), 0.1))
    scene = build("massless_axial")
    assert set(scene.stateful) == {"length_command", "tether_step_integrals", "stress_monitor"}

    class Counter:
        def get_state(self):
            return 0

        def set_state(self, state):
            pass
    scene.add_stateful("counter", Counter())
    with pytest.raises(CheckpointError, match="carries the parts"):
        simulate(scene, 0.25, resume=str(path))
    with pytest.raises(ValueError, match="already has a stateful part named 'counter'"):
        scene.add_stateful("counter", Counter())
    scene.add_hook("probe", lambda mbs, t_s, t_end_s: None)
    with pytest.raises(ValueError, match="already has a pre-step hook named 'probe'"):
        scene.add_hook("probe", lambda mbs, t_s, t_end_s: None)


def test_format2_checkpoint_resumes_bit_identically():
    """A checkpoint of format 2 (all samples in one pickle), written by main at a35c6c0 from massless_axial
    at Tn = 0.2 of 0.25: resuming it with the incremental format's reader equals the uninterrupted run."""
    from pathlib import Path
    path = Path(__file__).parent / "data" / "checkpoint_format2_massless_axial.pkl"
    reference = simulate(build("massless_axial"), 0.25)
    resumed = simulate(build("massless_axial"), 0.25, resume=str(path))
    assert_identical(reference, resumed)
    for name in ("axial_P1", "E_dissipated", "W_reel", "stress_max"):
        assert np.array_equal(reference[name].values, resumed[name].values), name


def test_a_checkpoint_appends_only_the_new_samples(tmp_path):
    """Format 3: every checkpoint appends the chunks since the previous one to the sidecar and replaces a
    small state file, so its cost does not grow with the run; a torn append (a kill mid-write) is cut off
    by the next write and never read; the resumed run is bit-identical."""
    import pickle
    from mmet_mb import checkpoints
    path = tmp_path / "run.checkpoint"
    sizes = []

    class Spy(checkpoints.Writer):
        def write(self, scene, grid, run):
            out = super().write(scene, grid, run)
            sizes.append((path.stat().st_size, self.length, len(run.scalar_chunks)))
            return out
    scene = build("cylindrical_mmet")
    writer = Spy(path)
    from mmet_mb import simulation
    original = simulation.checkpoints.Writer
    simulation.checkpoints.Writer = lambda *a, **k: writer
    try:
        simulate(scene, 2.01, checkpoint=Checkpoint(str(path), 0.2))
    finally:
        simulation.checkpoints.Writer = original
    assert len(sizes) == 10                                  # Tn = 0.2, 0.4, …, 2.0
    state_sizes = [s[0] for s in sizes]
    assert max(state_sizes) - min(state_sizes) < 200          # the state file does not grow with the samples
    appended = np.diff([0] + [s[1] for s in sizes])
    assert np.ptp(appended[1:]) < 0.05 * appended[1:].mean()  # equal appends: one chunk each (1/5 orbit)
    payload = checkpoints.read(path)
    sidecar = tmp_path / payload["chunks"]["file"]
    assert sidecar.stat().st_size == payload["chunks"]["length"] == sizes[-1][1]
    with open(sidecar, "ab") as f:                           # a torn append of a killed process
        f.write(pickle.dumps("half")[:5])
    reference = simulate(build("cylindrical_mmet"), 2.01)
    resumed = simulate(build("cylindrical_mmet"), 2.01, resume=str(path), checkpoint=Checkpoint(str(path), 0.2))
    assert_identical(reference, resumed)
