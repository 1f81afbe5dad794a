"""Atomic file writing: a reader sees the old file or the complete new one, never a half-written one."""

from __future__ import annotations

import os
import secrets
from pathlib import Path
from typing import Any, Callable


def atomic_write(path: str | Path, write: Callable[[str], Any]) -> Path:
    """Call ``write(tmp)`` to fill a temporary file in ``path``'s folder, then rename it over ``path``.

    The folder is created if missing. The temporary file is created with mode 0o666 under the process'
    umask, as ``open(path, "w")`` would create ``path`` itself, and given that mode again after
    ``write`` (some writers replace the file). Its data, and then the folder, are flushed to disk
    (fsync) so that a crash leaves the old file or the new one. ``write`` gets the temporary path as
    text and may open it in any way (NetCDF, CSV, pickle). On any error the temporary file is removed
    and the error raised; ``path`` is untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{secrets.token_hex(6)}.tmp"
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
        _fsync(tmp)
        os.replace(tmp, path)
        if os.name == "posix":   # make the rename durable; Windows cannot open a folder as a file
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
