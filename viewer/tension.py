"""Colouring the tether by its segments' tension, with a colour bar that marks the strength.

The tether's axial stiffness E·A, its strength (tensile strength × A) and whether it is
tension-only come from the run's ``parameters_toml`` attribute (``mmet_mb.parameters``); the
segment tensions from the ``axial_*`` series (:func:`viewer.deformation.segment_tensions`).
The colour scale runs from 0 to the run's peak ``tension_max``, so the spread along the
tether shows; the strength is marked on the bar when it lies on the scale, and is otherwise
given with its margin over the peak.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from matplotlib import colormaps

from .deformation import segment_tensions

log = logging.getLogger(__name__)

COLOUR_MAP = "plasma"
BAR_STOPS = 9


class TensionColours:
    """Per-segment colours of one run's tether; ``None`` from :meth:`from_run` when it lacks the data."""

    def __init__(self, tether_names: tuple[str, ...], subspan: np.ndarray, axial_stiffness_N: float,
                 strength_N: float, tension_only: bool, peak_N: float):
        self.subspan = subspan
        self.axial_stiffness_N = axial_stiffness_N
        self.strength_N = strength_N
        self.tension_only = tension_only
        self.peak_N = peak_N
        self.axial_names = [axial_name(n) for n in tether_names]
        self._rim = np.array([a is None for a in self.axial_names], bool)   # fixed to the rotor: 0
        self.cmap = colormaps[COLOUR_MAP]
        # 256-entry table of the map, already linearised for viser's lines (see srgb_to_linear)
        self._table = np.round(srgb_to_linear(self.cmap(np.linspace(0.0, 1.0, 256))[:, :3]) * 255).astype(np.uint8)

    @classmethod
    def from_run(cls, geometry, parameters_toml: str, names: list[str], peak_N: float | None) -> "TensionColours | None":
        if geometry.tether_subspan is None or not geometry.tether_names or not parameters_toml:
            return None
        axial = [axial_name(n) for n in geometry.tether_names]
        if any(a is not None and a not in names for a in axial) or all(a is None for a in axial):
            return None
        try:
            from mmet_mb.parameters import Parameters
            tether = Parameters.from_toml_string(parameters_toml).tether
        except Exception as exc:  # an older or foreign file: draw the tether plain
            log.warning("viewer: no tension colours (parameters unreadable: %s)", exc)
            return None
        ea = tether.youngs_modulus_Pa * tether.area_m2
        strength = tether.tensile_strength_Pa * tether.area_m2
        peak = peak_N if peak_N is not None and math.isfinite(peak_N) and peak_N > 0 else strength
        return cls(geometry.tether_names, geometry.tether_subspan, ea, strength, bool(tether.tension_only), peak)

    def tensions(self, tether_offset_m: np.ndarray, value_at) -> np.ndarray:
        """(S,) segment tensions at one instant; ``value_at(name)`` gives a series' value then."""
        values = [0.0 if a is None else value_at(a) for a in self.axial_names]
        axial = np.array([np.nan if v is None else v for v in values], float)
        return segment_tensions(tether_offset_m, self.subspan, axial, self.axial_stiffness_N, self.tension_only)

    def tensions_at(self, tether_offset_m: np.ndarray, source, t: float) -> np.ndarray:
        """:meth:`tensions` with the axial series read in one ``source.values_at`` call (every frame)."""
        axial = source.values_at(self.axial_names, t)
        axial[self._rim] = 0.0
        return segment_tensions(tether_offset_m, self.subspan, axial, self.axial_stiffness_N, self.tension_only)

    def colours(self, tensions_N: np.ndarray) -> np.ndarray:
        """(S, 2, 3) uint8 vertex colours of the segments (grey where the tension is unknown)."""
        finite = np.isfinite(tensions_N)
        level = np.where(finite, tensions_N, 0.0) * (255.0 / self.peak_N) + 0.5    # rounded by the cast
        rgb = self._table[np.clip(level, 0.0, 255.0).astype(np.intp)]
        rgb[~finite] = 160
        return np.repeat(rgb[:, None, :], 2, axis=1)

    def colour_bar_html(self) -> str:
        """A horizontal bar from 0 to the peak tension, with the strength marked or stated."""
        stops = ", ".join(f"rgb{tuple(int(255 * c) for c in self.cmap(i / (BAR_STOPS - 1))[:3])}"
                          for i in range(BAR_STOPS))
        strength_kN = self.strength_N / 1e3
        if self.strength_N <= self.peak_N:
            pos = 100.0 * self.strength_N / self.peak_N
            mark = (f'<div style="position:absolute;left:{pos:.1f}%;top:-3px;height:20px;border-left:2px solid #000">'
                    '</div>')
            note = f"strength {strength_kN:,.1f} kN (marked) exceeded"
        else:
            mark = ""
            note = f"strength {strength_kN:,.1f} kN = {self.strength_N / self.peak_N:,.0f}× the peak"
        return ('<div style="font-size:0.8em">Tension [N]'
                f'<div style="position:relative;height:14px;margin:3px 0;background:linear-gradient(90deg, {stops})">'
                f'{mark}</div><div style="display:flex;justify-content:space-between"><span>0</span>'
                f'<span>peak {self.peak_N:,.0f}</span></div><div>{note}</div></div>')


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """viser's line colours are taken as linear and encoded to sRGB on screen (a (230, 40, 40) line
    shows as (236, 131, 125)); this inverse of the sRGB transfer function makes the drawn colour the
    colour bar's."""
    c = np.asarray(c, float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def axial_name(tether_point: str) -> str | None:
    """The axial-displacement series of a tether point: "1:m3" → axial_m3, "2:payload" → axial_P2;
    None for a rim point (fixed to the rotor: no displacement)."""
    span, _, point = tether_point.partition(":")
    if point == "rim":
        return None
    if point == "payload":
        return f"axial_P{span}"
    return f"axial_{point}"
