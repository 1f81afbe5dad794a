"""J2 mean elements (Brouwer–Lyddane, first order) against an independent J2 propagation, and in the
release summary."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mmet_mb import Parameters, orbit
from mmet_mb.environment.mean_elements import brouwer_map, mean_elements, osculating_elements
from mmet_mb.release import ReleaseAt, release_table, simulate_with_release


def j2_orbit(p: Parameters, inclination: float, orbits: float, per_orbit: int = 40):
    """States along a point mass's orbit under −μr/r³ + the J2 acceleration (Vallado 2013 eq. 8-41, written
    out here), scipy's DOP853 at rtol 1e-12, from the parameters' osculating elements at perigee."""
    o, env = p.orbit, p.environment
    mu, j2, radius = o.mu, env.j2_coefficient, env.j2_reference_radius_m

    def rhs(_, y):
        r = y[:3]
        rn = np.linalg.norm(r)
        zz = 5.0 * r[2] ** 2 / rn**2
        a_j2 = -1.5 * j2 * mu * radius**2 / rn**5 * np.array([r[0] * (1 - zz), r[1] * (1 - zz), r[2] * (3 - zz)])
        return np.concatenate([y[3:], -mu * r / rn**3 + a_j2])

    r0, v0 = orbit.state_from_elements(o.semi_major_axis_m, o.eccentricity, inclination, 0.3, 0.5, 0.0, mu)
    t = np.linspace(0.0, orbits * o.period_s, int(orbits * per_orbit) + 1)
    solution = solve_ivp(rhs, (0.0, t[-1]), np.concatenate([r0, v0]), method="DOP853", rtol=1e-12, atol=1e-6,
                         t_eval=t)
    return t, solution.y[:3].T, solution.y[3:].T


def element_table(elements) -> np.ndarray:
    return np.array([[el.a_m, el.e, el.inclination, el.raan, el.arg_perigee, el.mean_anomaly] for el in elements])


@pytest.mark.parametrize("inclination", [0.3, 0.7, 2.0])
def test_mean_elements_are_constant_along_a_j2_orbit(inclination):
    """20 orbits of the default orbit (e = 0.2, perigee 6890 km) under J2, sampled 40 times an orbit: the
    osculating a, e, i swing by O(J2) (measured at i = 0.3 / 0.7 / 2.0 rad: a 7.2 / 11.4 / 21.0 km, e 1.3–1.8e-3,
    i 3–6e-4 rad), the mean ones stay within O(J2²) ≈ 1e-6 relative (a 23 / 17 / 20 m, e 1–3e-6, i 4–10e-7
    rad; bounds 60 m, 1e-5, 1e-5). The mean Ω and ω advance at the first-order secular rates
    −(3/2) n J2 (R/p)² cos i and (3/4) n J2 (R/p)² (5 cos² i − 1) with the mean a, e, i, within 1 % (measured
    0.01–0.3 %: the second-order secular terms), and stay on a straight line to 2e-5 rad (measured 0.4–11e-6)
    where the osculating ω wobbles by 3.5–5.7e-3 rad."""
    p = Parameters()
    mu, j2, radius = p.orbit.mu, p.environment.j2_coefficient, p.environment.j2_reference_radius_m
    t, r, v = j2_orbit(p, inclination, 20.0)
    osculating = element_table(osculating_elements(r[k], v[k], mu) for k in range(len(t)))
    mean = element_table(mean_elements(r[k], v[k], mu, j2, radius) for k in range(len(t)))
    swing, spread = np.ptp(osculating[:, :3], axis=0), np.ptp(mean[:, :3], axis=0)
    print(f"i = {inclination}: osculating swing a {swing[0]:.1f} m, e {swing[1]:.2e}, i {swing[2]:.2e}; "
          f"mean spread a {spread[0]:.2f} m, e {spread[1]:.2e}, i {spread[2]:.2e}")
    assert swing[0] > 1e3 and swing[1] > 2e-4 and swing[2] > 1e-4
    assert spread[0] < 60.0 and spread[1] < 1e-5 and spread[2] < 1e-5
    a, e, i = mean[:, 0].mean(), mean[:, 1].mean(), mean[:, 2].mean()
    factor = math.sqrt(mu / a**3) * j2 * (radius / (a * (1 - e * e))) ** 2
    expected = {3: -1.5 * factor * math.cos(i), 4: 0.75 * factor * (5 * math.cos(i) ** 2 - 1)}
    for column, rate in expected.items():
        angle = np.unwrap(mean[:, column])
        fit = np.polyfit(t, angle, 1)
        residual = np.abs(angle - np.polyval(fit, t)).max()
        wobble = np.abs(np.unwrap(osculating[:, column]) - np.polyval(np.polyfit(t, np.unwrap(osculating[:, column]), 1), t)).max()
        print(f"  {'raan' if column == 3 else 'argp'}: mean rate {fit[0]:.6e} rad/s, secular {rate:.6e}; "
              f"line residual mean {residual:.1e} rad, osculating {wobble:.1e} rad")
        assert fit[0] == pytest.approx(rate, rel=0.01)
        assert residual < 2e-5
        if column == 4:
            assert wobble > 1e-3


def test_mean_to_osculating_round_trip_and_small_inclination():
    """The mean elements map back onto the osculating state (the iteration's fixed point) to 1e-9 in a/a
    and 1e-10 in the other Lyddane variables; at i = 1e-4 rad (Lyddane's form has no 1/sin i) they are
    finite and the mean inclination is within O(J2) of the osculating one."""
    p = Parameters()
    mu, j2, radius = p.orbit.mu, p.environment.j2_coefficient, p.environment.j2_reference_radius_m
    for inclination in (0.7, 1e-4):
        t, r, v = j2_orbit(p, inclination, 0.3, per_orbit=20)
        for k in range(len(t)):
            osc = osculating_elements(r[k], v[k], mu)
            mean = mean_elements(r[k], v[k], mu, j2, radius)
            back = brouwer_map(mean, j2, radius, 1.0)
            assert back.a_m == pytest.approx(osc.a_m, rel=1e-9)
            assert back.e * np.array([math.cos(back.mean_anomaly), math.sin(back.mean_anomaly)]) == pytest.approx(
                osc.e * np.array([math.cos(osc.mean_anomaly), math.sin(osc.mean_anomaly)]), abs=1e-10)
            assert abs(mean.inclination - osc.inclination) < 5e-3


def test_no_mean_elements_at_the_critical_inclination():
    """1 − 5 cos² i = 0 (i = 63.43°): Brouwer's long-period terms are singular, so there are none."""
    p = Parameters()
    o = p.orbit
    r, v = orbit.state_from_elements(o.semi_major_axis_m, o.eccentricity, math.acos(math.sqrt(0.2)), 0.0, 0.0, 0.0,
                                     o.mu)
    assert mean_elements(r, v, o.mu, p.environment.j2_coefficient, p.environment.j2_reference_radius_m) is None


def test_release_summary_gives_mean_elements_with_j2_only():
    """A short rigid_mmet release: with J2 the summary has the mean elements of every row next to the
    osculating ones (mean a within O(J2) = 0.2 % of the osculating a, the payloads' mean e in [0, 1)), and
    the table prints them; without J2 it has none."""
    p = Parameters()
    p.orbit.inclination_rad = 0.7
    T = p.orbit.period_s
    plain = simulate_with_release("rigid_mmet", p, release=ReleaseAt(time_s=0.05 * T), after_orbits=0.01, warn=False)
    assert not any("_mean_" in k for k in plain.ds.attrs)
    p.environment.j2 = True
    results = simulate_with_release("rigid_mmet", p, release=ReleaseAt(time_s=0.05 * T), after_orbits=0.01, warn=False)
    attrs = results.ds.attrs
    for key in str(attrs["release_rows"]).split(","):
        assert attrs[f"release_{key}_mean_a_m"] == pytest.approx(attrs[f"release_{key}_a_m"], rel=2e-3)
        assert 0.0 <= attrs[f"release_{key}_mean_e"] < 1.0
    assert "Brouwer" in attrs["release_mean_elements"]
    assert "  mean" in release_table(results)
