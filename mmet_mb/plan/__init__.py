"""Mission planning: ask for a payload orbit, get the spin-up and the release that deliver it.

``plan(["payload1.apogee_km=12000"], model="rigid_mmet", torque_Nm=1e5, max_orbits=10)`` searches
the rigid model (:mod:`.search`, :mod:`.evaluate`), checks the answer with a real release run
(:func:`mmet_mb.release.simulate_with_release`) and returns a :class:`Plan`; ``verify="discrete_flexible"``
re-runs the same plan on a flexible model and reports its miss; ``spin_up_orbits=D`` solves for the
torque of a spin-up of fixed duration instead. Targets (:mod:`.targets`):
``apogee_km``, ``perigee_km`` (radii from the Earth's centre), ``period_s``, ``c3_km2_s2``,
``argp_deg`` of ``payload1`` or ``payload2``. Targets beyond the tether's strength are refused before
any simulation (:mod:`.limits`), targets beyond ``max_orbits`` of spin-up after the search, both as
:class:`PlanInfeasible` naming the limiting value and the closest achievable one. The plan's record:
:mod:`.record`. Layer: beside release and sweep (it uses release), below the CLI.
"""

import sys
import types

from .limits import max_spin_rate, root_stress_Pa
from .record import plan_table, plan_targets
from .run import Plan, plan
from .search import PlanInfeasible
from .targets import ELEMENTS, Target, parse_target

__all__ = ["plan", "Plan", "PlanInfeasible", "Target", "parse_target", "plan_table", "plan_targets", "ELEMENTS",
           "max_spin_rate", "root_stress_Pa"]


class _CallablePackage(types.ModuleType):
    """``mmet_mb.plan(...)`` calls :func:`plan`: importing this package binds the name ``plan`` on
    mmet_mb to the package itself, so the package must be callable for the documented call to work."""

    def __call__(self, *args, **kwargs) -> Plan:
        return plan(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
