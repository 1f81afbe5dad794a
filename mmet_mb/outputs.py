"""The files one ``mmet-mb run`` writes, handled so that nothing computed is lost.

- Before any work: every output (results, checkpoint, figures folder) is checked for writability, and
  the results file and the checkpoint are locked (:class:`mmet_mb.files.OutputLock`): a second run on
  the same output is refused with one line. Temporary files that killed writes left are removed.
- At the end: if the results file cannot be written, the results go to a fallback file (beside it, else
  in the temporary folder) and the one-line error names it.
"""

from __future__ import annotations

import shlex
import tempfile
from contextlib import ExitStack
from pathlib import Path

from . import checkpoints
from .files import OutputError, OutputLock, check_writable, remove_stale_temporaries


class RunOutputs:
    """The outputs of one run: ``out`` (.nc), its diverged-run ``partial``, the checkpoint, the figures."""

    def __init__(self, out: Path, checkpoint: Path | None = None, figures: Path | None = None):
        self.out, self.checkpoint, self.figures = Path(out), checkpoint, figures
        self.partial = self.out.with_suffix(".partial.nc")
        self._locks = ExitStack()

    def __enter__(self):
        check_writable(self.out, "--out")
        if self.checkpoint is not None:
            check_writable(self.checkpoint, "--checkpoint")
        if self.figures is not None:
            check_writable(self.figures, "--figures", folder=True)
        try:
            self._locks.enter_context(OutputLock(self.out, "--out"))
            if self.checkpoint is not None:
                self._locks.enter_context(OutputLock(self.checkpoint, "--checkpoint"))
        except BaseException:
            self._locks.close()
            raise
        for path in (self.out, self.partial, self.checkpoint):    # ours, now that we hold the locks
            if path is not None:
                remove_stale_temporaries(path)
        return self

    def __exit__(self, *exc):
        self._locks.close()

    def save(self, results, path: Path | None = None) -> Path:
        """Save ``results`` to ``path`` (default ``out``); if that fails, to a fallback file, and raise
        :class:`OutputError` naming both (the results are then kept, in the fallback)."""
        path = Path(path or self.out)
        try:
            return results.save(path)
        except OSError as err:
            why = err.strerror or type(err).__name__
            for fallback in (path.with_name(f"{path.stem}.fallback.nc"),
                             Path(tempfile.gettempdir()) / f"mmet-mb-{path.stem}.fallback.nc"):
                try:
                    results.save(fallback)
                except OSError:
                    continue
                raise OutputError(f"cannot write {path} ({why}); the results are in {fallback}") from None
            raise OutputError(f"cannot write {path} ({why}) nor a fallback beside it or in "
                              f"{tempfile.gettempdir()}: the results are lost") from None

    def finish(self, status: str) -> None:
        """After the results are saved: a complete run supersedes its checkpoint and an old partial file."""
        if status == "complete" and self.checkpoint is not None:
            checkpoints.remove(self.checkpoint)
        if status in ("complete", "interrupted"):
            self.partial.unlink(missing_ok=True)

    def interrupted_line(self, results, argv: list[str]) -> str:
        """One line: where the interrupted run's samples are and how to go on."""
        attrs = results.ds.attrs
        where = (f"interrupted by {attrs.get('interrupted_by', 'the user')} at Tn = {results.orbits[-1]:.6g}: "
                 f"{len(results.t)} samples in {self.out}")
        if self.checkpoint is not None and self.checkpoint.is_file():
            again = [a for a in argv if a != "--resume"] + ["--resume"]
            return f"{where}; continue with: {shlex.join(['mmet-mb', *again])}"
        if self.checkpoint is not None:
            return f"{where}; no checkpoint was written yet, so a rerun starts from t = 0"
        return f"{where}; add --checkpoint-every ORBITS to make a run resumable"
