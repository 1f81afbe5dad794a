"""The two-body view of a release: per-body osculating elements, Δv, the re-entry check, the printed table.

With ``environment.j2`` on, every row also gets its first-order J2 mean elements (Brouwer 1959 in
Lyddane's 1963 form, as Schaub & Junkins, *Analytical Mechanics of Space Systems*, 4th ed., 2018, App. F;
mmet_mb.environment.mean_elements): ``release_X_mean_a_m``, ``_mean_e``, ``_mean_i_rad``,
``_mean_raan_rad``, ``_mean_argp_rad``, ``_mean_M_rad`` (NaN where they are undefined: near the critical
inclination, unbound orbits), next to the osculating ones; ``release_mean_elements`` names the theory.
The osculating elements of a J2 orbit swing by O(J2) over each orbit (±6 km in a at the default orbit),
the mean ones are constant to O(J2²) (tests/test_environment_mean_elements.py).

Also the two-body observables (``eps_*``, ``h_*``) that every phase of a release run records.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from .. import orbit as kepler
from ..environment.mean_elements import mean_elements
from ..errors import ParameterError
from ..observables import States, scalar_observables
from ..parameters import REENTRY_MARGIN_M
from ..results import Results
from ..scene import Scene
from .condition import TWO_PI


_FLOOR_TEXT = f"Earth radius + {REENTRY_MARGIN_M / 1e3:g} km"


class ReentryWarning(UserWarning):
    """A released body's perigee is below the Earth's surface plus 100 km."""


def body_groups(scene: Scene) -> tuple[list[str], list[str]]:
    """(payload body names, facility body names with mass): the facility is every non-payload body."""
    payloads = [name for name in scene.payloads]
    facility = [b.name for b in scene.bodies if b.name not in payloads and b.mass_kg > 0.0]
    return payloads, facility


def _two_body(r: np.ndarray, v: np.ndarray, mu: float) -> tuple[np.ndarray, np.ndarray]:
    return 0.5 * np.einsum("ni,ni->n", v, v) - mu / np.linalg.norm(r, axis=1), np.linalg.norm(np.cross(r, v), axis=1)


def centre_of_mass(states: States, names: list[str]) -> tuple[np.ndarray, np.ndarray, float]:
    masses = [states.scene.body(n).mass_kg for n in names]
    total = float(sum(masses))
    r = sum(m * states.body_position(n) for m, n in zip(masses, names)) / total
    v = sum(m * states.body_velocity(n) for m, n in zip(masses, names)) / total
    return r, v, total


def two_body_observables(payloads: list[str], facility: list[str], mu: float):
    """scene.extra_observables entry: eps_* (J/kg) and h_* (m²/s) of the payloads and the facility's CoM."""
    def observe(states: States) -> dict:
        out = {}
        for name in payloads:
            out[f"eps_{name}"], out[f"h_{name}"] = _two_body(states.body_position(name), states.body_velocity(name), mu)
        if facility:
            r, v, _ = centre_of_mass(states, facility)
            out["eps_facility"], out["h_facility"] = _two_body(r, v, mu)
        return out
    return observe


def prepare(scene: Scene) -> Scene:
    """Add the two-body observables of the payloads and the facility (the same set in every phase)."""
    payloads, facility = body_groups(scene)
    scene.extra_observables.append(two_body_observables(payloads, facility, scene.params.orbit.mu))
    return scene


_ELEMENT_KEYS = ("a_m", "e", "r_per_m", "r_apo_m", "i_rad", "raan_rad", "argp_rad", "nu_rad", "period_s",
                 "eps_J_kg", "h_m2_s", "speed_m_s")


def _element_attrs(prefix: str, r: np.ndarray, v: np.ndarray, mu: float) -> dict:
    el = kepler.elements_from_state(r, v, mu)
    period = kepler.period(el.a_m, mu) if el.e < 1.0 and el.a_m > 0 else math.inf
    values = (el.a_m, el.e, el.perigee_radius_m, el.apogee_radius_m, el.inclination, el.raan, el.arg_perigee,
              el.true_anomaly, period, el.specific_energy, el.specific_angular_momentum, np.linalg.norm(v))
    return {f"{prefix}_{k}": float(x) for k, x in zip(_ELEMENT_KEYS, values)}


