"""Files a run writes: atomic replacement (a reader sees the old file or the complete new one, never a
half-written one), the clean-up of interrupted writes, a check that a path can be written before any work
is done, and a lock that keeps a second run off the same output."""

from __future__ import annotations

import os
import re
import secrets
from pathlib import Path
from typing import Any, Callable

from .errors import MmetError

try:
    import fcntl
except ImportError:           # Windows: msvcrt's byte-range lock instead
    fcntl = None
    import msvcrt


def temporary_name(path: Path) -> Path:
    """A fresh hidden temporary file name beside ``path`` (what :func:`atomic_write` writes first)."""
    return path.parent / f".{path.name}.{secrets.token_hex(6)}.tmp"


def remove_stale_temporaries(path: str | Path) -> list[Path]:
    """Delete the temporary files that interrupted writes of ``path`` left (a process killed inside
    :func:`atomic_write`); only safe while no other process writes ``path`` (hold its :class:`OutputLock`)."""
    path = Path(path)
    pattern = re.compile(rf"\.{re.escape(path.name)}\.[0-9a-f]{{12}}\.tmp")
    stale = [p for p in path.parent.glob(f".{path.name}.*.tmp") if pattern.fullmatch(p.name)] \
        if path.parent.is_dir() else []
    for p in stale:
        p.unlink(missing_ok=True)
    return stale


def atomic_write(path: str | Path, write: Callable[[str], Any], durable: bool = True) -> Path:
    """Call ``write(tmp)`` to fill a temporary file in ``path``'s folder, then rename it over ``path``.

    The folder is created if missing. The temporary file is created with mode 0o666 under the process'
    umask, as ``open(path, "w")`` would create ``path`` itself, and given that mode again after
    ``write`` (some writers replace the file). Its data, and then the folder, are flushed to disk
    (fsync) so that a crash leaves the old file or the new one. ``write`` gets the temporary path as
    text and may open it in any way (NetCDF, CSV, pickle). On any error the temporary file is removed
    and the error raised; ``path`` is untouched. ``durable=False`` skips the two flushes: the file then
    survives the death of the process at any moment but not necessarily a crash of the system.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(path)
    # O_EXCL: never reuse someone's file; mode 0o666 & ~umask without changing the process' umask
    # (os.umask is process-wide and would race with other threads).
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        mode = os.fstat(fd).st_mode & 0o777
    finally:
        os.close(fd)
    try:
        write(str(tmp))
        os.chmod(tmp, mode)
        if durable:
            _fsync(tmp)
        os.replace(tmp, path)
        if durable and os.name == "posix":   # make the rename durable; Windows cannot open a folder as a file
            _fsync(path.parent)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _fsync(name: Path) -> None:
    fd = os.open(name, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def check_writable(path: str | Path, what: str, folder: bool = False) -> None:
    """Raise :class:`OutputError` (one line naming ``what``) unless ``path`` (a file, or with ``folder`` a
    folder) can be written: its folder, or the nearest existing one above it, takes a new file."""
    path = Path(path)
    if path.is_dir() != folder and path.exists():
        kind = "is a directory" if not folder else "is not a directory"
        raise OutputError(f"{what} {path} {kind}")
    probe_in = path if folder and path.is_dir() else path.parent
    while not probe_in.exists() and probe_in != probe_in.parent:
        probe_in = probe_in.parent
    if not probe_in.is_dir():
        raise OutputError(f"{what} {path}: {probe_in} is not a directory")
    probe = temporary_name(probe_in / path.name)
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        probe.unlink()
    except OSError as err:
        raise OutputError(f"{what} {path} cannot be written ({probe_in}: {err.strerror or type(err).__name__})") \
            from None


class OutputError(MmetError, OSError):
    """An output path cannot be written, or another run is writing it."""


class OutputLock:
    """An exclusive lock on the outputs of one run: ``.NAME.lock`` beside ``path``, held until :meth:`release`
    (or the process' end, however it ends: the operating system drops the lock, so none goes stale).

    A second run on the same output is refused with one line (:class:`OutputError`).
    """

    def __init__(self, path: str | Path, what: str = "--out"):
        path = Path(path)
        self.path = path.parent / f".{path.name}.lock"
        self.fd = None
        path.parent.mkdir(parents=True, exist_ok=True)
        while self.fd is None:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            if not _try_lock(fd):
                os.close(fd)
                raise OutputError(f"{what} {path} is being written by another run (lock {self.path}); "
                                  "wait for it to finish or choose another output") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino   # not unlinked by its last owner
            except FileNotFoundError:
                same = False
            if same:
                self.fd = fd
            else:
                os.close(fd)

    def release(self) -> None:
        if self.fd is not None:
            try:
                self.path.unlink(missing_ok=True)   # while still held: an opener of the old file retries (above)
            except OSError:                         # Windows cannot delete an open file
                pass
            os.close(self.fd)
            self.fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def _try_lock(fd: int) -> bool:
    """Take an exclusive lock on the open file ``fd`` without waiting; False if another process holds it."""
    try:
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        else:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
    except OSError:
        return False
    return True
