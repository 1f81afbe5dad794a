"""The discretised MMET models of thesis ch. 5–7: N mass points per sub-span, chained by spring-dampers.

Masses (docs/model.md, :func:`mmet_mb.discretisation.lump_subspan`): N points per sub-span (default 5,
``discretisation.points_per_subspan``, or the fractional positions ``discretisation.positions``);
each interior point carries the tube between the midpoints to its neighbours and the two end pieces go
to the rotor (at the rim) and to the payload (at its centre), so the total mass is exact. Points are
named m1 … mN on sub-span 1 (hub outwards) and m{N+1} … m{2N} on sub-span 2. Chain per sub-span:
rotor rim → m1 → … → mN → payload inner face; segment i has stiffness EA/ℓ_i and unstretched length
f_i·L_cmd(t).

* ``discrete_axial`` (ch. 5): axial spring-dampers; every mass point and payload slides along the arm
  axis only (points are mass points; the line is held straight).
* ``discrete_axial_torsional`` (ch. 6): plus torsional spring-dampers G·J/ℓ between neighbours (the
  points become tube-piece rigid bodies: axial inertia ½m(r_o² + r_i²)).
* ``discrete_flexible`` (ch. 7): plus free 3D motion of every mass point; pendular spring-dampers are
  the root clamp k_root on the first segment, then E·I/ℓ between neighbouring segments.

Realisation, length command and observables: :mod:`mmet_mb.builders.tether`.
"""

from __future__ import annotations

from .tether import Freedoms
from .tether.assembly import flexible_builder

discrete_axial = flexible_builder(
    "discrete_axial", Freedoms(discrete=True, torsion=False, pendular=False),
    "Discretised axial tether (thesis ch. 5): mass points sliding along the arm axis, axial springs.")
discrete_axial_torsional = flexible_builder(
    "discrete_axial_torsional", Freedoms(discrete=True, torsion=True, pendular=False),
    "Discretised axial-torsional tether (thesis ch. 6): plus each body's twist about the tether axis.")
discrete_flexible = flexible_builder(
    "discrete_flexible", Freedoms(discrete=True, torsion=True, pendular=True),
    "Discretised flexible tether (thesis ch. 7): plus free 3D motion of every mass point, pendular springs.")
