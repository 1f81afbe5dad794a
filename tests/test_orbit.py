"""Orbit utilities against the thesis' printed numbers and a textbook example."""

import math

import numpy as np
import pytest

from mmet_mb import Parameters
from mmet_mb import orbit


def test_thesis_time_spans():
    """Thesis p. 3 (eq. 1.1.11): Tn = 40.01 → 3.18183e5 s, Tn = 400.01 → 3.1811e6 s, Tn = 4.01 → 3.1890e4 s.

    The thesis prints 3.1899e4 s for Tn = 4.01, which does not match its own T (the other two spans
    agree to 1e-5); SPEC §1 reads it as a typo for 3.1890e4. Tolerance 1e-4 relative (the printed
    precision of 3.1811e6 is 5 digits).
    """
    T = Parameters().orbit.period_s
    for tn, printed in ((40.01, 3.18183e5), (400.01, 3.1811e6), (4.01, 3.1890e4)):
        assert orbit.time_of_orbits(tn, T) == pytest.approx(printed, rel=1e-4)


def test_period_of_the_thesis_orbit():
    """T = 2π sqrt(a^3/μ) with r_per = 6.89e6 m, e = 0.2, μ = 6.6742e-11 · 5.975e24 (SPEC §1: ≈ 7952.5 s)."""
    o = Parameters().orbit
    assert o.semi_major_axis_m == pytest.approx(8.6125e6, rel=1e-12)
    assert o.apogee_radius_m == pytest.approx(1.0335e7, rel=1e-12)
    assert o.period_s == pytest.approx(7952.5, abs=0.05)


def test_curtis_example_4_3_elements():
    """Curtis, Orbital Mechanics for Engineering Students, Example 4.3 (printed to 4 digits):
    r = (−6045, −3490, 2500) km, v = (−3.457, 6.618, 2.533) km/s, μ = 398600 km^3/s^2 →
    h = 58310 km^2/s, i = 153.2°, Ω = 255.3°, e = 0.1712, ω = 20.07°, θ = 28.45°, r_p = 7284 km, r_a = 10290 km."""
    mu = 398600e9
    el = orbit.elements_from_state([-6045e3, -3490e3, 2500e3], [-3457.0, 6618.0, 2533.0], mu)
    deg = math.degrees
    assert el.specific_angular_momentum == pytest.approx(58310e6, rel=2e-4)
    assert deg(el.inclination) == pytest.approx(153.2, abs=0.05)
    assert deg(el.raan) % 360 == pytest.approx(255.3, abs=0.05)
    assert el.e == pytest.approx(0.1712, abs=1e-4)
    assert deg(el.arg_perigee) % 360 == pytest.approx(20.07, abs=0.01)
    assert deg(el.true_anomaly) % 360 == pytest.approx(28.45, abs=0.01)
    assert el.perigee_radius_m == pytest.approx(7284e3, rel=2e-4)
    assert el.apogee_radius_m == pytest.approx(10290e3, abs=5e3)  # printed to 4 digits: ±½ unit = 5 km


@pytest.mark.parametrize("nu", [0.0, 1.0, 2.5, -2.0])
def test_state_elements_round_trip(nu):
    """elements → state → elements returns the elements to round-off (1e-9 relative / rad)."""
    mu = 3.98783e14
    a, e, i, raan, argp = 8.6125e6, 0.2, 0.4, 1.1, -0.7
    r, v = orbit.state_from_elements(a, e, i, raan, argp, nu, mu)
    el = orbit.elements_from_state(r, v, mu)
    assert el.a_m == pytest.approx(a, rel=1e-9)
    assert el.e == pytest.approx(e, rel=1e-9)
    for got, want in ((el.inclination, i), (el.raan, raan), (el.arg_perigee, argp), (el.true_anomaly, nu)):
        assert math.remainder(got - want, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_kepler_propagation_returns_after_one_period():
    """The analytic propagator closes after one period and matches vis-viva speed (1e-9 relative)."""
    o = Parameters().orbit
    r, v = orbit.kepler_state_at([0.0, o.period_s / 3, o.period_s], o.semi_major_axis_m, o.eccentricity,
                                 0.0, 0.0, 0.0, 0.0, o.mu)
    assert np.allclose(r[2], r[0], rtol=0, atol=1e-6 * o.semi_major_axis_m)
    speed = np.linalg.norm(v[1])
    vis_viva = math.sqrt(o.mu * (2 / np.linalg.norm(r[1]) - 1 / o.semi_major_axis_m))
    assert speed == pytest.approx(vis_viva, rel=1e-9)
