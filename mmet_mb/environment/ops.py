"""The arithmetic the environment's formulas are written in: numpy arrays or Exudyn symbolic expressions.

Each force law (J2, atmosphere, drag) is written once, over an ``ops`` namespace, and evaluated two ways:
with :data:`NUMPY` on sampled states (observables, energy audit, tests) and with :data:`SYMBOLIC` inside
Exudyn's symbolic user functions, which Exudyn evaluates in C++ at every solver stage (no Python call).
So the force the solver applies and the force the observables report are the same expression.

Exudyn evaluates a symbolic expression as a tree: a Python variable used twice is evaluated twice.
The formulas therefore keep shared factors outside vectors (``scalar * vector(...)`` evaluates the
scalar once; ``vector`` makes a 3-vector, (3, n) for numpy) and square with ``square`` (x once).
A vector used through ``norm`` (Exudyn's NormL2) is evaluated once, where its components, each indexed,
would be evaluated once per index; a component expression, on the other hand, costs only where it is used
(the drag laws work on components for that reason, drag.py).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import exudyn as exu

_esym = exu.symbolic

NUMPY = SimpleNamespace(
    name="numpy", sqrt=np.sqrt, exp=np.exp, abs=np.abs, sin=np.sin, cos=np.cos,
    where=np.where, const=float, square=np.square, pow=np.power,
    vector=lambda components: np.stack(np.broadcast_arrays(*components)),   # (3, n), or (3,) of numbers
    norm=lambda v: np.sqrt(np.sum(np.square(v), axis=0)),                 # of a (3, n) vector
    dot=lambda a, b: np.sum(a * b, axis=0))

SYMBOLIC = SimpleNamespace(
    # IfThenElse needs symbolic operands: constants are wrapped with const (esym.Real).
    name="symbolic", sqrt=_esym.sqrt, exp=_esym.exp, abs=_esym.abs, sin=_esym.sin, cos=_esym.cos,
    where=_esym.IfThenElse, const=_esym.Real, square=lambda x: _esym.pow(x, 2.0), pow=_esym.pow,
    vector=lambda components: _esym.Vector(list(components)),
    norm=lambda v: v.NormL2(), dot=lambda a, b: a * b)   # a symbolic vector times a vector: the dot product

__all__ = ["NUMPY", "SYMBOLIC"]
