"""Hybrid fuzzy sliding-mode controller (thesis ch. 9, docs/model.md §5.4).

u = beta * u_FLC + (1 - beta) * u_SkyhookSMC, the SMC part including its
skyhook term: beta = 1 is the FLC alone, beta = 0.5 the thesis' FSMC,
beta = 0 the SkyhookSMC alone. Both laws are evaluated at every call, whatever
beta, so s, V, V_dot are always reported and the SMC's differencing memory
stays current if beta is changed mid-run.
"""

from __future__ import annotations

from ..parameters import check_range
from .flc import FuzzyController
from .lazy import kernel
from .smc import SkyhookSMC


class HybridFSMC:
    """Weighted blend of an FLC and a SkyhookSMC; output dL (m).

    Parameters
    ----------
    flc : FuzzyController
    smc : SkyhookSMC
    beta : float
        Weight of the FLC, dimensionless, in [0, 1] (``control.beta``; 0.5 is
        the thesis' FSMC).
    """

    def __init__(self, flc: FuzzyController, smc: SkyhookSMC, beta: float):
        self.flc = flc
        self.smc = smc
        self.beta = beta

    @property
    def beta(self) -> float:
        return self._beta

    @beta.setter
    def beta(self, value: float) -> None:
        self._beta = check_range("control.beta", value, "beta")

    def __call__(self, e: float, ec: float, xi_dot: float,
                 ec_dot: float | None = None) -> tuple[float, dict[str, float]]:
        """Return ``(dL, info)``; arguments and units as ``SkyhookSMC.__call__``.

        ``info`` is the SMC's info plus u_flc and u_skyhook_smc (m, the two
        laws' outputs) and beta.
        """
        dL, u_flc, (u_skyhook_smc, s, s_dot, V, V_dot, u_smc, u_sky) = self.evaluate(e, ec, xi_dot, ec_dot)
        return dL, {"s": s, "s_dot": s_dot, "V": V, "V_dot": V_dot, "u_smc": u_smc, "u_sky": u_sky,
                    "u_flc": u_flc, "u_skyhook_smc": u_skyhook_smc, "beta": self._beta}

    def evaluate(self, e: float, ec: float, xi_dot: float,
                 ec_dot: float | None = None) -> tuple[float, float, tuple]:
        """``(dL, u_flc, smc)`` without dicts; ``smc`` is ``SkyhookSMC.evaluate``'s tuple
        ``(u_skyhook_smc, s, s_dot, V, V_dot, u_smc, u_sky)``. The blend is control/kernels.py's, which
        the control loop's kernel runs too."""
        u_flc = self.flc(e, ec)
        smc = self.smc.evaluate(e, ec, xi_dot, ec_dot)
        return self._blend(self._beta, u_flc, smc[0]), u_flc, smc

    _blend = kernel("blend")      # numba on the first call, not at construction

    def get_state(self) -> dict:
        """Internal state for checkpointing (the FLC is stateless)."""
        return {"smc": self.smc.get_state(), "beta": self._beta}

    def set_state(self, state: dict) -> None:
        """Restore a state returned by ``get_state``."""
        self.smc.set_state(state["smc"])
        self.beta = state["beta"]

