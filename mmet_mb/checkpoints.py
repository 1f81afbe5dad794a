"""Restartable state of a run: the Exudyn system state, the samples so far and the hooks' own state.

Written atomically (temporary file + rename) at chunk ends. Restoring sets the saved state as the
system's initial configuration, so the next chunk integrates from exactly the same numbers: RK44 runs
resume bit-identically. Python-side state (controllers, length commands) is saved through the hooks'
``get_state()``/``set_state()`` methods; the Exudyn restart file does not hold it.
"""

from __future__ import annotations

import os
import pickle
import tempfile
from pathlib import Path

import exudyn as exu

from .errors import MmetError

FORMAT = 1


class CheckpointError(MmetError, ValueError):
    """A checkpoint is missing, unreadable or belongs to another run."""


def _hook_states(scene) -> list:
    return [hook.get_state() if hasattr(hook, "get_state") else None for hook in scene.prestep_hooks]


def write(path, scene, grid, run) -> Path:
    path = Path(path)
    payload = {
        "format": FORMAT, "model": scene.model, "parameters_toml": scene.params.to_toml(), "grid": grid,
        "run": run, "system_state": scene.mbs.systemData.GetSystemState(), "hooks": _hook_states(scene),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump(payload, f, protocol=pickle.HIGHEST_PROTOCOL)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        with open(path, "rb") as f:
            payload = pickle.load(f)
    except Exception as err:
        raise CheckpointError(f"checkpoint {path} is not readable ({type(err).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {path} is not an mmet_mb checkpoint of format {FORMAT}")
    return payload


def restore(path, scene, grid):
    """Put the saved state into ``scene`` and return the run state to continue from."""
    payload = read(path)
    if payload["model"] != scene.model or payload["parameters_toml"] != scene.params.to_toml():
        raise CheckpointError(f"checkpoint {path} was written by another model or other parameters")
    saved = payload["grid"]
    if (saved.sample_interval_s, saved.steps_per_sample, saved.chunk_samples) != (
            grid.sample_interval_s, grid.steps_per_sample, grid.chunk_samples):
        raise CheckpointError(f"checkpoint {path} was written with another time grid")
    scene.mbs.systemData.SetSystemState(payload["system_state"], configuration=exu.ConfigurationType.Initial)
    scene.mbs.systemData.SetSystemState(payload["system_state"], configuration=exu.ConfigurationType.Current)
    for hook, state in zip(scene.prestep_hooks, payload["hooks"]):
        if state is not None:
            hook.set_state(state)
    return payload["run"]
