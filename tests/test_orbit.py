"""Orbit utilities against the thesis' printed numbers and a textbook example."""

import math

import numpy as np
import pytest

from mmet_mb import Parameters
from mmet_mb import orbit


def test_thesis_time_spans():
    """Thesis p. 3 (eq. 1.1.11): Tn = 40.01 → 3.18183e5 s, Tn = 400.01 → 3.1811e6 s, Tn = 4.01 → 3.1890e4 s.

    The thesis prints 3.1899e4 s for Tn = 4.01, which does not match its own T (the other two spans
    agree to 1e-5); docs/model.md §1.2 reads it as a typo for 3.1890e4. Tolerance 1e-4 relative (the printed
    precision of 3.1811e6 is 5 digits).
    """
    T = Parameters().orbit.period_s
    for tn, printed in ((40.01, 3.18183e5), (400.01, 3.1811e6), (4.01, 3.1890e4)):
        assert orbit.time_of_orbits(tn, T) == pytest.approx(printed, rel=1e-4)


def test_period_of_the_thesis_orbit():
    """T = 2π sqrt(a^3/μ) with r_per = 6.89e6 m, e = 0.2, μ = 6.6742e-11 · 5.975e24
    (docs/model.md §1.1: 7952.53 s)."""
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


# -- the local orbit frame, the spin angle and the conic points: against the conic's own equations ---------
MU = 3.98783e14
ELEMENTS = dict(a_m=8.6125e6, e=0.2, inclination=0.4, raan=1.1, arg_perigee=-0.7)


def _state(nu, a_m=8.6125e6, e=0.2, inclination=0.4, raan=1.1, arg_perigee=-0.7):
    return orbit.state_from_elements(a_m, e, inclination, raan, arg_perigee, nu, MU)


@pytest.mark.parametrize("nu", [0.0, 0.9, 2.5, -2.0])
def test_local_orbit_frame_against_the_perifocal_frame(nu):
    """radial = (cos ν, sin ν) and along-track = (−sin ν, cos ν) in the perifocal plane, normal = W.

    Independent of the function's cross products: the rotation's columns P, Q, W and the true anomaly.
    Tolerance 1e-14: a few round-offs of unit vectors.
    """
    P, Q, W = orbit.perifocal_to_eci(0.4, 1.1, -0.7).T
    radial, along, normal = orbit.local_orbit_frame(*_state(nu))
    np.testing.assert_allclose(radial, math.cos(nu) * P + math.sin(nu) * Q, rtol=0, atol=1e-14)
    np.testing.assert_allclose(along, -math.sin(nu) * P + math.cos(nu) * Q, rtol=0, atol=1e-14)
    np.testing.assert_allclose(normal, W, rtol=0, atol=1e-14)


def test_local_orbit_frame_along_track_and_the_flight_path_angle():
    """The velocity makes the flight-path angle γ with the along-track axis: tan γ = e sin ν / (1 + e cos ν)
    (Curtis eq. 2.51); on a circular orbit the along-track axis is the velocity direction. 1e-12 rad."""
    for e, nu in ((0.2, 1.3), (0.0, 0.7), (0.6, -2.2)):
        r, v = _state(nu, e=e)
        radial, along, _ = orbit.local_orbit_frame(r, v)
        gamma = math.atan2(v @ radial, v @ along)
        assert gamma == pytest.approx(math.atan2(e * math.sin(nu), 1 + e * math.cos(nu)), abs=1e-12)


def test_local_orbit_frame_of_rows_equals_that_of_each_state():
    """Rows (n, 3) give, row by row, the frame of each single state (to 1e-15: the two norms sum the
    squares in a different order)."""
    states = [_state(nu) for nu in (0.0, 1.0, 2.0)]
    r, v = np.array([s[0] for s in states]), np.array([s[1] for s in states])
    rows = orbit.local_orbit_frame(r, v)
    for k, (rk, vk) in enumerate(states):
        for got, want in zip(rows, orbit.local_orbit_frame(rk, vk)):
            np.testing.assert_allclose(got[k], want, rtol=0, atol=1e-15)