_MEAN_KEYS = ("a_m", "e", "i_rad", "raan_rad", "argp_rad", "M_rad")
MEAN_ELEMENTS_THEORY = "Brouwer-Lyddane, first order in J2 (Schaub & Junkins 2018, App. F)"


def _mean_attrs(prefix: str, r: np.ndarray, v: np.ndarray, p) -> dict:
    """``{prefix}_mean_*`` of the state, J2 about +Z (NaN where undefined)."""
    env = p.environment
    mean = mean_elements(r, v, p.orbit.mu, env.j2_coefficient, env.j2_reference_radius_m)
    values = ((math.nan,) * len(_MEAN_KEYS) if mean is None else
              (mean.a_m, mean.e, mean.inclination, mean.raan, mean.arg_perigee, mean.mean_anomaly))
    return {f"{prefix}_mean_{k}": float(x) for k, x in zip(_MEAN_KEYS, values)}


def summarise_release(scene: Scene, states: States, *, warn: bool = True) -> dict:
    """Flat release summary (attribute names in the module doc) from the state at the release."""
    p = scene.params
    mu = p.orbit.mu
    payloads, facility = body_groups(scene)
    obs = scalar_observables(states)
    t = float(states.t[0])
    r_sys, v_sys = obs["r_com"][0], obs["v_com"][0]
    radial, along, normal = kepler.local_orbit_frame(r_sys, v_sys)
    out: dict = {"release_time_s": t, "release_orbits": t / p.orbit.period_s,
                 "release_theta_rad": math.remainder(float(obs["theta"][0]), TWO_PI),
                 "release_mu": mu, "release_system_mass_kg": float(scene.total_mass_kg)}
    if scene.payloads:
        psi = float(kepler.spin_angle(obs["psi_inertial"][0], obs["theta"][0]))
        out.update(release_psi_rad=math.remainder(psi, TWO_PI), release_psi_dot_rad_s=float(obs["psi_dot"][0]),
                   release_spin_rate_inertial_rad_s=float(obs["psi_dot"][0]) + float(
                       np.cross(r_sys, v_sys) @ normal / (r_sys @ r_sys)))
    out.update(_element_attrs("release_system", r_sys, v_sys, mu))
    with_mean = p.environment.j2
    if with_mean:
        out["release_mean_elements"] = MEAN_ELEMENTS_THEORY
        out.update(_mean_attrs("release_system", r_sys, v_sys, p))
    groups = [(name, [name]) for name in payloads] + ([("facility", facility)] if facility else [])
    names = ["system"]
    for key, members in groups:
        r, v, mass = centre_of_mass(states, members)
        r, v = r[0], v[0]
        out.update(_element_attrs(f"release_{key}", r, v, mu))
        if with_mean:
            out.update(_mean_attrs(f"release_{key}", r, v, p))
        dv = v - v_sys
        out.update({f"release_{key}_mass_kg": mass, f"release_{key}_dv_m_s": float(np.linalg.norm(dv)),
                    f"release_{key}_dv_radial_m_s": float(dv @ radial), f"release_{key}_dv_along_m_s": float(dv @ along),
                    f"release_{key}_dv_normal_m_s": float(dv @ normal)})
        names.append(key)
    out["release_system_mass_kg"] = float(scene.total_mass_kg)
    out["release_rows"] = ",".join(names)
    # Re-entry: every flying body, not only the summary rows (tether mass points fly too).
    floor = p.orbit.reentry_floor_m
    perigees = {}
    for b in scene.bodies:
        if b.mass_kg > 0.0:
            el = kepler.elements_from_state(states.body_position(b.name)[0], states.body_velocity(b.name)[0], mu)
            perigees[b.name] = float(el.perigee_radius_m)
    lowest = min(perigees, key=perigees.get)
    low = [n for n, r in perigees.items() if r < floor]
    out.update(release_perigee_floor_m=floor, release_lowest_perigee_m=perigees[lowest],
               release_lowest_perigee_body=lowest, release_reentry_bodies=",".join(low))
    if low and warn:
        text = ", ".join(f"{n} ({perigees[n] / 1e3:.1f} km)" for n in low)
        warnings.warn(f"released bodies with perigee below {_FLOOR_TEXT} = {floor / 1e3:.1f} km: {text}",
                      ReentryWarning, stacklevel=3)
    return out


