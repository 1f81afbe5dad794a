"""The one progress bar (tqdm) of simulations and sweeps."""

from __future__ import annotations

import sys


def progress_bar(total: float, *, progress: bool | None, unit: str, desc: str, initial: float = 0.0,
                 unit_scale: bool = False, leave: bool = True):
    """A tqdm bar on stderr, or None when ``progress`` is False.

    ``progress=None`` means: show it when stderr is a terminal (not in logs, pipes or tests). The caller
    updates it (``bar.update(n)``) and closes it.
    """
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm   # imported on demand: runs without a bar do not pay for it
    return tqdm(total=total, initial=initial, unit=unit, unit_scale=unit_scale, desc=desc, leave=leave)