def test_spin_angle_is_measured_from_the_local_radial():
    """A tether along the local radial has ψ = 0, one along the track ψ = π/2, whatever θ; ψ_in is the
    tether's angle from the perigee direction (atan2 in the perifocal plane). Exact up to 1e-15 rad."""
    P, Q, _ = orbit.perifocal_to_eci(0.4, 1.1, -0.7).T
    theta = np.array([0.0, 0.9, 2.5, 4.0])
    for offset, psi_expected in ((0.0, 0.0), (math.pi / 2, math.pi / 2)):
        axis = np.cos(theta + offset)[:, None] * P + np.sin(theta + offset)[:, None] * Q
        psi_inertial = np.unwrap(np.arctan2(axis @ Q, axis @ P))
        psi = orbit.spin_angle(psi_inertial, theta)
        np.testing.assert_allclose(psi, psi_expected, rtol=0, atol=1e-15)
    assert orbit.spin_angle(3.0, 1.0) == 2.0


def _check_on_conic(points, a_m, e, inclination, raan, arg_perigee):
    """Every point lies in the orbit plane and on r = p / (1 + e cos ν), ν its angle from perigee."""
    P, Q, W = orbit.perifocal_to_eci(inclination, raan, arg_perigee).T
    p = a_m * (1 - e * e)
    radius = np.linalg.norm(points, axis=1)
    nu = np.arctan2(points @ Q, points @ P)
    np.testing.assert_allclose(points @ W, 0.0, rtol=0, atol=1e-8 * abs(a_m))   # 1e-8 of a: round-off
    np.testing.assert_allclose(radius, p / (1 + e * np.cos(nu)), rtol=1e-12)


def test_conic_points_of_an_ellipse():
    """Closed, on the conic, from perigee r_p = a(1 − e) to apogee r_a = a(1 + e); 1e-12 relative."""
    points, closed = orbit.conic_points(*_state(1.0), MU, n_points=256)
    assert closed and points.shape == (256, 3)
    _check_on_conic(points, **ELEMENTS)
    radius = np.linalg.norm(points, axis=1)
    a, e = ELEMENTS["a_m"], ELEMENTS["e"]
    assert radius.min() == pytest.approx(a * (1 - e), rel=1e-12)
    assert radius.max() == pytest.approx(a * (1 + e), rel=1e-12)   # an even count samples E = π


def test_conic_points_of_a_hyperbola_run_out_to_the_radius_asked_for():
    """Open branch, on the conic, symmetric about perigee, both ends at max_radius_m (1e-12 relative)."""
    hyperbola = dict(a_m=-2.0e7, e=1.4, inclination=0.3, raan=0.2, arg_perigee=0.5)
    r, v = _state(0.3, **hyperbola)
    points, closed = orbit.conic_points(r, v, MU, n_points=101, max_radius_m=5e7)
    assert not closed
    _check_on_conic(points, **hyperbola)
    radius = np.linalg.norm(points, axis=1)
    assert radius[0] == pytest.approx(5e7, rel=1e-12) and radius[-1] == pytest.approx(5e7, rel=1e-12)
    assert radius[50] == pytest.approx(hyperbola["a_m"] * (1 - hyperbola["e"]), rel=1e-12)   # perigee
    default, _ = orbit.conic_points(r, v, MU, n_points=11)
    assert np.linalg.norm(default[0]) == pytest.approx(4 * np.linalg.norm(r), rel=1e-12)


@pytest.mark.parametrize("elements", [ELEMENTS, dict(a_m=-2.0e7, e=1.4, inclination=0.3, raan=0.2, arg_perigee=0.5)])
def test_conic_points_from_elements_equal_those_from_a_state(elements):
    """The same conic from its elements as from a state on it (to the 1e-9 round-off of the element
    round trip); the open branch's default end is 4 × the perigee radius."""
    r, v = _state(0.3, **elements)
    perigee_m = elements["a_m"] * (1 - elements["e"])
    from_state, closed_s = orbit.conic_points(r, v, MU, n_points=64, max_radius_m=4 * perigee_m)
    from_elements, closed_e = orbit.conic_points_from_elements(**elements, n_points=64)
    assert closed_s == closed_e == (elements["e"] < 1)
    np.testing.assert_allclose(from_elements, from_state, rtol=0, atol=1e-9 * abs(elements["a_m"]))
    _check_on_conic(from_elements, **elements)


def test_conic_points_from_elements_refuses_a_parabola():
    with pytest.raises(ValueError, match="e = 1"):
        orbit.conic_points_from_elements(7e6, 1.0, 0.0, 0.0, 0.0)