def release_summary(results: Results | xr.Dataset | dict) -> dict:
    """The ``release_*`` attributes of a results object (or dataset, or attrs dict)."""
    attrs = results.ds.attrs if isinstance(results, Results) else getattr(results, "attrs", results)
    summary = {k: v for k, v in attrs.items() if k.startswith("release_")}
    if "release_time_s" not in summary:
        raise ParameterError("these results hold no payload release (no release_time_s attribute)")
    return summary


def release_table(results: Results | xr.Dataset | dict) -> str:
    """The release summary as a printable text table (km, deg, m/s)."""
    s = release_summary(results)
    deg = math.degrees
    lines = [f"Release at t = {s['release_time_s']:.6f} s (Tn = {s['release_orbits']:.6f}), "
             f"true anomaly θ = {s['release_theta_rad']:.6f} rad; {s.get('release_kind', '')}: "
             f"{s.get('release_condition', '')}"]
    if "release_psi_rad" in s:
        lines.append(f"ψ = {s['release_psi_rad']:.3e} rad, ψ̇ = {s['release_psi_dot_rad_s']:.6e} rad/s, "
                     f"inertial spin rate {s['release_spin_rate_inertial_rad_s']:.6e} rad/s")
    if "release_psi_residual_rad" in s:
        lines.append(f"event time: Hermite residual {s['release_hermite_residual_rad']:.2e} rad, "
                     f"final residual {s['release_psi_residual_rad']:.2e} rad "
                     f"({'refined once' if s.get('release_refined') else 'no refinement needed'})")
    head = (f"{'body':<10} {'mass kg':>9} {'a km':>11} {'e':>9} {'r_per km':>10} {'r_apo km':>11} {'i deg':>7} "
            f"{'ω deg':>8} {'ν deg':>8} {'T s':>9} {'Δv m/s':>8} {'Δv_r':>7} {'Δv_t':>8} {'Δv_n':>6}")
    lines += [head, "-" * len(head)]
    for key in str(s.get("release_rows", "system")).split(","):
        g = lambda k: s.get(f"release_{key}_{k}", math.nan)  # noqa: E731
        label = "system*" if key == "system" else key
        mass = s["release_system_mass_kg"] if key == "system" else g("mass_kg")
        dv = ("" if key == "system" else
              f" {g('dv_m_s'):>8.2f} {g('dv_radial_m_s'):>7.2f} {g('dv_along_m_s'):>8.2f} {g('dv_normal_m_s'):>6.2f}")
        lines.append(f"{label:<10} {mass:>9.1f} {g('a_m') / 1e3:>11.3f} {g('e'):>9.6f} {g('r_per_m') / 1e3:>10.3f} "
                     f"{g('r_apo_m') / 1e3:>11.3f} {deg(g('i_rad')):>7.3f} {deg(g('argp_rad')) % 360:>8.3f} "
                     f"{deg(g('nu_rad')) % 360:>8.3f} {g('period_s'):>9.1f}{dv}")
        if f"release_{key}_mean_a_m" in s:
            lines.append(f"{'  mean':<10} {'':>9} {g('mean_a_m') / 1e3:>11.3f} {g('mean_e'):>9.6f} {'':>10} {'':>11} "
                         f"{deg(g('mean_i_rad')):>7.3f} {deg(g('mean_argp_rad')) % 360:>8.3f}")
    lines.append("* system: the whole system's centre of mass just before the cut (the pre-release orbit); "
                 "Δv relative to its velocity (radial, along-track, normal)")
    if "release_mean_elements" in s:
        lines.append(f"  mean: J2 mean elements, {s['release_mean_elements']}; the rows above them osculating")
    floor, low = s["release_perigee_floor_m"], s.get("release_reentry_bodies", "")
    if low:
        lines.append(f"RE-ENTRY WARNING: perigee below {floor / 1e3:.1f} km ({_FLOOR_TEXT}): {low}")
    else:
        lines.append(f"re-entry check: every body's perigee is above {floor / 1e3:.1f} km ({_FLOOR_TEXT}); "
                     f"lowest {s['release_lowest_perigee_m'] / 1e3:.3f} km ({s['release_lowest_perigee_body']})")
    return "\n".join(lines)
