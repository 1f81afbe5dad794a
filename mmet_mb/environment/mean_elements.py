"""First-order J2 mean elements (Brouwer 1959, in Lyddane's 1963 form) from an osculating state.

The mapping is Brouwer's first-order theory of the J2 problem (D. Brouwer, "Solution of the problem of
artificial satellite theory without drag", *Astron. J.* 64, 1959), with the short- and long-period terms
written in Lyddane's variables (R. H. Lyddane, "Small eccentricities or inclinations in the Brouwer
theory of the artificial satellite", *Astron. J.* 68, 1963: e cos M, e sin M, sin(i/2) cos Ω,
sin(i/2) sin Ω and the mean longitude M + ω + Ω), so it stays regular at e = 0 and i = 0. The equations
are those of H. Schaub and J. L. Junkins, *Analytical Mechanics of Space Systems*, 4th ed., AIAA 2018,
Appendix F, eqs. F.1–F.22 (mean → osculating with γ2 = J2/2 (R/a)², osculating → mean with −γ2), with
one term that their eq. F.11 leaves out: Brouwer's δl + δg, whose 1/e parts Lyddane's e δl (eq. F.12)
carries, leaves the regular remainder (η² − η³)/(4e) γ2' {…} = −e/(η(1 + η)) · (e δl)_short-period in
the mean longitude (it vanishes on a circular orbit; without it the mean argument of perigee of an
e = 0.2 orbit keeps a short-period wobble of the osculating one's size, measured in the tests).

:func:`mean_elements` inverts the mean → osculating map by fixed-point iteration in Lyddane's variables
(so the mean elements map back onto the given state to round-off); the theory itself is first order, so
the mean a, e, i of a J2 orbit are constant, and the mean ω, Ω, M advance at the secular rates, to
O(J2²). Undefined at the critical inclinations (1 − 5 cos² i = 0, i ≈ 63.4° and 116.6°), where
Brouwer's long-period terms are singular: within ``CRITICAL_MARGIN`` of them, and for unbound or
near-parabolic orbits (e ≥ 0.9), :func:`mean_elements` returns None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import orbit as kepler

# |1 − 5 cos² i| below this: no mean elements (the long-period terms grow as 1/(1 − 5 cos² i)²; 0.05 is
# within 0.8° of the critical inclination)
CRITICAL_MARGIN = 0.05
_ITERATIONS = 8


@dataclass(frozen=True)
class MeanElements:
    """Brouwer–Lyddane mean elements: a (m), e, i, Ω, ω, M (rad)."""

    a_m: float
    e: float
    inclination: float
    raan: float
    arg_perigee: float
    mean_anomaly: float


def _lyddane(el: MeanElements) -> np.ndarray:
    """(a, e cos M, e sin M, sin(i/2) cos Ω, sin(i/2) sin Ω, M + ω + Ω)."""
    s = math.sin(0.5 * el.inclination)
    return np.array([el.a_m, el.e * math.cos(el.mean_anomaly), el.e * math.sin(el.mean_anomaly),
                     s * math.cos(el.raan), s * math.sin(el.raan), el.mean_anomaly + el.arg_perigee + el.raan])


def _from_lyddane(x: np.ndarray) -> MeanElements:
    mean_anomaly, raan = math.atan2(x[2], x[1]), math.atan2(x[4], x[3])
    inclination = 2.0 * math.asin(min(1.0, math.hypot(x[3], x[4])))
    return MeanElements(float(x[0]), math.hypot(x[1], x[2]), inclination, raan,
                        math.remainder(x[5] - mean_anomaly - raan, 2.0 * math.pi), mean_anomaly)


def brouwer_map(el: MeanElements, j2: float, radius_m: float, sign: float = 1.0) -> MeanElements:
    """Schaub & Junkins eqs. F.1–F.22 (with the δl + δg remainder, module doc): sign +1 maps mean elements
    to osculating ones, −1 osculating to mean (to first order)."""
    a, e, i, raan, w, M = el.a_m, el.e, el.inclination, el.raan, el.arg_perigee, el.mean_anomaly
    f = kepler.true_from_eccentric(kepler.eccentric_from_mean(M, e), e)
    c, s = math.cos(i), math.sin(i)
    c2 = c * c
    eta2 = 1.0 - e * e
    eta = math.sqrt(eta2)
    g2 = sign * 0.5 * j2 * (radius_m / a) ** 2                               # F.1, F.2
    g2p = g2 / eta2**2                                                      # F.3
    a_r = (1.0 + e * math.cos(f)) / eta2                                    # F.6
    k = 1.0 - 5.0 * c2
    cf = math.cos(f)
    w2f, w1f, w3f = 2 * w + 2 * f, 2 * w + f, 2 * w + 3 * f
    da = a * g2 * ((3 * c2 - 1) * (a_r**3 - 1 / eta**3) + 3 * (1 - c2) * a_r**3 * math.cos(w2f))     # F.7
    # F.8: (1 − 11c² − 40c⁴/k) = s² (1 − 15c²)/k, so that de1/tan i stays finite at i = 0
    long_e = g2p / 8 * e * eta2 * s * s * (1 - 15 * c2) / k * math.cos(2 * w)
    long_e_over_tan_i = g2p / 8 * e * eta2 * s * c * (1 - 15 * c2) / k * math.cos(2 * w)
    poly = 3 * cf + 3 * e * cf**2 + e * e * cf**3
    de = long_e + eta2 / 2 * (g2 * ((3 * c2 - 1) / eta2**3 * (e * eta + e / (1 + eta) + poly)
                                    + 3 * (1 - c2) / eta2**3 * (e + poly) * math.cos(w2f))
                              - g2p * (1 - c2) * (3 * math.cos(w1f) + math.cos(w3f)))                 # F.9
    di = (-e * long_e_over_tan_i / eta2
          + g2p / 2 * c * s * (3 * math.cos(w2f) + 3 * e * math.cos(w1f) + e * math.cos(w3f)))          # F.10
    centre = math.remainder(f - M, 2 * math.pi) + e * math.sin(f)             # f − M + e sin f
    sines = 3 * math.sin(w2f) + 3 * e * math.sin(w1f) + e * math.sin(w3f)
    long_node = -g2p / 8 * e * e * c * (11 + 80 * c2 / k + 200 * c2 * c2 / k**2) * math.sin(2 * w)
    d_raan = long_node - g2p / 2 * c * (6 * centre - sines)                                            # F.13
    ae2 = (a_r * eta) ** 2
    e_dM_short = -g2p / 4 * eta2 * eta * (2 * (3 * c2 - 1) * (ae2 + a_r + 1) * math.sin(f) + 3 * (1 - c2) * (
        (-ae2 - a_r + 1) * math.sin(w1f) + (ae2 + a_r + 1 / 3) * math.sin(w3f)))
    e_dM = g2p / 8 * e * eta2 * eta * s * s * (1 - 15 * c2) / k * math.sin(2 * w) + e_dM_short            # F.12
    longitude = (M + w + raan + g2p / 8 * eta2 * eta * s * s * (1 - 15 * c2) / k * math.sin(2 * w)
                 - g2p / 16 * (2 + e * e - 11 * (2 + 3 * e * e) * c2 - 40 * (2 + 5 * e * e) * c2 * c2 / k
                               - 400 * e * e * c2**3 / k**2) * math.sin(2 * w)
                 + g2p / 4 * (-6 * k * centre + (3 - 5 * c2) * sines) + long_node - g2p / 2 * c * (6 * centre - sines)
                 - e / (eta * (1 + eta)) * e_dM_short)                                                   # F.11 + δl + δg
    d1 = (e + de) * math.sin(M) + e_dM * math.cos(M)                                                  # F.14–F.17
    d2 = (e + de) * math.cos(M) - e_dM * math.sin(M)
    half_s, half_c = math.sin(i / 2), math.cos(i / 2)
    d3 = (half_s + half_c * di / 2) * math.sin(raan) + half_s * d_raan * math.cos(raan)                # F.18–F.21
    d4 = (half_s + half_c * di / 2) * math.cos(raan) - half_s * d_raan * math.sin(raan)
    M_new, raan_new = math.atan2(d1, d2), math.atan2(d3, d4)
    return MeanElements(a + da, math.hypot(d1, d2), 2 * math.asin(min(1.0, math.hypot(d3, d4))), raan_new,
                        math.remainder(longitude - M_new - raan_new, 2 * math.pi), M_new)                # F.22


def osculating_elements(r, v, mu: float) -> MeanElements:
    """The osculating elements of a state in the same form (a, e, i, Ω, ω, M)."""
    el = kepler.elements_from_state(np.asarray(r, float), np.asarray(v, float), mu)
    return MeanElements(float(el.a_m), float(el.e), float(el.inclination), float(el.raan),
                        float(el.arg_perigee), float(kepler.mean_from_true(el.true_anomaly, el.e)))


def mean_elements(r, v, mu: float, j2: float, radius_m: float) -> MeanElements | None:
    """Brouwer–Lyddane mean elements of the ECI state (r m, v m/s), J2 about +Z; None where undefined
    (module doc)."""
    osculating = osculating_elements(r, v, mu)
    if not (0.0 < osculating.a_m and osculating.e < 0.9) or abs(1 - 5 * math.cos(osculating.inclination) ** 2) < CRITICAL_MARGIN:
        return None
    target = _lyddane(osculating)
    mean = brouwer_map(osculating, j2, radius_m, -1.0)
    for _ in range(_ITERATIONS):
        step = target - _lyddane(brouwer_map(mean, j2, radius_m, 1.0))
        step[5] = math.remainder(step[5], 2 * math.pi)
        mean = _from_lyddane(_lyddane(mean) + step)
        if abs(step[0]) < 1e-9 * osculating.a_m and np.abs(step[1:]).max() < 1e-14:
            break
    if not (0.0 < mean.a_m and mean.e < 0.9) or abs(1 - 5 * math.cos(mean.inclination) ** 2) < CRITICAL_MARGIN:
        return None
    return mean


__all__ = ["CRITICAL_MARGIN", "MeanElements", "brouwer_map", "mean_elements", "osculating_elements"]
