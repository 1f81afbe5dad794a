"""The orbital environment beyond the point-mass field: the Earth's J2 term and atmospheric drag.

One job per module: :mod:`.j2` (acceleration and potential), :mod:`.atmosphere` (Vallado's exponential
table), :mod:`.drag` (relative wind and the drag of cylinders, points and tether pieces), :mod:`.ops`
(numpy or symbolic arithmetic), :mod:`.connectors` (the Exudyn items), :mod:`.pieces` (where the forces
act on a scene), :mod:`.install` (putting it on a scene, and its observables), :mod:`.mean_elements`
(first-order J2 mean elements of a state, for the release summary). docs/model.md §9.
"""

from .atmosphere import VALLADO_TABLE_8_4, exponential_density
from .drag import (crossflow_drag_terms, cylinder_drag_terms, force_from_terms, mean_cylinder_area_m2,
                   point_drag_terms, relative_wind)
from .install import environment_observables, install_environment
from .j2 import j2_acceleration, j2_potential_energy

__all__ = ["VALLADO_TABLE_8_4", "exponential_density", "crossflow_drag_terms", "cylinder_drag_terms",
           "force_from_terms", "mean_cylinder_area_m2", "point_drag_terms", "relative_wind", "environment_observables", "install_environment", "j2_acceleration",
           "j2_potential_energy"]
