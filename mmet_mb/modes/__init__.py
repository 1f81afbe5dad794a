"""The mode map of the flexible tether along the spin-up (issue 12; docs/resonance.md).

``chain_layout(p)`` reads the model's layout, ``mode_table(layout, spin_ratio)`` gives the linearised
modes about the spinning relative equilibrium at ψ̇ = spin_ratio · n, ``campbell(layout, ratios)`` the
Campbell diagram, ``resonance_crossings`` where the modes meet the excitation and internal-resonance
lines; ``string_frequencies`` is the continuous tether's transverse spectrum.
"""

from .campbell import (CampbellMap, Crossing, campbell, crossings, excitation_lines, format_table, frame_rate,
                       mode_table, resonance_crossings)
from .continuum import string_frequencies
from .eigen import Mode, modes
from .layout import ChainLayout, chain_layout
from .linear import LinearSystem, equilibrium, linear_system

__all__ = ["CampbellMap", "ChainLayout", "Crossing", "LinearSystem", "Mode", "campbell", "chain_layout", "crossings",
           "equilibrium", "excitation_lines", "format_table", "frame_rate", "linear_system", "mode_table", "modes",
           "resonance_crossings", "string_frequencies"]
