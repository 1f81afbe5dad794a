"""The mode map along the spin-up (Campbell diagram): mode frequencies against the spin rate ψ̇/n,
the excitation lines in the frame rotating with the tether, and where they cross.

Spin axis: ψ̇ is the spin relative to the local vertical (as in the results); the frame turns at the
orbit-averaged inertial rate Ω = ψ̇ + n. In that frame the gravity gradient varies as cos 2ψ, at 2ψ̇, and
the eccentric orbit (θ = nt + 2e sin nt + …) adds sidebands 2ψ̇ ± k n and the harmonics k n of μ/R³.
A mode at ω is excited directly when ω meets an excitation line and parametrically (Mathieu, its
stiffness modulated) when 2ω does: ω = ψ̇ is the principal parametric resonance with the gradient.
Internal (autoparametric) resonances: an axial mode at twice a pendular one, ω_a = 2 ω_p, or the sum of
two, ω_a = ω_p + ω_q.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .eigen import Mode, modes
from .layout import ChainLayout
from .linear import linear_system

PENDULAR = ("in_plane", "out_of_plane")


def frame_rate(layout: ChainLayout, spin_ratio: float) -> float:
    """Ω = ψ̇ + n, rad/s, for ψ̇ = spin_ratio · n."""
    return (spin_ratio + 1.0) * layout.mean_motion_rad_s


def mode_table(layout: ChainLayout, spin_ratio: float, *, gravity_gradient: bool = True) -> list[Mode]:
    """The modes at ψ̇ = spin_ratio · n, sorted by frequency."""
    return modes(linear_system(layout, frame_rate(layout, spin_ratio), gravity_gradient=gravity_gradient))


@dataclass(frozen=True)
class CampbellMap:
    """Mode frequencies (in units of n) at each spin ratio, one list of modes per ratio."""

    layout: ChainLayout
    spin_ratios: np.ndarray
    tables: list               # list[list[Mode]] per spin ratio

    def family(self, kind: str, order: int, line: str | None = None) -> np.ndarray:
        """ω/n of the order-th mode of a kind (optionally only "straight" or "bent" ones) at each ratio."""
        n = self.layout.mean_motion_rad_s
        out = np.full(len(self.spin_ratios), np.nan)
        for j, table in enumerate(self.tables):
            chosen = [m for m in table if m.kind == kind and (line is None or m.line == line)]
            if len(chosen) >= order:
                out[j] = chosen[order - 1].frequency_rad_s / n
        return out


def campbell(layout: ChainLayout, spin_ratios, *, gravity_gradient: bool = True) -> CampbellMap:
    ratios = np.asarray(spin_ratios, float)
    return CampbellMap(layout, ratios, [mode_table(layout, r, gravity_gradient=gravity_gradient) for r in ratios])


def excitation_lines(spin_ratios) -> dict[str, np.ndarray]:
    """Excitation frequencies in the rotating frame, in units of n, at each ψ̇/n."""
    s = np.asarray(spin_ratios, float)
    one = np.ones_like(s)
    return {"n": one, "2n": 2 * one, "3n": 3 * one, "2ψ̇": 2 * s, "2ψ̇ − n": 2 * s - 1, "2ψ̇ + n": 2 * s + 1,
            "ψ̇ (2ψ̇/2: parametric)": s}


def crossings(spin_ratios, curve, line) -> list[float]:
    """Spin ratios where curve − line changes sign (linear interpolation between samples)."""
    s = np.asarray(spin_ratios, float)
    d = np.asarray(curve, float) - np.asarray(line, float)
    out = []
    for j in range(len(s) - 1):
        if np.isfinite(d[j]) and np.isfinite(d[j + 1]) and d[j] * d[j + 1] < 0:
            out.append(float(s[j] + (s[j + 1] - s[j]) * d[j] / (d[j] - d[j + 1])))
    return out


@dataclass(frozen=True)
class Crossing:
    spin_ratio: float
    mode: str                  # e.g. "in_plane 1 (bent)"
    line: str                  # the excitation or internal-resonance condition
    kind: str                  # "parametric", "direct" or "internal"


def resonance_crossings(cmap: CampbellMap, max_order: int = 3, axial_modes: int = 2) -> list[Crossing]:
    """Every crossing of the lowest pendular modes with the excitation lines (direct: ω = line;
    parametric: 2ω = line) and with half the lowest axial frequencies (internal), by spin ratio."""
    s = cmap.spin_ratios
    found = []
    lines = excitation_lines(s)
    families = []
    for kind in PENDULAR:
        for line_kind in ("straight", "bent"):
            for order in range(1, max_order + 1):
                curve = cmap.family(kind, order, line_kind)
                if np.isfinite(curve).any():
                    families.append((f"{kind} {order} ({line_kind})", curve))
    axial = [(f"axial {j}", cmap.family("axial", j)) for j in range(1, axial_modes + 1)]
    for name, curve in families:
        for line_name, line in lines.items():
            if line_name.startswith("ψ̇"):
                continue
            found += [Crossing(r, name, f"ω = {line_name}", "direct") for r in crossings(s, curve, line)]
            found += [Crossing(r, name, f"2ω = {line_name}", "parametric") for r in crossings(s, 2 * curve, line)]
        for axial_name, a in axial:
            found += [Crossing(r, name, f"{axial_name} = 2ω", "internal") for r in crossings(s, 2 * curve, a)]
    for (name1, c1), (name2, c2) in ((f, g) for i, f in enumerate(families) for g in families[i + 1:]):
        for axial_name, a in axial:
            found += [Crossing(r, f"{name1} + {name2}", f"{axial_name} = sum", "internal")
                      for r in crossings(s, c1 + c2, a)]
    return sorted(found, key=lambda c: c.spin_ratio)


def format_table(layout: ChainLayout, spin_ratio: float, table: list[Mode], max_rad_s: float = 2.0) -> str:
    """The modes below max_rad_s as a text table (the CLI's `modes` output)."""
    n = layout.mean_motion_rad_s
    rows = [f"{layout.model}, N = {layout.points_per_subspan} per sub-span, ψ̇ = {spin_ratio:g} n "
            f"(n = {n:.6g} rad/s, frame rate Ω = ψ̇ + n = {frame_rate(layout, spin_ratio):.6g} rad/s)",
            f"{'ω [rad/s]':>12} {'ω/n':>10} {'ω/Ω':>8}  {'kind':<14}{'#':>3}  {'line':<12} energy fractions"]
    W = frame_rate(layout, spin_ratio)
    for m in table:
        if m.frequency_rad_s > max_rad_s:
            break
        share = ", ".join(f"{k} {v:.2f}" for k, v in m.fractions.items() if v >= 0.01)
        rows.append(f"{m.frequency_rad_s:12.6g} {m.frequency_rad_s / n:10.4f} {m.frequency_rad_s / W:8.4f}  "
                    f"{m.kind:<14}{m.order:>3}  {m.line:<12} {share}")
    return "\n".join(rows)
