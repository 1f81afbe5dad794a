"""mmet_mb: multibody model of the motorised momentum exchange tether (MMET) on Exudyn.

Build a scene from parameters, simulate it, read the results::

    from mmet_mb import Parameters, build, simulate
    scene = build("rigid_mmet", Parameters())
    results = simulate(scene, orbits=4.01)
    results["psi_dot"].plot()
"""

__version__ = "0.1.0"

from .errors import MmetError, ParameterError, SimulationDiverged  # noqa: E402
from .parameters import Parameters  # noqa: E402
from .models import MODELS, build  # noqa: E402
from .simulation import simulate  # noqa: E402
from .results import Results  # noqa: E402

__all__ = ["Parameters", "build", "simulate", "Results", "MODELS", "MmetError", "ParameterError",
           "SimulationDiverged", "__version__"]
