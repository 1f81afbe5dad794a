"""The massless-tether MMET models of thesis ch. 4: each payload on one massless sub-span spring-damper group.

Bodies: the rotor (motor cylinder, RotVecLG rigid body), two payload cylinders (rigid). The tether has no
mass. Per sub-span, from the rotor rim to the payload's inner face:

* ``massless_axial`` (§4.2): an axial spring-damper EA/L0; the payload slides along the arm axis only
  (the line payload–hub–payload is held straight and the rotor aligned with it; the payload keeps the
  rotor's attitude).
* ``massless_axial_torsional`` (§4.3): plus a torsional spring-damper G·J/L0 about the tether axis.
* ``massless_flexible`` (§4.4): plus the pendular freedom of the sub-span in the in-plane (x0-O-y0) and
  out-of-plane (z0-O-y0) planes, restrained by the root clamp k_root; the payload follows the sub-span.

How each piece is realised in Exudyn (and why), the length command API and the observables are in
:mod:`mmet_mb.builders.tether`. Use ``build(model, params, length_command=fn)`` or
``scene.set_length_command(L_m, rate_m_s)`` from a pre-step hook to command the unstretched length.
"""

from __future__ import annotations

from .tether import Freedoms
from .tether.assembly import flexible_builder

massless_axial = flexible_builder(
    "massless_axial", Freedoms(discrete=False, torsion=False, pendular=False),
    "Massless axial sub-spans (thesis §4.2): each payload slides along the rotor's arm axis on EA/L0.")
massless_axial_torsional = flexible_builder(
    "massless_axial_torsional", Freedoms(discrete=False, torsion=True, pendular=False),
    "Massless axial and torsional sub-spans (thesis §4.3): plus twist about the tether axis on G·J/L0.")
massless_flexible = flexible_builder(
    "massless_flexible", Freedoms(discrete=False, torsion=True, pendular=True),
    "Massless flexible sub-spans (thesis §4.4): plus in- and out-of-plane swinging on the root clamp.")
