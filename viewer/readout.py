"""The read-out panel: time, orbit, spin and tether values, and a release run's new orbits.

Release runs: the read-out adds "release at t = …" before the cut and "released at t = …"
after it, with each new orbit's colour and perigee/apogee radii; the tether values (ψ̇, L,
tension) are NaN after the cut and are left out.
"""

from __future__ import annotations

import math

from .data import Release
from .scene import RELEASE_ORBIT_COLOUR_NAMES


def _fmt(value: float | None, unit: str, digits: int = 6) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}g} {unit}".strip()


def _finite_or_none(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None


def release_lines(release: Release, t: float, period_s: float | None) -> list[str]:
    """Read-out lines of a release run: the cut's time and, once past it, the new orbits."""
    when = f"t = {release.time_s:,.1f} s" + (f" (Tn = {release.time_s / period_s:.4f})" if period_s else "")
    before, after = ("tether break", "tether broke") if release.one_subspan else ("release", "released")
    if t <= release.time_s:
        return [f"**{before}** at {when}"]
    lines = [f"**{after}** at {when}"]
    for orbit in release.orbits:
        el = orbit.elements
        colour = RELEASE_ORBIT_COLOUR_NAMES.get(orbit.body, "")
        name = f"{orbit.body} ({colour})" if colour else orbit.body
        r_per, r_apo = el.get("r_per_m"), el.get("r_apo_m")
        if r_per is None:
            r_per = el["a_m"] * (1.0 - el["e"])
        if not orbit.closed:
            lines.append(f"{name}: escape, r_per {r_per / 1e3:,.0f} km")
            continue
        if r_apo is None:
            r_apo = el["a_m"] * (1.0 + el["e"])
        lines.append(f"{name}: r_per {r_per / 1e3:,.0f} km, r_apo {r_apo / 1e3:,.0f} km")
    return lines


def readout_markdown(t: float, period_s: float | None, values: dict[str, float | None],
                     extra: list[str] | tuple[str, ...] = ()) -> str:
    """The read-out panel text: t, Tn, R, ψ̇, L and tension (only those the run has, and only
    where finite), then any ``extra`` lines."""
    values = {k: _finite_or_none(v) for k, v in values.items()}
    lines = [f"**t** = {t:,.1f} s"]
    if period_s:
        lines.append(f"**Tn** = {t / period_s:.4f}")
    if values.get("R") is not None:
        lines.append(f"**R** = {values['R'] / 1e3:,.2f} km")
    if values.get("psi_dot") is not None:
        lines.append(f"**dψ/dt** = {_fmt(values['psi_dot'], 'rad/s', 5)}")
    if values.get("L1") is not None:
        lines.append(f"**L** = {values['L1']:,.1f} m")
    if values.get("tension_max") is not None:
        lines.append(f"**tension** = {_fmt(values['tension_max'], 'N', 5)}")
    lines += list(extra)
    return "  \n".join(lines)
