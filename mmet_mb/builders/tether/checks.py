"""What an elastic tether needs from the parameters before it is built (docs/model.md §2.6).

* **Mass points have mass**: the discretised models refuse a density that gives a point less than
  1e-6 kg, 0 included (their points' spring-dampers and modes divide by the point masses); the massless
  models have no tube mass anyway.
* **The tether holds the payloads at the initial spin**: the static balance of §7.7 must exist with a
  stretch of at most the segment's own length (strain ≤ 1). With the outer bodies' masses m_j at
  x_j = x0_j + Σ_{i≤j} s_i and κ the spin-plus-tidal acceleration per metre, segment i carries
  T_i = κ Σ_{j≥i} m_j x_j and stretches s_i = T_i/k_i: the linear system (I − B) s = b with
  B = κ K⁻¹ U M L (U, L the triangular matrices of ones). A non-negative balance exists iff the spectral
  radius of B is below 1, i.e. iff the solution is positive (B ≥ 0, b > 0); for one massless sub-span s = κ m x0/(k − κ m), so the strain limit reads
  EA/L0 ≥ κ m (x0 + L0)/L0, about twice the threshold k = κ m where no balance exists.
* **The rotor's static lead is an angle**: τ/(2 k_root,eff) must be finite.
* **The step is one a run can take**: the default explicit step is set by the fastest mode
  (:mod:`.modes`); one shorter than :data:`mmet_mb.validation.MIN_STEP_S` is refused, naming the mode
  and the parameters that set it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ...errors import ParameterError
from ...validation import MIN_BODY_MASS_KG, check_step as check_step_length

MAX_STATIC_STRAIN = 1.0     # a linear spring stretched beyond twice its length is no model of a tether


def check_mass_points(p, point_masses, model: str) -> None:
    """The discretised models' mass points carry the tube's mass: each at least MIN_BODY_MASS_KG (a density of
    2e-311 kg/m³ gave points of 1e-318 kg, whose modes were NaN)."""
    if not len(point_masses):
        return
    lightest = float(np.min(point_masses))
    if lightest >= MIN_BODY_MASS_KG:
        return
    rho = p.tether.density_kg_m3
    floor = f"≥ {rho * MIN_BODY_MASS_KG / lightest:.3g} kg/m^3 with this tube" if lightest > 0 else "(0, inf)"
    raise ParameterError(f"tether.density_kg_m3 = {rho!r} kg/m^3 gives the mass points of {model} {lightest:.3g} kg "
                         f"(at least {MIN_BODY_MASS_KG:g} kg each): allowed range {floor} in the discretised "
                         f"models (the massless_* models have a massless tether)")


def static_strain(kappa: float, masses, x0, k_segments, lengths) -> np.ndarray:
    """Strain s_i/ℓ_i of each segment at the static balance of the spin load (module docstring); inf where
    no balance exists (spectral radius of B ≥ 1). For κ > 0. ``x0`` are the bodies' distances from the
    hub with every segment unstretched, ``k_segments`` the segments' stiffnesses (N/m)."""
    masses, x0 = np.asarray(masses, float), np.asarray(x0, float)
    k, ell = np.asarray(k_segments, float), np.asarray(lengths, float)
    n = len(masses)
    upper, lower = np.triu(np.ones((n, n))), np.tril(np.ones((n, n)))
    with np.errstate(all="ignore"):
        B = kappa * (upper * masses[None, :]) @ lower / k[:, None]
        b = kappa * upper @ (masses * x0) / k
        if not (np.isfinite(B).all() and np.isfinite(b).all()):
            return np.full(n, math.inf)
        try:
            stretch = np.linalg.solve(np.eye(n) - B, b)
        except np.linalg.LinAlgError:           # I − B singular: ρ(B) = 1 exactly
            return np.full(n, math.inf)
        strain = stretch / ell
    # B ≥ 0 and b > 0: a solution s > 0 means B s = s − b < s, so ρ(B) < 1 (Perron–Frobenius), and
    # ρ(B) < 1 gives s = Σ B^k b > 0; so "no positive solution" is "no balance" (no eigenvalues needed).
    if not (np.isfinite(strain).all() and (stretch > 0.0).all()):
        return np.full(n, math.inf)
    return strain


def check_tether_holds(p, kappa: float, masses, x0, k_segments, lengths) -> None:
    """Refuse a tether too soft for the initial spin (strain at the static balance > MAX_STATIC_STRAIN),
    naming the smallest Young's modulus that holds with the other parameters as they are."""
    if not kappa > 0.0:                   # compressive tidal load, no spin tension: nothing to hold
        return
    strain = float(np.max(static_strain(kappa, masses, x0, k_segments, lengths)))
    if strain <= MAX_STATIC_STRAIN:
        return
    E = p.tether.youngs_modulus_Pa

    def excess(log_scale):       # k ∝ E: strain at E·10^log_scale minus the limit (finite for brentq)
        with np.errstate(all="ignore"):
            stiffer = np.asarray(k_segments, float) * 10.0**log_scale
        return min(float(np.max(static_strain(kappa, masses, x0, stiffer, lengths))), 1e300) - MAX_STATIC_STRAIN
    upper = next((d for d in (1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0) if excess(d) < 0.0), None)
    needed = f"E ≥ {E * 10.0 ** brentq(excess, 0.0, upper, xtol=1e-12):.4g} Pa" if upper else "a stiffer tether"
    state = "no static balance exists" if math.isinf(strain) else f"a static strain of {strain:.3g}"
    raise ParameterError(
        f"tether.youngs_modulus_Pa = {E:g} Pa is too soft to hold the payloads at the initial spin "
        f"(initial.spin_rate_ratio = {p.initial.spin_rate_ratio:g}, payload.mass_kg = {p.payload.mass_kg:g}, "
        f"tether.length_m = {p.tether.length_m:g}): {state} (the static strain must be at most {MAX_STATIC_STRAIN:g}); needs {needed}")


# The parameters that set each mode of :func:`.modes.default_step`, for the message.
MODE_PARAMETERS = {
    "axial": "tether.youngs_modulus_Pa, payload.mass_kg, tether.density_kg_m3, discretisation.points_per_subspan",
    "twist": "tether.shear_modulus_Pa, tether.outer_radius_m, tether.inner_radius_m, payload.radius_m, "
             "discretisation.points_per_subspan",
}


def check_step(p, step_s: float, modes: dict[str, float]) -> None:
    """The default step of an elastic model against the shortest allowed, naming its fastest mode."""
    fastest = max(modes, key=modes.get)
    source = (f"the {fastest} mode at {modes[fastest]:.3g} rad/s "
              f"({MODE_PARAMETERS.get(fastest, 'numerical, docs/model.md §7.3')})")
    check_step_length(p, step_s, source)


def check_root_lead(p, lead_rad: float) -> None:
    """The rotor starts at its static lead τ/(2 k_root,eff) over the tether (:mod:`.bodies`); a root clamp so
    soft that the lead is not a finite angle (k_root = 5e-324 N m/rad) is refused. Large finite leads run
    (τ = 1e9 N m on the default clamp: 50 rad)."""
    if not math.isfinite(lead_rad):
        raise ParameterError(f"tether.root_stiffness_Nm_rad = {p.tether.root_stiffness_Nm_rad:g} N m/rad is too soft "
                             f"for motor.torque_Nm = {p.motor.torque_Nm:g} N m: the rotor's static lead "
                             f"τ/(2 k_root) is not finite (use 0 for no clamp in the flexible models)")
