"""Restartable state of a run: the Exudyn system state, the samples so far and the scene parts' own state.

Restoring sets the saved state as the system's initial configuration, so the next chunk integrates from
exactly the same numbers: RK44 runs resume bit-identically. Python-side state (length command, step
integrals, controller) is saved by name from ``scene.stateful`` (each part's ``get_state()``/``set_state()``);
the Exudyn restart file does not hold it.

Format 3 (incremental) is two files: ``PATH``, a small state file replaced atomically at each checkpoint
(system state, parts, the sample index, and how much of the sidecar belongs to it), and the sidecar
``PATH.<run id>.chunks``, to which each checkpoint appends only the samples since the previous one. A
reader takes the sidecar up to the length the state file names, so a write cut short (the process
killed while appending) leaves the previous checkpoint intact; the next write truncates the torn tail.
The cost of a checkpoint therefore no longer grows with the run.

Format 2 held all samples in one pickle and kept the parts by name; format 1 (the first release) kept
the pre-step hooks' states by list position (:func:`_parts_from_format_1`). Both are still read.
"""

from __future__ import annotations

import io
import os
import pickle
import secrets
import time
from dataclasses import dataclass, field
from pathlib import Path


from .errors import MmetError, ParameterError
from .files import atomic_write, remove_stale_temporaries
from .parameters import Parameters

FORMAT = 3
READABLE_FORMATS = (1, 2, 3)


class CheckpointError(MmetError, ValueError):
    """A checkpoint is missing, unreadable or belongs to another run."""


class Writer:
    """Writes the checkpoints of one run to ``path`` (format 3): appends the chunks not yet in the sidecar,
    then replaces the state file. ``fsync_every_s``: flush to disk at most this often (wall time, s)."""

    def __init__(self, path, fsync_every_s: float = 60.0, sidecar: str | None = None, length: int = 0,
                 scalar_chunks: int = 0, pose_chunks: int = 0):
        self.path = Path(path)
        self.sidecar = sidecar or f"{self.path.name}.{secrets.token_hex(4)}.chunks"
        self.length, self.scalar_chunks, self.pose_chunks = length, scalar_chunks, pose_chunks
        self.fsync_every_s = fsync_every_s
        self._last_flush = -float("inf")
        self._fresh = length == 0               # its first write makes older runs' sidecars stale

    def write(self, scene, grid, run) -> Path:
        durable = time.monotonic() - self._last_flush >= self.fsync_every_s
        new = (run.scalar_chunks[self.scalar_chunks:], run.pose_chunks[self.pose_chunks:],
               run.pose_times[self.pose_chunks:])
        record = pickle.dumps(new, protocol=pickle.HIGHEST_PROTOCOL)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        sidecar = self.path.parent / self.sidecar
        fd = os.open(sidecar, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            os.ftruncate(fd, self.length)                # a torn tail of an earlier, killed write
            os.lseek(fd, self.length, os.SEEK_SET)
            os.write(fd, record)
            if durable:
                os.fsync(fd)
        finally:
            os.close(fd)
        state = {
            "format": FORMAT, "model": scene.model, "parameters_toml": scene.params.to_toml(), "grid": grid,
            "k0": run.k0, "chunks": {"file": self.sidecar, "length": self.length + len(record)},
            "system_state": scene.mbs.systemData.GetSystemState(),
            "parts": {name: part.get_state() for name, part in scene.stateful.items()},
            "results_attrs": dict(scene.results_attrs),
        }

        def dump(tmp: str) -> None:
            with open(tmp, "wb") as f:
                pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
        atomic_write(self.path, dump, durable=durable)
        self.length += len(record)
        self.scalar_chunks, self.pose_chunks = len(run.scalar_chunks), len(run.pose_chunks)
        if durable:
            self._last_flush = time.monotonic()
        if self._fresh:
            self._fresh = False
            for old in sidecars(self.path):
                if old.name != self.sidecar:
                    old.unlink(missing_ok=True)
        return self.path


def sidecars(path) -> list[Path]:
    """The chunk files of the checkpoint ``path`` (format 3) in its folder."""
    path = Path(path)
    return sorted(path.parent.glob(f"{_glob_escape(path.name)}.*.chunks"))


def _glob_escape(name: str) -> str:
    return "".join(f"[{c}]" if c in "*?[" else c for c in name)


def remove(path) -> None:
    """Delete the checkpoint ``path``, its sidecars and the temporary files of interrupted writes."""
    path = Path(path)
    for sidecar in sidecars(path):
        sidecar.unlink(missing_ok=True)
    remove_stale_temporaries(path)
    path.unlink(missing_ok=True)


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


@dataclass
class Restored:
    """The run state a checkpoint holds: the next chunk's first sample, the samples so far, and a
    :class:`Writer` that continues the checkpoint's sidecar."""

    k0: int
    scalar_chunks: list = field(default_factory=list)
    pose_chunks: list = field(default_factory=list)
    pose_times: list = field(default_factory=list)
    writer: Writer | None = None


def _samples(path: Path, payload: dict) -> Restored:
    if payload["format"] < 3:                             # the samples are in the file (a _RunState)
        run = payload["run"]
        return Restored(run.k0, list(run.scalar_chunks), list(run.pose_chunks), list(run.pose_times),
                        Writer(path))
    info = payload["chunks"]
    sidecar = path.parent / info["file"]
    try:
        with open(sidecar, "rb") as f:
            data = f.read(info["length"])
    except OSError as err:
        raise CheckpointError(f"checkpoint {path}: its samples file {sidecar.name} is not readable "
                              f"({type(err).__name__})") from None
    if len(data) != info["length"]:
        raise CheckpointError(f"checkpoint {path}: its samples file {sidecar.name} is shorter than recorded")
    restored = Restored(payload["k0"])
    stream = io.BytesIO(data)
    while stream.tell() < len(data):
        scalars, poses, pose_times = pickle.load(stream)
        restored.scalar_chunks += scalars
        restored.pose_chunks += poses
        restored.pose_times += pose_times
    restored.writer = Writer(path, sidecar=info["file"], length=info["length"],
                             scalar_chunks=len(restored.scalar_chunks), pose_chunks=len(restored.pose_chunks))
    return restored


def restore(path, scene, grid) -> Restored:
    """Put the saved state into ``scene`` and return the run state to continue from."""
    path = Path(path)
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
    restored = _samples(path, payload)                   # before the scene changes: it may fail
    scene.restore_state(payload["system_state"], parts)
    scene.results_attrs.update(payload["results_attrs"])
    return restored
