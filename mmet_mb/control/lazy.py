"""The laws' access to their compiled formulas (control/kernels.py) without importing numba at build time.

Importing control/kernels.py imports numba (≈ 0.5–0.9 s), so a law takes its kernel on its first
evaluation, not when it is built: a model that only builds a controller's law (or never runs one) pays
nothing.
"""

from __future__ import annotations

import functools


def kernel(name: str) -> functools.cached_property:
    """A cached property (assign it in a class body) whose value is control/kernels.py's ``name``."""
    def load(self):
        from . import kernels
        return getattr(kernels, name)
    load.__doc__ = f"control/kernels.py's {name}, imported on first use."
    return functools.cached_property(load)
