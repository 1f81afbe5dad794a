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


def test_first_release_checkpoint_resumes_bit_identically():
    """A checkpoint of format 1 (hook states by list position), written by the first release (commit
    9635fbf) from massless_flexible with the reel L = L0 − 0.5 m/s·max(0, t − 300 s) at Tn = 0.2 of
    0.25: resuming it equals the uninterrupted run bit for bit (length command history, step integrals)."""
    from pathlib import Path

    from mmet_mb import Parameters

    def reel(t):
        return 50e3 - 0.5 * max(0.0, t - 300.0)
    path = Path(__file__).parent / "data" / "checkpoint_format1_massless_flexible.pkl"
    reference = simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25)
    resumed = simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25, resume=str(path))
    assert np.array_equal(reference.t, resumed.t)
    for name in ("psi", "axial_P1", "L_cmd", "E_dissipated", "W_reel", "W_motor", "body_position"):
        assert np.array_equal(reference[name].values, resumed[name].values), name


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
    with pytest.raises(ValueError, match="already has a pre-step hook named 'tether_step_integrals'"):
        scene.add_hook("tether_step_integrals", lambda mbs, t_s, t_end_s: None)
