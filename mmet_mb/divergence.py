"""Per-sample plausibility checks: the first sample of a chunk that no physical run can reach.

The run loop (``simulation.simulate``) keeps the samples before the first bad one and stops with
``SimulationDiverged``, so that a partial results file never holds a blown-up state. The bounds are
generous on purpose: they catch a numerical blow-up early, not a physical limit (the tether's strength
is checked by the stress monitor).
"""

from __future__ import annotations

import numpy as np

# Farther than this many Earth radii from the Earth's centre (≈ 170 lunar distances): no run of an
# Earth-orbiting tether, tethered or after a release, gets there within its simulated time.
MAX_RADIUS_EARTH_RADII = 1e4
# Faster than 1000 km/s: about 90 × the Earth's escape speed at its surface, far above any tether tip speed.
MAX_SPEED_M_S = 1e6


def first_bad_state(scene, t: np.ndarray, q: np.ndarray, q_t: np.ndarray, states_of) -> tuple[int | None, str]:
    """(index of the first sample whose state is not physical, one-line reason), or (None, "").

    ``q``, ``q_t``: the samples' coordinates; ``states_of(rows)`` decodes the rows given (a slice) into
    :class:`mmet_mb.observables.States` (only finite rows are decoded, so no overflow warning).
    """
    finite = np.isfinite(q).all(axis=1) & np.isfinite(q_t).all(axis=1)
    first, reason = (None, "") if finite.all() else (int(np.argmin(finite)), "non-finite state")
    n_finite = len(t) if first is None else first
    if n_finite == 0:
        return first, f"{reason} at t = {t[first]:.6g} s"
    states = states_of(slice(0, n_finite))
    radii = np.stack([np.linalg.norm(states.position[n.name], axis=1) for n in scene.nodes], axis=1)
    speeds = np.stack([np.linalg.norm(states.velocity[n.name], axis=1) for n in scene.nodes], axis=1)
    earth_m = scene.params.orbit.earth_radius_m
    checks = [(radii.max(axis=1) > MAX_RADIUS_EARTH_RADII * earth_m,
               f"a body is farther than {MAX_RADIUS_EARTH_RADII:g} Earth radii"),
              (speeds.max(axis=1) > MAX_SPEED_M_S, f"a body is faster than {MAX_SPEED_M_S:g} m/s")]
    if scene.stop_below_surface:
        below = radii.min(axis=1) < earth_m
        name = scene.nodes[int(np.argmin(radii[int(np.argmax(below))]))].name if below.any() else ""
        checks.append((below, f"{name} went below the Earth's surface"))
    for bad, why in checks:
        if bad.any() and (first is None or int(np.argmax(bad)) < first):
            first, reason = int(np.argmax(bad)), why
    return (None, "") if first is None else (first, f"{reason} at t = {t[first]:.6g} s")


def first_bad_observable(scene, t: np.ndarray, observables: dict) -> tuple[int | None, str]:
    """(index of the first sample whose observables are not physical, one-line reason), or (None, "").

    A tether stress above the Young's modulus means a strain above 100 %: no tether material stretches
    that far (the strength, a few % of it, is far below), so the elastic model has blown up.
    """
    stress = observables.get("stress_max")
    if stress is None:
        return None, ""
    limit = scene.params.tether.youngs_modulus_Pa
    bad = ~(np.abs(stress) <= limit)                      # also NaN
    if not bad.any():
        return None, ""
    k = int(np.argmax(bad))
    return k, (f"tether stress {stress[k]:.3g} Pa above the Young's modulus {limit:.3g} Pa (strain > 100 %) "
               f"at t = {t[k]:.6g} s")
