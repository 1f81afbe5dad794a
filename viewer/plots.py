"""uPlot panels beside the 3D view, with a vertical cursor line at the current time.

uPlot's own cursor follows the mouse only, so the "now" line is a series of its own, on a
hidden scale fixed to [0, 1]: two extra x samples at t_now carry 0 and 1 (the vertical line)
and every other sample sits far below the range, so the segments to and from the line are
clipped to nothing. The data series get their interpolated value at the extra samples.
No NaN is ever sent: uPlot's auto-ranging takes NaN for a number and then draws nothing.
Long runs are thinned to a min/max envelope (:func:`viewer.timeline.decimate_envelope`) so
a panel update stays a few kB. uPlot's default tick labels keep three decimals, so a panel
whose ticks would be finer is shown in milli/micro units (ψ̇ ≈ 4e-3 rad/s → mrad/s).

Every trace is named with its unit in the legend ("P1 [m]", "m3 [m]", "ec [mrad/s]"; units
from docs/model.md §4), and the legend is uPlot's hover read-out: pointing at a chart shows
each trace's value at that time.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot

# (title, unit, candidate series); a panel appears only if the run has at least one of them.
# A panel whose traces differ in unit has unit "" and names each trace's unit in the legend only.
PANEL_GROUPS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("Spin rate dψ/dt", "rad/s", ("psi_dot",)),
    ("Tether length", "m", ("L1", "L2", "L_cmd")),
    ("Axial displacement", "m", ("axial_P1", "axial_P2", "axial_m*")),
    ("Tension max", "N", ("tension_max",)),
    ("Controller output u_ctrl (ΔL)", "m", ("u_ctrl",)),
    ("Tracking error e, ec, s", "", ("e", "ec", "s")),
    ("Lyapunov V, dV/dt", "", ("V", "V_dot")),
)
# Legend name and SI unit of each series (docs/model.md §4); axial_<point> is named by its point.
TRACE_NAMES: dict[str, tuple[str, str]] = {
    "psi_dot": ("dψ/dt", "rad/s"), "L1": ("L1", "m"), "L2": ("L2", "m"), "L_cmd": ("L_cmd", "m"),
    "tension_max": ("max tension", "N"), "u_ctrl": ("ΔL", "m"), "e": ("e", "rad"), "ec": ("ec", "rad/s"),
    "s": ("s", "rad/s"), "V": ("V", "rad²/s²"), "V_dot": ("dV/dt", "rad²/s³"),
}
PREFIXES = {1.0: "", 1e3: "m", 1e6: "µ", 1e9: "n"}
PALETTE = ("#1c7ed6", "#e8590c", "#2f9e44", "#ae3ec9", "#f08c00", "#0ca678", "#5c7cfa", "#d6336c",
           "#74b816", "#1098ad", "#7048e8", "#868e96")
CURSOR_COLOUR = "#e03131"


def _natural_key(name: str) -> tuple:
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


def display_factor(ys: list[np.ndarray]) -> float:
    """1, 1e3, 1e6 or 1e9: enough that ticks about a fifth of the data's spread apart need at most
    two decimals (the spread, or the magnitude for a constant series)."""
    finite = [y[np.isfinite(y)] for y in ys]
    finite = [f for f in finite if f.size]
    if not finite:
        return 1.0
    lo = min(float(f.min()) for f in finite)
    hi = max(float(f.max()) for f in finite)
    spread = (hi - lo) or max(abs(lo), abs(hi))
    for factor in PREFIXES:
        if spread * factor / 5.0 >= 0.01 or factor == 1e9:
            return factor
    return 1.0


def panel_title(title: str, unit: str, factor: float) -> str:
    """A panel of one unit carries it in its title; a mixed one names units per trace only."""
    return f"{title} [{scaled_unit(unit, factor)}]" if unit else title


def scaled_unit(unit: str, factor: float) -> str:
    """The unit of values multiplied by ``factor``: a prefix on a plain unit (mrad/s), a power of ten
    before a unit with exponents (1e-3 rad²/s², where "mrad²" would read as (mrad)²)."""
    if factor == 1.0:
        return unit
    if any(c in unit for c in "²³"):
        return f"1e-{int(round(np.log10(factor)))} {unit}"
    return PREFIXES[factor] + unit


def trace_label(name: str, factor: float = 1.0) -> str:
    """Legend name of a series with its (scaled) unit: axial_P1 → "P1 [m]", psi_dot → "dψ/dt [mrad/s]"."""
    if name.startswith("axial_"):
        short, unit = name[len("axial_"):], "m"
    else:
        short, unit = TRACE_NAMES.get(name, (name, ""))
    unit = scaled_unit(unit, factor)
    return f"{short} [{unit}]" if unit else short


def panel_layout(available: list[str]) -> list[tuple[str, str, list[str]]]:
    """(title, unit, series) of each panel, only for series the run has."""
    layout = []
    for title, unit, candidates in PANEL_GROUPS:
        names: list[str] = []
        for c in candidates:
            if c.endswith("*"):
                names += sorted((n for n in available if n.startswith(c[:-1]) and n[len(c) - 1:].isdigit()),
                                key=_natural_key)
            elif c in available:
                names.append(c)
        if names:
            layout.append((title, unit, names))
    return layout


CURSOR_OFF = -1.0e4  # cursor-series value away from t_now: far below its [0, 1] range


def _fill_non_finite(y: np.ndarray) -> np.ndarray:
    """Hold the last finite value over NaN/inf samples (leading ones take the first finite value)."""
    good = np.isfinite(y)
    if good.all():
        return y
    if not good.any():
        return np.zeros_like(y)
    idx = np.where(good, np.arange(len(y)), 0)
    np.maximum.accumulate(idx, out=idx)
    out = y[idx]
    out[: np.argmax(good)] = y[np.argmax(good)]
    return out


def with_cursor(t: np.ndarray, ys: list[np.ndarray], t_now: float) -> tuple[np.ndarray, ...]:
    """uPlot data tuple (x, *ys, cursor) with the vertical cursor line inserted at t_now."""
    j = int(np.searchsorted(t, t_now))
    x = np.concatenate([t[:j], [t_now, t_now], t[j:]])
    out = [x]
    for y in ys:
        y = _fill_non_finite(np.asarray(y, dtype=float))
        y_now = float(np.interp(t_now, t, y))
        out.append(np.concatenate([y[:j], [y_now, y_now], y[j:]]))
    cursor = np.full(len(x), CURSOR_OFF)
    cursor[j], cursor[j + 1] = 0.0, 1.0
    out.append(cursor)
    return tuple(out)


@dataclass
class _Chart:
    handle: viser.GuiUplotHandle
    names: list[str]
    factor: float   # display = SI value × factor
    ghost_names: list[str]   # the series also drawn for the second run


class PlotPanels:
    """A dockable "Plots" panel (left of the 3D view) holding one uPlot per observable group.

    ``source`` is a Timeline-like object; its data over [t0, t1] pick each panel's display unit.
    """

    def __init__(self, gui: viser.GuiApi, source, t0: float, t1: float, max_points: int = 600, ghost=None,
                 ghost_label: str = "b"):
        """``ghost``: a second run; each chart gets its traces of the same series too, dashed and
        named "<ghost_label>: ...", sampled at this run's times."""
        self.max_points = max_points
        self.ghost = ghost
        self.charts: list[_Chart] = []
        ghost_names = set(ghost.names()) if ghost is not None else set()
        self.panel = gui.add_panel()
        with self.panel.add_tab("Plots", viser.Icon.CHART_LINE):
            for title, unit, names in panel_layout(source.names()):
                factor = display_factor(source.series_window(names, t0, t1, max_points)[1])
                title = panel_title(title, unit, factor)
                series = [viser.uplot.Series(label="t [s]")]
                for i, name in enumerate(names):
                    series.append(viser.uplot.Series(label=trace_label(name, factor), stroke=PALETTE[i % len(PALETTE)],
                                                     width=1.5))
                ghosted = [n for n in names if n in ghost_names]
                for i, name in enumerate(ghosted):
                    series.append(viser.uplot.Series(label=f"{ghost_label}: {trace_label(name, factor)}", width=1.5,
                                                     stroke=PALETTE[names.index(name) % len(PALETTE)], dash=(5.0, 4.0)))
                series.append(viser.uplot.Series(label="now", stroke=CURSOR_COLOUR, width=1.5, scale="cursor",
                                                 points={"show": False}))
                empty = tuple(np.zeros(2) for _ in series)
                handle = gui.add_uplot(
                    data=empty, series=tuple(series), title=title,
                    scales={"x": viser.uplot.Scale(time=False, auto=True), "y": viser.uplot.Scale(auto=True),
                            "cursor": viser.uplot.Scale(auto=False, range=(0.0, 1.0))},
                    axes=(viser.uplot.Axis(), viser.uplot.Axis(size=64)),  # room for "50,030"
                    legend={"show": True, "live": True}, aspect=1.9)   # the legend is the hover read-out
                self.charts.append(_Chart(handle, names, factor, ghosted))
        self.panel.dock_left()
        self.panel.set_width(360)

    def update(self, source, t_now: float, t0: float, t1: float) -> None:
        """Redraw every chart over [t0, t1] with the cursor at t_now (source: a Timeline-like object)."""
        for chart in self.charts:
            t, ys = source.series_window(chart.names, t0, t1, self.max_points)
            if len(t) == 0:
                continue
            if chart.ghost_names:
                t_b, ys_b = self.ghost.series_window(chart.ghost_names, t0, t1, 4 * self.max_points)
                # on this run's times (held at the ends: uPlot takes no NaN)
                ys = list(ys) + [np.interp(t, t_b, y) if len(t_b) else np.zeros_like(t) for y in ys_b]
            if chart.factor != 1.0:
                ys = [y * chart.factor for y in ys]
            chart.handle.data = with_cursor(t, ys, t_now)
