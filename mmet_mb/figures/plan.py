"""A plan's figures: the target orbit beside the achieved ones, and where the motor's work went.

Efficiency: each body's orbital energy gain ΔE = m (ε(t) − ε(0)) from its osculating two-body specific
energy ε = ½v² − μ/r (the release run's ``eps_*`` series), against the motor work ``W_motor``. The
facility's ΔE is negative when the payloads gain: the cut hands them the spin's momentum.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure   # Agg canvas; no pyplot global state
from matplotlib.patches import Circle

from ..orbit import conic_points_from_elements, perifocal_to_eci
from ..plan.record import plan_targets
from ..release.summary import release_summary
from ..results import Results
from .release import _orbit_xy, finish_orbit_axes

COLOURS = {"payload1": "tab:red", "payload2": "tab:blue", "facility": "k"}


def target_elements(summary: dict, body: str, targets: dict) -> tuple[float, float, float, float, float]:
    """(a m, e, i, Ω, ω) of the orbit the plan asked for: the achieved orbit with the targets imposed."""
    r_per, r_apo = summary[f"release_{body}_r_per_m"], summary[f"release_{body}_r_apo_m"]
    argp, mu = summary[f"release_{body}_argp_rad"], summary["release_mu"]
    for key, value in targets.items():
        name, _, element = key.partition(".")
        if name != body:
            continue
        if element == "apogee_km":
            r_apo = value * 1e3
        elif element == "perigee_km":
            r_per = value * 1e3
        elif element == "period_s":
            r_apo = 2.0 * (mu * (value / (2.0 * math.pi)) ** 2) ** (1.0 / 3.0) - r_per
        elif element == "c3_km2_s2" and value < 0:
            r_apo = 2.0 * (-mu / (value * 1e6)) - r_per
        elif element == "argp_deg":
            argp = math.radians(value)
    a = 0.5 * (r_per + r_apo)
    return a, (r_apo - r_per) / (r_apo + r_per), summary[f"release_{body}_i_rad"], summary[f"release_{body}_raan_rad"], argp


def plot_plan_orbits(results: Results, path: str | Path) -> Path:
    """PNG: the Earth, the pre-release orbit, the achieved orbits and (dashed) each target orbit."""
    s, targets = release_summary(results), plan_targets(results.ds.attrs)
    p = results.params
    plane = perifocal_to_eci(p.orbit.inclination_rad, p.orbit.raan_rad, p.orbit.arg_perigee_rad)
    fig = Figure(figsize=(7, 7))
    ax = fig.add_subplot()
    ax.add_patch(Circle((0, 0), p.orbit.earth_radius_m / 1e3, color="#9cc3e6", zorder=0, label="Earth"))
    extent = p.orbit.earth_radius_m / 1e3
    for key in ("system", "payload1", "payload2"):
        xy = _orbit_xy(s, key, plane)
        label = "before the release" if key == "system" else f"{key} achieved (r_apo {s[f'release_{key}_r_apo_m'] / 1e3:.1f} km)"
        ax.plot(xy[:, 0], xy[:, 1], color=COLOURS.get(key, "0.5"), ls=":" if key == "system" else "-", lw=1.0, label=label)
        extent = max(extent, np.abs(xy).max())
    for body in sorted({k.partition(".")[0] for k in targets}):
        points, _ = conic_points_from_elements(*target_elements(s, body, targets), n_points=721)
        xy = points @ plane[:, :2] / 1e3
        asked = ", ".join(f"{k.partition('.')[2]} = {v:g}" for k, v in targets.items() if k.startswith(body))
        ax.plot(xy[:, 0], xy[:, 1], color=COLOURS[body], ls="--", lw=2.0, alpha=0.5, label=f"{body} target ({asked})")
    finish_orbit_axes(ax, extent)
    met = "met" if results.ds.attrs.get("plan_met") else "not met"
    ax.set_title(f"{results.model}: planned release at Tn = {s['release_orbits']:.4f}, targets {met}", fontsize=9)
    return _save(fig, path)


def energy_gains(results: Results) -> dict:
    """Body → ΔE(t) = m (ε(t) − ε(0)) in J on ``t`` up to the cut (the facility's bodies fly apart after
    it, so its group's ε means nothing there), the payloads' also after it (constant: two-body)."""
    s = release_summary(results)
    before = results.t <= s["release_time_s"]
    out = {}
    for body in ("payload1", "payload2", "facility"):
        if f"eps_{body}" in results and f"release_{body}_mass_kg" in s:
            eps = np.asarray(results[f"eps_{body}"].values, float)
            gain = s[f"release_{body}_mass_kg"] * (eps - eps[0])
            out[body] = gain if body != "facility" else np.where(before, gain, np.nan)
    return out


def plot_plan_efficiency(results: Results, path: str | Path) -> Path:
    """PNG: the bodies' orbital energy gains and the motor work over the run, and the values at the cut.

    The payload's gain per joule of motor work is given twice: in total (the spin it started with
    counts too) and beyond the same release without any spin-up (``plan_baseline_*``, from the search).
    """
    s, a = release_summary(results), results.ds.attrs
    t_orbits = results.orbits
    gains = energy_gains(results)
    work = results["W_motor"].values if "W_motor" in results else np.zeros_like(t_orbits)
    fig = Figure(figsize=(11, 4.5))
    left, right = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for body, gain in gains.items():
        left.plot(t_orbits, gain / 1e6, color=COLOURS[body], lw=0.8, label=f"ΔE {body}")
    left.plot(t_orbits, work / 1e6, color="tab:green", ls="--", label="W_motor")
    left.axvline(s["release_orbits"], color="0.5", lw=0.8, ls=":", label="release")
    left.set_xlabel("Tn")
    left.set_ylabel("energy [MJ]")
    left.legend(fontsize=8)
    left.grid(alpha=0.3)
    cut = int(np.searchsorted(results.t, s["release_time_s"], side="right")) - 1
    names = [n for n in gains] + ["W_motor"]
    values = [float(gains[n][cut]) / 1e6 for n in gains] + [float(work[cut]) / 1e6]
    colours = [COLOURS[n] for n in gains] + ["tab:green"]
    W, body = float(work[cut]), f"payload{int(a.get('plan_release_payload', 1))}"
    title = ""
    if W and body in gains:
        title = f"{body}: {float(gains[body][cut]) / W:.3g} J of orbital energy per J of motor work"
        baseline = a.get(f"plan_baseline_{body}_eps_J_kg")
        if baseline is not None:
            beyond = s[f"release_{body}_mass_kg"] * (s[f"release_{body}_eps_J_kg"] - baseline)
            names.append(f"{body}\nbeyond no spin-up")
            values.append(beyond / 1e6)
            colours.append("tab:orange")
            title += f"\n{beyond / W:.3g} J/J beyond the same release without spin-up"
    right.bar(names, values, color=colours)
    right.axhline(0.0, color="k", lw=0.8)
    right.set_ylabel("at the cut [MJ]")
    right.tick_params(axis="x", labelsize=8)
    right.set_title(title, fontsize=9)
    right.grid(alpha=0.3, axis="y")
    fig.suptitle(f"{results.model}: where the spin-up's energy goes", fontsize=10, y=1.04)
    return _save(fig, path)


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path
