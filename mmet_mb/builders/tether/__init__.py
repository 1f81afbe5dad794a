"""The elastic tether of the flexible MMET models (thesis ch. 4–7), one module per job.

The six flexible builders (``massless.py``, ``discrete.py``) share everything here. From the bottom up:

* :mod:`.command` — the commanded unstretched length L_cmd(t), the controllers' input;
* :mod:`.layout` — freedoms, mass layout, names, connector records and the segment kinematics that
  the observables and energy integrals read;
* :mod:`.modes` — chain eigenfrequencies and the default explicit step;
* :mod:`.straight_line` — the straight-line penalty element of the axial models;
* :mod:`.bodies` — rotor (mass-scaled), mass points and payloads in the pre-stretched initial state;
* :mod:`.connectors` — axial spring-dampers, root clamp, bending/twist, attitude holds;
* :mod:`.energy` — elastic energy; dissipated energy, reel and motor work integrated over every step;
* :mod:`.observables` — lengths, stretch, twist, pendular angles, tension, stress and its monitor;
* :mod:`.assembly` — one flexible scene from the pieces above.

Why it looks like this, in short: the rotor is light (1e-9 of the system's spin inertia), so its wobble
on the root clamp would cap the RK44 step at 0.07 s and no rotor-referenced penalty can hold a payload
50 km away; the rotor is therefore mass-scaled about its transverse axes and the tether line is held by
penalties between neighbours with exact gradients. Each module's docstring gives its part of the story
(and docs/model.md the model as a whole).

Axial frequency with spin (the test uses free space): in the arm frame rotating at Ω a payload's axial
equation is M ξ̈ = −k ξ + M (Ω² + μ/R³ (3cos²ψ − 1)) ξ + …, so the symmetric axial mode is
ω² = k/M − Ω² − μ/R³(3cos²ψ − 1) (antisymmetric: k(1/M + 2/m_hub) − …): a relative correction of
Ω²M/k ≈ 2e-4 at the initial spin, 1e-2 at Tn = 400.
"""

from .assembly import build_tethered_mmet
from .command import LengthCommand
from .layout import Freedoms
from .modes import MAX_STEP_S, NUMERICAL_MODE_RAD_S, RK44_STABILITY, STEP_FRACTION, chain_frequencies

__all__ = ["LengthCommand", "Freedoms", "build_tethered_mmet", "chain_frequencies", "NUMERICAL_MODE_RAD_S",
           "RK44_STABILITY", "STEP_FRACTION", "MAX_STEP_S"]
