"""Two-body (Kepler) orbit utilities in the Earth-centred inertial frame. SI units, angles in rad.

Elements are (a, e, i, Ω, ω, ν): semi-major axis (m), eccentricity, inclination, right ascension of the
ascending node, argument of perigee and true anomaly. Elliptic orbits (0 ≤ e < 1) for the state
conversions; :func:`elements_from_state` also reports hyperbolic states (a < 0, e > 1), which a
payload release can produce.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def period(a_m: float, mu: float) -> float:
    """Orbital period 2π sqrt(a^3/μ), s."""
    return 2.0 * math.pi * math.sqrt(a_m**3 / mu)


def time_of_orbits(orbits: float, period_s: float) -> float:
    """Thesis eq. 1.1.11: simulated time t = Tn·T, s."""
    return orbits * period_s


def perifocal_to_eci(inclination: float, raan: float, arg_perigee: float) -> np.ndarray:
    """Rotation matrix R_3(−Ω) R_1(−i) R_3(−ω) taking perifocal (P, Q, W) components to ECI."""
    cO, sO = math.cos(raan), math.sin(raan)
    ci, si = math.cos(inclination), math.sin(inclination)
    cw, sw = math.cos(arg_perigee), math.sin(arg_perigee)
    return np.array([
        [cO * cw - sO * sw * ci, -cO * sw - sO * cw * ci, sO * si],
        [sO * cw + cO * sw * ci, -sO * sw + cO * cw * ci, -cO * si],
        [sw * si, cw * si, ci],
    ])


def state_from_elements(a_m, e, inclination, raan, arg_perigee, true_anomaly, mu):
    """ECI position (m) and velocity (m/s) from Kepler elements (elliptic)."""
    p = a_m * (1.0 - e * e)
    r = p / (1.0 + e * math.cos(true_anomaly))
    r_pf = np.array([r * math.cos(true_anomaly), r * math.sin(true_anomaly), 0.0])
    v_pf = math.sqrt(mu / p) * np.array([-math.sin(true_anomaly), e + math.cos(true_anomaly), 0.0])
    rot = perifocal_to_eci(inclination, raan, arg_perigee)
    return rot @ r_pf, rot @ v_pf


@dataclass(frozen=True)
class OrbitalElements:
    """Osculating elements of a two-body state (SI, rad)."""

    a_m: float
    e: float
    inclination: float
    raan: float
    arg_perigee: float
    true_anomaly: float
    perigee_radius_m: float
    apogee_radius_m: float   # inf for e >= 1
    specific_energy: float    # J/kg
    specific_angular_momentum: float  # m^2/s


def elements_from_state(r, v, mu) -> OrbitalElements:
    """Osculating elements from an ECI state (Curtis, *Orbital Mechanics for Engineering Students*, alg. 4.2)."""
    r, v = np.asarray(r, float), np.asarray(v, float)
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    h = np.cross(r, v)
    hn = np.linalg.norm(h)
    inclination = math.acos(max(-1.0, min(1.0, h[2] / hn)))
    node = np.cross([0.0, 0.0, 1.0], h)
    nn = np.linalg.norm(node)
    e_vec = ((vn * vn - mu / rn) * r - (r @ v) * v) / mu
    e = float(np.linalg.norm(e_vec))
    energy = 0.5 * vn * vn - mu / rn
    a = -mu / (2.0 * energy) if energy != 0.0 else math.inf
    # Equatorial or circular orbits leave Ω / ω undefined: use 0 and measure from the X axis.
    if nn > 1e-12 * hn:
        raan = math.atan2(node[1], node[0])
        n_hat = node / nn
    else:
        raan, n_hat = 0.0, np.array([1.0, 0.0, 0.0])
    w_hat = h / hn
    if e > 1e-12:
        e_hat = e_vec / e
        arg_perigee = math.atan2(np.cross(n_hat, e_hat) @ w_hat, n_hat @ e_hat)
        nu = math.atan2(np.cross(e_hat, r) @ w_hat, e_hat @ r)
    else:
        arg_perigee = 0.0
        nu = math.atan2(np.cross(n_hat, r) @ w_hat, n_hat @ r)
    p = hn * hn / mu
    r_per = p / (1.0 + e)
    r_apo = p / (1.0 - e) if e < 1.0 else math.inf
    return OrbitalElements(a, e, inclination, raan, arg_perigee, nu, r_per, r_apo, energy, hn)


def eccentric_from_mean(mean_anomaly, e, tol=1e-15):
    """Solve Kepler's equation M = E − e sin E (Newton; vectorised)."""
    M = np.asarray(mean_anomaly, float)
    E = np.where(e < 0.8, M, np.pi * np.sign(np.sin(M)) + 0.0 * M)
    for _ in range(50):
        dE = (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
        E = E - dE
        if np.all(np.abs(dE) < tol):
            break
    return E


def true_from_eccentric(E, e):
    return 2.0 * np.arctan2(np.sqrt(1.0 + e) * np.sin(E / 2.0), np.sqrt(1.0 - e) * np.cos(E / 2.0))


def eccentric_from_true(nu, e):
    return 2.0 * np.arctan2(np.sqrt(1.0 - e) * np.sin(nu / 2.0), np.sqrt(1.0 + e) * np.cos(nu / 2.0))


def mean_from_true(nu, e):
    E = eccentric_from_true(nu, e)
    return E - e * np.sin(E)


def kepler_state_at(t, a_m, e, inclination, raan, arg_perigee, true_anomaly0, mu):
    """Analytic two-body position and velocity at times t (s) from the elements at t = 0 (vectorised)."""
    t = np.atleast_1d(np.asarray(t, float))
    n = math.sqrt(mu / a_m**3)
    M = mean_from_true(true_anomaly0, e) + n * t
    nu = true_from_eccentric(eccentric_from_mean(M, e), e)
    p = a_m * (1.0 - e * e)
    r = p / (1.0 + e * np.cos(nu))
    rot = perifocal_to_eci(inclination, raan, arg_perigee)
    r_pf = np.stack([r * np.cos(nu), r * np.sin(nu), 0.0 * r], axis=-1)
    v_pf = math.sqrt(mu / p) * np.stack([-np.sin(nu), e + np.cos(nu), 0.0 * nu], axis=-1)
    return r_pf @ rot.T, v_pf @ rot.T


def local_orbit_frame(r, v):
    """Unit vectors (radial, along_track, normal) of the local orbit frame of state (r, v).

    radial = r/|r|, normal = (r × v)/|r × v| (the orbit normal), along_track = normal × radial (in the
    orbit plane, ahead of the radius; equal to the velocity direction on a circular orbit). ``r`` and
    ``v`` may be single vectors (3,) or rows (n, 3); the result has their shape.
    """
    r, v = np.asarray(r, float), np.asarray(v, float)
    radial = r / _norm(r)
    normal = np.cross(r, v)
    normal = normal / _norm(normal)
    return radial, np.cross(normal, radial), normal


def _norm(x: np.ndarray):
    """|x| of a vector, or of each row (kept as a column, so that x / _norm(x) divides row by row)."""
    return np.linalg.norm(x) if x.ndim == 1 else np.linalg.norm(x, axis=-1, keepdims=True)


def spin_angle(psi_inertial, theta):
    """The spin angle ψ = ψ_in − θ (rad): the tether's in-plane angle from the local outward radial.

    ψ_in is the tether axis' in-plane angle from the perigee direction and θ the true anomaly of the
    centre of mass, so their difference is measured from the radial through the centre of mass. Both
    unwrapped or both not, as the caller keeps them; scalars or arrays.
    """
    return np.subtract(psi_inertial, theta)


def conic_points(r, v, mu, n_points: int = 256, max_radius_m: float | None = None):
    """ECI points (m) of the osculating conic through state (r, v), and whether it is closed.

    Ellipses are sampled uniformly in eccentric anomaly (smooth all round when drawn); hyperbolic or
    parabolic states (a released payload) give the open branch out to ``max_radius_m`` (default 4·|r|).
    A radial state has no conic: the two-point segment [r, r] is returned.
    """
    r = np.asarray(r, float)
    v = np.asarray(v, float)
    if np.linalg.norm(np.cross(r, v)) == 0.0:
        return np.array([r, r]), False
    el = elements_from_state(r, v, mu)
    p = el.specific_angular_momentum**2 / mu
    r_max = max_radius_m if max_radius_m is not None else 4.0 * float(np.linalg.norm(r))
    return _conic(el.a_m, el.e, p, perifocal_to_eci(el.inclination, el.raan, el.arg_perigee), n_points, r_max)


def conic_points_from_elements(a_m, e, inclination, raan, arg_perigee, n_points: int = 256,
                               max_radius_m: float | None = None):
    """ECI points (m) of the conic with these elements, and whether it is closed; as :func:`conic_points`.

    Open conics (e > 1, a < 0) run out to ``max_radius_m`` (default 4 × the perigee radius). A parabola
    (e = 1) has no finite a: pass its state to :func:`conic_points` instead.
    """
    if e == 1.0:
        raise ValueError("conic_points_from_elements: e = 1 (a parabola) has no semi-major axis; use conic_points")
    p = a_m * (1.0 - e * e)
    r_max = max_radius_m if max_radius_m is not None else 4.0 * p / (1.0 + e)
    return _conic(a_m, e, p, perifocal_to_eci(inclination, raan, arg_perigee), n_points, r_max)


def _conic(a_m, e, p, rot, n_points, r_max):
    """Points of a conic (semi-latus rectum p, m) in its perifocal plane, rotated to ECI by ``rot``."""
    if e < 1.0:
        E = np.linspace(0.0, 2.0 * np.pi, n_points, endpoint=False)
        x = a_m * (np.cos(E) - e)
        y = a_m * math.sqrt(1.0 - e**2) * np.sin(E)
        closed = True
    else:
        nu_max = np.arccos(np.clip((p / r_max - 1.0) / e, -1.0, 1.0))
        nu = np.linspace(-nu_max, nu_max, n_points)
        radius = p / (1.0 + e * np.cos(nu))
        x, y = radius * np.cos(nu), radius * np.sin(nu)
        closed = False
    return np.stack([x, y, 0.0 * x], axis=-1) @ rot.T, closed


def period_of_state(r, v, mu) -> float | None:
    """Two-body period (s) of a state, None when it is not bound."""
    el = elements_from_state(r, v, mu)
    return period(el.a_m, mu) if el.specific_energy < 0.0 else None
