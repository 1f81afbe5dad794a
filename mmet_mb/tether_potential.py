"""Gravitational potential of a tether sub-span: the exact continuous tube and its mass-point lumping.

Thesis §3.6.2 / §3.6.4 (Chen 2010): the exact potential of a uniform straight tube in a central field has
a closed form with a ln() term that looks singular when the tube is radial; the thesis replaced the tube
by mass points and compared the "discrete and full tether potential energies" (Figs. 3.47/3.48). This
module provides both potentials and that comparison (its figures: :mod:`mmet_mb.figures.potential`).

Geometry and units (SI): a tube of line density λ (kg/m) runs from the point r₀ (m, Earth-centred) along
the unit vector û over the length ℓ (m). With x = r₀·û + s (signed distance along the line from the point
of closest approach to the Earth's centre) and b = |r₀ × û| (perpendicular distance of the line from
the centre),

    U = −μ λ ∫₀^ℓ ds / |r₀ + s û| = −μ λ ∫_{x₁}^{x₂} dx / sqrt(x² + b²),   x₁ = r₀·û,  x₂ = x₁ + ℓ,

and the textbook antiderivative is asinh(x/b) = ln(x + sqrt(x² + b²)) − ln b. For a radial tube b → 0:
on the outward branch (x > 0) the two ln b terms of the two ends cancel, and on the inward branch
(x < 0) ln(x + sqrt(x² + b²)) → ln(b²/2|x|) → −∞ and the difference of two such numbers is 0·∞ in floating
point. The singularity is removable whenever both ends lie on the same side of the closest-approach
point: there U = −μλ ln(A_far/A_near) with A = |x| + sqrt(x² + b²) taken on that side (for b = 0 this is
−μλ ln(r_far/r_near)). Only a tube that crosses the closest-approach point with b = 0, i.e. passes through
the centre itself, has a truly infinite potential.

The discrete potential lumps the tube into mass points exactly as the models do (docs/model.md, thesis §3.6.2):
points at fractions 0 < f₁ < … < f_N < 1 plus the two ends f = 0 and f = 1, each carrying the tube mass
between the midpoints to its neighbours. With equal spacing f_k = k/(N+1) every interior point carries
λℓ/(N+1) and each end λℓ/(2(N+1)): the composite trapezoid rule, so the error falls as (ℓ/(N+1))².
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .discretisation import lump_subspan

from .parameters import Parameters

# Below this ratio b / max(|x₁|, |x₂|) a line crossing its closest-approach point is indistinguishable, at
# double-precision round-off of b = |r₀ × û|, from one passing through the centre.
_THROUGH_CENTRE_RELATIVE_DISTANCE = 16.0 * np.finfo(float).eps


def _as_line(start, direction, length):
    """Broadcast start (…, 3) m, direction (…, 3) and length (…) m; normalise the direction."""
    r_start = np.asarray(start, dtype=float)
    direction = np.asarray(direction, dtype=float)
    if r_start.shape[-1:] != (3,) or direction.shape[-1:] != (3,):
        raise ValueError("start and direction must be 3-vectors (arrays of shape (..., 3))")
    r_start, direction = np.broadcast_arrays(r_start, direction)
    direction_norm = np.linalg.norm(direction, axis=-1, keepdims=True)
    if np.any(direction_norm == 0.0) or not np.all(np.isfinite(direction_norm)):
        raise ValueError("direction must be a finite, non-zero vector")
    u_hat = direction / direction_norm
    length = np.asarray(length, dtype=float)
    if np.any(length < 0.0) or not np.all(np.isfinite(length)):
        raise ValueError("length must be finite and non-negative")
    return r_start, u_hat, length


def inverse_distance_line_integral(x_start, length, closest_distance):
    """∫ dx / sqrt(x² + b²) from x₁ = x_start to x₂ = x_start + length, in branch-stable closed form, 1/1.

    ``x_start`` (m) is the signed position of the start along the line, measured from the point of
    closest approach to the centre; ``closest_distance`` b ≥ 0 (m) the distance of the line from the
    centre; ``length`` ≥ 0 (m). Vectorised (numpy broadcasting).

    * Both ends on one side (x₁ ≥ 0, or x₂ ≤ 0, reflected to x ≥ 0): with 0 ≤ x_n ≤ x_f the near and far
      ends, A = x + sqrt(x² + b²), the integral is ln(A_f/A_n) = log1p((A_f − A_n)/A_n) and
      A_f − A_n = ℓ·(1 + (x_n + x_f)/(r_n + r_f)) has no cancellation; b enters only through r, so b = 0
      (a radial tube) is exact: ln(r_f/r_n).
    * Ends on both sides (x₁ < 0 < x₂): ln(A(|x₁|)) + ln(A(x₂)) − 2 ln b, finite for b > 0 and infinite
      (ValueError) when the line passes through the centre.
    """
    x_start, length, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x_start, length, closest_distance)))
    x_end = x_start + length
    outward = x_start >= 0.0
    inward = ~outward & (x_end <= 0.0)
    crossing = ~outward & ~inward

    # Same side: reflect the inward branch onto the outward one (the integrand is even in x).
    x_near = np.where(inward, -x_end, x_start)
    x_far = np.where(inward, -x_start, x_end)
    x_near = np.where(crossing, 0.0, x_near)   # placeholders; the crossing entries are replaced below
    x_far = np.where(crossing, 1.0, x_far)
    r_near, r_far = np.hypot(x_near, b), np.hypot(x_far, b)
    a_near = x_near + r_near
    if np.any(a_near[~crossing] == 0.0):
        raise ValueError("a tube end lies at the centre of attraction: the potential is infinite")
    with np.errstate(divide="ignore", invalid="ignore"):
        same_side = np.log1p(length * (1.0 + (x_near + x_far) / (r_near + r_far)) / a_near)
    same_side = np.where(length == 0.0, 0.0, same_side)

    result = same_side
    if np.any(crossing):
        x1, x2, bc = -x_start[crossing], x_end[crossing], b[crossing]
        if np.any(bc <= _THROUGH_CENTRE_RELATIVE_DISTANCE * np.maximum(x1, x2)):
            raise ValueError("the tube passes through the centre of attraction: the potential is infinite")
        result = result.copy()
        result[crossing] = np.log(x1 + np.hypot(x1, bc)) + np.log(x2 + np.hypot(x2, bc)) - 2.0 * np.log(bc)
    return result


def full_tube_potential(mu, line_density, start, direction, length):
    """Exact gravitational potential energy −μλ∫₀^ℓ ds/|r₀ + s û| of a uniform straight tube, J.

    mu: gravitational parameter G·M_E, m³/s². line_density: λ, kg/m. start: r₀, the tube's first end,
    m, Earth-centred (3-vector or array (…, 3)). direction: û (normalised here), array (…, 3).
    length: ℓ, m. Returns a float, or an array of the broadcast shape of the leading dimensions.

    Closed form in the branch-stable ln form (module docstring; :func:`inverse_distance_line_integral`):
    exact to round-off for every configuration, including the radial one (b = 0) on either side of the
    Earth. Raises ValueError only for a tube passing through (or ending at) the centre.
    """
    r_start, u_hat, length = _as_line(start, direction, length)
    x_start = np.sum(r_start * u_hat, axis=-1)
    closest_distance = np.linalg.norm(np.cross(r_start, u_hat), axis=-1)   # b, accurate also when small
    potential = -mu * line_density * inverse_distance_line_integral(x_start, length, closest_distance)
    return float(potential) if potential.ndim == 0 else potential


def tube_mass_points(length, line_density, n_points=None, positions=None):
    """Lumped mass points of a tube: (arc_length_m, mass_kg), both of shape (n + 2,), ends included.

    Equal spacing (``n_points`` = N ≥ 0): N interior points at spacing ℓ/(N+1), each λℓ/(N+1), plus the
    two ends (s = 0 and s = ℓ) with the half-segment masses λℓ/(2(N+1)); this is the project's lumping
    (docs/model.md; in the models the end masses are merged into the rotor and the payload).
    ``positions``: strictly increasing fractions in (0, 1), the thesis' "point mass location scheme"
    (Figs. 3.44/3.45); each point carries the tube between the midpoints to its neighbours and the ends
    carry the end pieces (from the end to the first midpoint). Both schemes are the trapezoid rule on their
    grid and conserve the total mass λℓ exactly.
    """
    if positions is not None:
        fractions = np.asarray(positions, dtype=float).ravel()
        if n_points is not None and n_points != fractions.size:
            raise ValueError(f"n_points = {n_points} does not match the {fractions.size} positions given")
        if np.any((fractions <= 0.0) | (fractions >= 1.0)) or np.any(np.diff(fractions) <= 0.0):
            raise ValueError("positions must be strictly increasing fractions in the open range (0, 1)")
    else:
        if n_points is None or int(n_points) != n_points or n_points < 0:
            raise ValueError(f"n_points must be a non-negative integer, got {n_points!r}")
        fractions = np.arange(1, int(n_points) + 1) / (int(n_points) + 1)
    lumped = lump_subspan(line_density, length, fractions)
    grid = np.concatenate(([0.0], fractions, [1.0]))
    masses = np.concatenate(([lumped.rim_end_mass_kg], lumped.point_masses_kg, [lumped.payload_end_mass_kg]))
    return grid * length, masses


def discrete_tube_potential(mu, line_density, start, direction, length, n_points=None, positions=None):
    """Potential energy −μ Σ m_k/|r_k| of the tube lumped into mass points (:func:`tube_mass_points`), J.

    Arguments and units as :func:`full_tube_potential` (start and direction may be arrays (…, 3); length
    a scalar, m); ``n_points`` N interior points at equal spacing, or ``positions`` as fractions in (0, 1).
    The two end masses sit at the tube's ends, as in the thesis' comparison (in the models they are part of
    the rotor and payload bodies).
    """
    r_start, u_hat, length = _as_line(start, direction, length)
    if length.ndim:
        raise ValueError("discrete_tube_potential takes one scalar length")
    arc_length, mass = tube_mass_points(float(length), line_density, n_points, positions)
    r_points = r_start[..., None, :] + arc_length[:, None] * u_hat[..., None, :]
    distance = np.linalg.norm(r_points, axis=-1)
    if np.any(distance == 0.0):
        raise ValueError("a mass point lies at the centre of attraction: the potential is infinite")
    potential = -mu * np.sum(mass / distance, axis=-1)
    return float(potential) if potential.ndim == 0 else potential


def monopole_tube_potential(mu, line_density, start, direction, length):
    """−μ m / |r_centre|: the tube's whole mass at its midpoint (its centre of mass), J.

    ``full − monopole`` is the tube's quadrupole (gravity-gradient) part plus higher multipoles, the part
    the lumping has to get right for the attitude dynamics.
    """
    r_start, u_hat, length = _as_line(start, direction, length)
    r_centre = np.linalg.norm(r_start + 0.5 * length[..., None] * u_hat, axis=-1)
    potential = -mu * line_density * length / r_centre
    return float(potential) if potential.ndim == 0 else potential


# -- the thesis' comparison (Figs. 3.47/3.48) --------------------------------------------------------

def subspan_line(psi, hub_radius, rim_radius):
    """Start (…, 3) m and direction (…, 3) of sub-span 1 at in-plane spin angle ψ (rad, array or float).

    Hub at (hub_radius, 0, 0) m (perigee on +X, orbit in X–Y); ψ measured from the local outward radial
    (+X) about the orbit normal (+Z); the sub-span starts on the rotor rim, ``rim_radius`` m from the hub.
    """
    psi = np.asarray(psi, dtype=float)
    u_hat = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=-1)
    hub = np.array([hub_radius, 0.0, 0.0])
    return hub + rim_radius * u_hat, u_hat


def default_configuration() -> dict:
    """The default sub-span at perigee: μ, line density, hub (orbit) radius, rim radius and length (SI)."""
    p = Parameters()
    return dict(mu=p.orbit.mu, line_density=p.tether.line_density_kg_m, hub_radius=p.orbit.perigee_radius_m,
                rim_radius=p.motor.radius_m, span_length=p.tether.length_m)


DEFAULT_SPIN_ANGLES = {"radial_outward": 0.0, "radial_inward": math.pi, "tilted_45deg": math.pi / 4}
DEFAULT_N_VALUES = (1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64)


@dataclass(frozen=True)
class PotentialErrorStudy:
    """Discrete-vs-full potential of one sub-span for several orientations and point counts.

    Arrays indexed [configuration, N]; ``potential_full`` and ``potential_monopole`` by configuration.
    ``error`` = U_discrete − U_full, J (signed; the trapezoid rule overestimates ∫ds/|r| where 1/|r| is
    convex along the tube, so the discrete potential is more negative for radial and 45° tubes and less
    negative near-tangential, beyond the angle where 3cos²ψ = 1). ``relative_error`` = error / |U_full|.
    ``quadrupole_relative_error`` = error / |U_full − U_monopole|: the error relative to the part beyond
    the centre-of-mass monopole, which is what gravity-gradient torques come from.
    ``order``: −slope of log|error| vs log(ℓ/(N+1)) (spacing of the points), fitted over ``n_points``;
    ``order_vs_n``: −slope vs log N (the raw slope over N, lower than ``order`` at small N).
    """

    configurations: tuple[str, ...]
    spin_angles: np.ndarray          # ψ, rad
    n_points: np.ndarray             # N interior points per sub-span
    potential_full: np.ndarray       # J
    potential_monopole: np.ndarray   # J
    potential_discrete: np.ndarray   # J
    error: np.ndarray                # J
    relative_error: np.ndarray       # 1
    quadrupole_relative_error: np.ndarray  # 1
    order: np.ndarray                # 1
    order_vs_n: np.ndarray           # 1


def _log_log_slope(x, y):
    """Least-squares slope of log|y| vs log x; NaN with fewer than two points."""
    if len(x) < 2:
        return math.nan
    return float(np.polyfit(np.log(x), np.log(np.abs(y)), 1)[0])


def potential_error_study(mu=None, line_density=None, *, n_values=DEFAULT_N_VALUES, hub_radius=None,
                          rim_radius=None, span_length=None, spin_angles: Mapping[str, float] | None = None,
                          fit_n_min=4) -> PotentialErrorStudy:
    """Error of the mass-point potential of one sub-span against the exact one, over N and orientation.

    Defaults (``None``) come from :class:`mmet_mb.parameters.Parameters`: μ = G·M_E = 3.98783e14 m³/s²,
    λ = 970 kg/m³ · π(0.005² − 0.0025²) m² = 0.05714 kg/m, hub at the perigee radius 6.89e6 m, the
    sub-span of 50 km from the rotor rim 2 m from the hub. ``spin_angles`` maps a name to ψ (rad):
    radial-outward (0), radial-inward (π), tilted 45°. The convergence order is fitted over N ≥ fit_n_min.
    """
    defaults = default_configuration()
    mu = defaults["mu"] if mu is None else mu
    line_density = defaults["line_density"] if line_density is None else line_density
    hub_radius = defaults["hub_radius"] if hub_radius is None else hub_radius
    rim_radius = defaults["rim_radius"] if rim_radius is None else rim_radius
    span_length = defaults["span_length"] if span_length is None else span_length
    spin_angles = dict(DEFAULT_SPIN_ANGLES if spin_angles is None else spin_angles)

    names = tuple(spin_angles)
    psi = np.array([spin_angles[name] for name in names], dtype=float)
    n_points = np.asarray(n_values, dtype=int)
    start, u_hat = subspan_line(psi, hub_radius, rim_radius)
    potential_full = full_tube_potential(mu, line_density, start, u_hat, span_length)
    potential_monopole = monopole_tube_potential(mu, line_density, start, u_hat, span_length)
    potential_discrete = np.stack(
        [discrete_tube_potential(mu, line_density, start, u_hat, span_length, int(n)) for n in n_points], axis=-1)
    error = potential_discrete - potential_full[:, None]
    fit = n_points >= fit_n_min
    order = np.array([-_log_log_slope(n_points[fit] + 1.0, e[fit]) for e in error])
    order_vs_n = np.array([-_log_log_slope(n_points[fit], e[fit]) for e in error])
    return PotentialErrorStudy(
        configurations=names, spin_angles=psi, n_points=n_points, potential_full=potential_full,
        potential_monopole=potential_monopole, potential_discrete=potential_discrete, error=error,
        relative_error=error / np.abs(potential_full[:, None]),
        quadrupole_relative_error=error / np.abs(potential_full - potential_monopole)[:, None],
        order=order, order_vs_n=order_vs_n)
