"""Scene builders, one per thesis model family, and the registry the CLI and sweeps use."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import ParameterError
from ..parameters import Parameters
from ..scene import Scene
import inspect

from . import discrete, massless, rigid, point_mass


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
register("massless_axial", "§4.2", massless.massless_axial, "payloads on massless axial spring-dampers, sliding along the arm")
register("massless_axial_torsional", "§4.3", massless.massless_axial_torsional,
         "plus torsional spring-dampers about the tether axis")
register("massless_flexible", "§4.4", massless.massless_flexible,
         "plus pendular swinging of the massless sub-spans on the root clamp")
register("discrete_axial", "ch. 5", discrete.discrete_axial, "N mass points per sub-span on axial spring-dampers")
register("discrete_axial_torsional", "ch. 6", discrete.discrete_axial_torsional,
         "plus torsional spring-dampers between neighbours")
register("discrete_flexible", "ch. 7", discrete.discrete_flexible,
         "plus free 3D motion of the mass points: root clamp and bending E·I/ℓ")


def build(model: str, params: Parameters | None = None, *, torque_function=None, length_command=None) -> Scene:
    """Build the named model's scene from parameters (defaults when None).

    ``torque_function(t, omega_rel) -> N m`` replaces the constant motor torque (omega_rel: rotor spin
    rate relative to its reaction, rad/s). ``length_command(t) -> L`` (m) or ``-> (L, rate)`` commands
    the unstretched sub-span length of the elastic-tether models (see builders/tether.py); models
    without an elastic tether ignore it.
    """
    if model not in MODELS:
        raise ParameterError(f"unknown model {model!r}; choose one of: {', '.join(MODELS)}")
    builder = MODELS[model].builder
    kwargs = {"torque_function": torque_function}
    if length_command is not None and "length_command" in inspect.signature(builder).parameters:
        kwargs["length_command"] = length_command
    scene = builder(params if params is not None else Parameters(), **kwargs)
    from ..control.loop import install       # the tracking reference and, if asked, the controller
    install(scene)
    from ..environment import install_environment   # J2 and drag; nothing when both are off
    install_environment(scene)
    return scene
