"""The atomic writer and the progress bar: what a reader and a terminal see."""

import io
import os
import stat
import sys

import pytest

from mmet_mb.files import atomic_write
from mmet_mb.progress import progress_bar


@pytest.fixture
def umask_027():
    """A umask other than the common 022, so that a copied default cannot pass by chance."""
    old = os.umask(0o027)
    yield 0o027
    os.umask(old)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_atomic_write_gives_the_mode_of_a_normally_created_file(tmp_path, umask_027):
    normal = tmp_path / "normal.txt"
    normal.write_text("x")
    target = atomic_write(tmp_path / "new" / "data.txt", lambda tmp: open(tmp, "w").write("hello"))
    assert target.read_text() == "hello"
    assert _mode(target) == _mode(normal) == 0o666 & ~umask_027
    assert sorted(p.name for p in target.parent.iterdir()) == ["data.txt"]   # no temporary file left


def test_atomic_write_keeps_the_mode_when_the_writer_recreates_the_file(tmp_path, umask_027):
    def recreate(tmp):   # as a library that unlinks and creates its file 0o600 would
        os.unlink(tmp)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT, 0o600)
        os.write(fd, b"data")
        os.close(fd)
    target = atomic_write(tmp_path / "data.bin", recreate)
    assert target.read_bytes() == b"data" and _mode(target) == 0o666 & ~umask_027


def test_a_failing_writer_leaves_the_old_file_and_no_temporary_file(tmp_path):
    target = tmp_path / "data.txt"
    target.write_text("old")

    def fail(tmp):
        open(tmp, "w").write("half")
        raise OSError("disk full")
    with pytest.raises(OSError, match="disk full"):
        atomic_write(target, fail)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["data.txt"]


def test_atomic_write_replaces_an_existing_file(tmp_path):
    target = tmp_path / "data.txt"
    target.write_text("old")
    atomic_write(target, lambda tmp: open(tmp, "w").write("new"))
    assert target.read_text() == "new"


def test_progress_bar_only_when_asked_or_on_a_terminal(monkeypatch):
    assert progress_bar(10, progress=False, unit="s", desc="x") is None
    monkeypatch.setattr(sys, "stderr", io.StringIO())   # not a terminal
    assert progress_bar(10, progress=None, unit="s", desc="x") is None
    bar = progress_bar(10.0, progress=True, unit="case", desc="sweep a", initial=3)
    try:
        assert (bar.total, bar.n, bar.unit, bar.desc) == (10.0, 3, "case", "sweep a")
        bar.update(2)
        assert bar.n == 5
    finally:
        bar.close()
    assert "sweep a" in sys.stderr.getvalue()
