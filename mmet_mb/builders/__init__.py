"""Scene builders, one per thesis model family, and the registry the CLI and sweeps use."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import ParameterError
from ..parameters import Parameters
from ..scene import Scene
from . import rigid, point_mass


@dataclass(frozen=True)
class ModelInfo:
    name: str
    thesis: str
    builder: Callable[..., Scene]
    summary: str


MODELS: dict[str, ModelInfo] = {}


def register(name: str, thesis: str, builder: Callable[..., Scene], summary: str) -> None:
    MODELS[name] = ModelInfo(name, thesis, builder, summary)


register("point_mass", "§1 (reference)", point_mass.point_mass, "a single point mass: the Kepler reference")
register("dumbbell_tether", "§3.2", rigid.dumbbell_tether, "two payload point masses on a rigid massless tether")
register("dumbbell_mmet", "§3.4", rigid.dumbbell_mmet, "dumbbell plus the motor facility's mass and the motor torque")
register("cylindrical_mmet", "§3.5", rigid.cylindrical_mmet, "cylindrical payloads and motor with their inertias")
register("rigid_mmet", "§3.6", rigid.rigid_mmet, "plus the rigid tether tube lumped into mass points")


def build(model: str, params: Parameters | None = None, *, torque_function=None) -> Scene:
    """Build the named model's scene from parameters (defaults when None).

    ``torque_function(t, omega_rel) -> N m`` replaces the constant motor torque (omega_rel: rotor spin
    rate relative to its reaction, rad/s).
    """
    if model not in MODELS:
        raise ParameterError(f"unknown model {model!r}; choose one of: {', '.join(MODELS)}")
    return MODELS[model].builder(params if params is not None else Parameters(), torque_function=torque_function)
