"""``build(model, params)``: a model's scene from the one model table, with the spin-up control installed.

The composition step above the layers: the builders (mmet_mb/builders/) make the physical scene, then
control/loop.py adds the tracking reference (every model with a motor) and, when
``control.controller`` asks for one, the controller, and mmet_mb/environment/ the J2 and drag loads
when they are switched on. The CLI, sweeps, release runs, figures and docs
read the same table, :data:`MODELS`.
"""

from __future__ import annotations

from .builders import MODELS, ModelInfo
from .control.loop import install as install_control
from .environment import install_environment
from .errors import ParameterError
from .parameters import Parameters
from .scene import Scene
from .validation import check_step


def build(model: str, params: Parameters | None = None, *, torque_function=None, length_command=None,
          cuts: dict | None = None) -> Scene:
    """Build the named model's scene from parameters (defaults when None).

    ``torque_function(t, omega_rel) -> N m`` replaces the constant motor torque (omega_rel: rotor spin
    rate relative to its reaction, rad/s). ``length_command(t) -> L`` (m) or ``-> (L, rate)`` commands
    the unstretched sub-span length of the elastic-tether models (see builders/tether/command.py); models
    without an elastic tether ignore it. ``cuts`` {sub-span: segment}: the elastic-tether scene after those
    sub-spans broke (mmet_mb.release.breaks).
    """
    if model not in MODELS:
        raise ParameterError(f"unknown model {model!r}; choose one of: {', '.join(MODELS)}")
    info = MODELS[model]
    kwargs = {"torque_function": torque_function}
    if length_command is not None and info.commanded_length:
        kwargs["length_command"] = length_command
    if cuts:
        if not info.commanded_length:
            raise ParameterError(f"model {model} has no elastic tether to break")
        kwargs["cuts"] = cuts
    scene = info.builder(params if params is not None else Parameters(), **kwargs)
    check_step(scene.params, scene.default_max_step_s, f"{model}'s default step")
    install_control(scene)           # the tracking reference and, if asked, the controller
    install_environment(scene)       # J2 and drag; nothing when both are off
    return scene


__all__ = ["MODELS", "ModelInfo", "build"]
