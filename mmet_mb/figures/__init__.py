"""Figures as PNGs (matplotlib's Agg canvas, never pyplot): the thesis' figures of a run (:mod:`.thesis`),
the controllers' (:mod:`.control`), the orbits after a release (:mod:`.release`), a plan's target orbits and energy budget (:mod:`.plan`),
drag work and perigee altitude (:mod:`.environment`), the tether potential
(:mod:`.potential`) and the whole thesis set
with an index (:mod:`.figure_set`, ``mmet-mb figures --all``).
"""

from .control import plot_comparison, plot_control_surface, plot_membership_functions
from .environment import perigee_altitude_m, plot_environment
from .figure_set import write_figure_set
from .potential import plot_potential_comparison
from .release import plot_release_orbits
from .thesis import FIGURES, QUANTITIES, ThesisFigure, plot, write_figures

__all__ = ["FIGURES", "QUANTITIES", "ThesisFigure", "plot", "plot_comparison", "plot_control_surface",
           "plot_membership_functions", "perigee_altitude_m", "plot_environment", "plot_potential_comparison", "plot_release_orbits", "write_figure_set", "write_figures"]
