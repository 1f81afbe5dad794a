"""Scene builders, one per thesis model family, and the one model table (MODELS) of the package.

Each entry names a builder ``builder(params, torque_function=None[, length_command=None]) -> Scene``.
Builders make the physical scene only; the top-level :func:`mmet_mb.build` (mmet_mb/models.py) adds
what sits above them (the spin-up tracking reference and controller).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..scene import Scene
from . import discrete, massless, point_mass, rigid


@dataclass(frozen=True)
class ModelInfo:
    name: str
    thesis: str                         # where the thesis describes it
    builder: Callable[..., Scene]
    summary: str
    commanded_length: bool = False      # has an elastic tether whose unstretched length can be commanded


MODELS: dict[str, ModelInfo] = {}


def register(name: str, thesis: str, builder: Callable[..., Scene], summary: str, *,
             commanded_length: bool = False) -> None:
    MODELS[name] = ModelInfo(name, thesis, builder, summary, commanded_length)


register("point_mass", "§1 (reference)", point_mass.point_mass, "a single point mass: the Kepler reference")
register("dumbbell_tether", "§3.2", rigid.dumbbell_tether, "two payload point masses on a rigid massless tether")
register("dumbbell_mmet", "§3.4", rigid.dumbbell_mmet, "dumbbell plus the motor facility's mass and the motor torque")
register("cylindrical_mmet", "§3.5", rigid.cylindrical_mmet, "cylindrical payloads and motor with their inertias")
register("rigid_mmet", "§3.6", rigid.rigid_mmet, "plus the rigid tether tube lumped into mass points")
register("massless_axial", "§4.2", massless.massless_axial,
         "payloads on massless axial spring-dampers, sliding along the arm", commanded_length=True)
register("massless_axial_torsional", "§4.3", massless.massless_axial_torsional,
         "plus torsional spring-dampers about the tether axis", commanded_length=True)
register("massless_flexible", "§4.4", massless.massless_flexible,
         "plus pendular swinging of the massless sub-spans on the root clamp", commanded_length=True)
register("discrete_axial", "ch. 5", discrete.discrete_axial, "N mass points per sub-span on axial spring-dampers",
         commanded_length=True)
register("discrete_axial_torsional", "ch. 6", discrete.discrete_axial_torsional,
         "plus torsional spring-dampers between neighbours", commanded_length=True)
register("discrete_flexible", "ch. 7", discrete.discrete_flexible,
         "plus free 3D motion of the mass points: root clamp and bending E·I/ℓ", commanded_length=True)
