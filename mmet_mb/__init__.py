"""mmet_mb: multibody model of the motorised momentum exchange tether (MMET) on Exudyn.

Build a scene from parameters, simulate it, read the results::

    from mmet_mb import Parameters, build, simulate
    scene = build("rigid_mmet", Parameters())
    results = simulate(scene, orbits=4.01)
    results["psi_dot"].plot()
"""

from .version import __version__  # noqa: E402

from .errors import MmetError, ParameterError, SimulationDiverged  # noqa: E402
from .parameters import Parameters  # noqa: E402
from .models import MODELS, build  # noqa: E402
from .simulation import simulate  # noqa: E402
from .results import Results  # noqa: E402



def __getattr__(name: str):
    """``mmet_mb.plan(...)`` (mission planning) on first use: the planner sits above release, so an
    eager import here would load it with every core module (each import of mmet_mb.X runs this file)."""
    if name == "plan":
        import importlib
        return importlib.import_module(".plan", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["plan", "Parameters", "build", "simulate", "Results", "MODELS", "MmetError", "ParameterError",
           "SimulationDiverged", "__version__"]
