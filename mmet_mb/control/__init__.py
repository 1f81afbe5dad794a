"""Control laws of docs/model.md §5: FLC (thesis ch. 8), SkyhookSMC and hybrid FSMC (ch. 9).

Pure laws from (e, ec[, xi_dot]) to the tether length change dL (m); the
simulation coupling lives in ``mmet_mb.control.loop``.
"""

from .flc import FuzzyController
from .fsmc import HybridFSMC
from .smc import SkyhookSMC

__all__ = ["FuzzyController", "HybridFSMC", "SkyhookSMC"]
