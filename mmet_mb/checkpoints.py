"""Restartable state of a run: the Exudyn system state, the samples so far and the scene parts' own state.

Written atomically (files.atomic_write) at chunk ends. Restoring sets the saved state as the system's
initial configuration, so the next chunk integrates from exactly the same numbers: RK44 runs resume
bit-identically. Python-side state (length command, step integrals, controller) is saved by name from
``scene.stateful`` (each part's ``get_state()``/``set_state()``); the Exudyn restart file does not hold it.

Format 2 keeps the parts by name; format 1 (the first release) kept the pre-step hooks' states by list
position and is still read (:func:`_parts_from_format_1`).
"""

from __future__ import annotations

import pickle
from pathlib import Path

import exudyn as exu

from .errors import MmetError, ParameterError
from .files import atomic_write
from .parameters import Parameters

FORMAT = 2
READABLE_FORMATS = (1, 2)


class CheckpointError(MmetError, ValueError):
    """A checkpoint is missing, unreadable or belongs to another run."""


def write(path, scene, grid, run) -> Path:
    payload = {
        "format": FORMAT, "model": scene.model, "parameters_toml": scene.params.to_toml(), "grid": grid,
        "run": run, "system_state": scene.mbs.systemData.GetSystemState(),
        "parts": {name: part.get_state() for name, part in scene.stateful.items()},
        "results_attrs": dict(scene.results_attrs),
    }

    def dump(tmp: str) -> None:
        with open(tmp, "wb") as f:
            pickle.dump(payload, f, protocol=pickle.HIGHEST_PROTOCOL)
    return atomic_write(path, dump)


def read(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        with open(path, "rb") as f:
            payload = pickle.load(f)
    except Exception as err:
        raise CheckpointError(f"checkpoint {path} is not readable ({type(err).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") not in READABLE_FORMATS:
        raise CheckpointError(f"checkpoint {path} is not an mmet_mb checkpoint of format {FORMAT}")
    if payload["format"] == 1:
        payload["parts"], payload["results_attrs"] = _parts_from_format_1(payload.pop("hooks"))
    return payload


def _parts_from_format_1(hooks: list) -> tuple[dict, dict]:
    """Format 1 held the hooks' states by position: the flexible builders' one tether hook first (length
    command, step integrals, stress flag and the results' attrs in one dict), then the controller's."""
    parts, attrs = {}, {}
    rest = list(hooks)
    if rest and isinstance(rest[0], dict) and "command" in rest[0]:
        tether = rest.pop(0)
        parts["length_command"] = tether["command"]
        parts["tether_step_integrals"] = {key: tether[key] for key in ("E_diss", "W_reel", "W_motor")}
        parts["stress_monitor"] = {"warned": tether["warned"]}
        attrs = tether["attrs"]
    if rest and rest[0] is not None:
        parts["controller"] = rest[0]
    return parts, attrs


def _same_parameters(saved_toml: str, params: Parameters) -> bool:
    """Whether the checkpoint's parameters are ``params``, compared as read back (so that a file written
    before a parameter was retired, such as solver.method, still matches)."""
    if saved_toml == params.to_toml():
        return True
    try:
        return Parameters.from_toml_string(saved_toml).to_toml() == params.to_toml()
    except ParameterError:
        return False


def restore(path, scene, grid):
    """Put the saved state into ``scene`` and return the run state to continue from."""
    payload = read(path)
    if payload["model"] != scene.model or not _same_parameters(payload["parameters_toml"], scene.params):
        raise CheckpointError(f"checkpoint {path} was written by another model or other parameters")
    saved = payload["grid"]
    if (saved.sample_interval_s, saved.steps_per_sample, saved.chunk_samples) != (
            grid.sample_interval_s, grid.steps_per_sample, grid.chunk_samples):
        raise CheckpointError(f"checkpoint {path} was written with another time grid")
    parts = payload["parts"]
    if set(parts) != set(scene.stateful):
        raise CheckpointError(f"checkpoint {path} carries the parts {sorted(parts)}, the scene has "
                              f"{sorted(scene.stateful)}")
    scene.mbs.systemData.SetSystemState(payload["system_state"], configuration=exu.ConfigurationType.Initial)
    scene.mbs.systemData.SetSystemState(payload["system_state"], configuration=exu.ConfigurationType.Current)
    for name, state in parts.items():
        scene.stateful[name].set_state(state)
    scene.results_attrs.update(payload["results_attrs"])
    return payload["run"]
