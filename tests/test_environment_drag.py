"""Atmospheric drag: the published table, a point mass against an independent scipy integration, the audit."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mmet_mb import Parameters, build, orbit, simulate
from mmet_mb.energy import energy_audit
from mmet_mb.environment import VALLADO_TABLE_8_4, exponential_density


def test_density_follows_vallado_table_8_4():
    """ρ0 at each base altitude, and ρ0 exp(−Δh/H) inside a band (Vallado 2013, Table 8-4 and eq. 8-33)."""
    assert exponential_density(np.array([500e3]))[0] == pytest.approx(6.967e-13, rel=1e-12)
    assert exponential_density(np.array([0.0]))[0] == pytest.approx(1.225, rel=1e-12)
    assert exponential_density(np.array([550e3]))[0] == pytest.approx(6.967e-13 * math.exp(-50 / 63.822), rel=1e-12)
    assert exponential_density(np.array([1500e3]))[0] == pytest.approx(3.019e-15 * math.exp(-500 / 268.0), rel=1e-12)
    assert len(VALLADO_TABLE_8_4) == 28


def drag_params() -> Parameters:
    """Perigee 350 km, e = 0.05, a 100 kg point: about 0.6 km of decay in a over 10 orbits."""
    p = Parameters()
    p.orbit.perigee_radius_m = p.orbit.earth_radius_m + 350e3
    p.orbit.eccentricity = 0.05
    p.orbit.inclination_rad = 0.5
    p.payload.mass_kg = 100.0
    p.environment.drag = True
    return p


def test_semi_major_axis_decay_against_scipy():
    """10 orbits: the decay of the osculating a at the last sample, Exudyn vs scipy's DOP853 (rtol 1e-11)
    on the same model written out here (co-rotating wind, table density by band look-up, the point's
    orientation-averaged cylinder area (2πr² + 2πrL)/4): within 1 %, and the energy audit with W_drag
    closes to 1e-5 of the drag work (measured 1.7e-6, the RK44 audit level of 1e-10 E_kin; W_drag is
    Simpson's rule over the samples, T/400 apart)."""
    p = drag_params()
    results = simulate(build("point_mass", p), 10.0)
    o, env = p.orbit, p.environment
    mu = o.mu
    radius, length = p.payload.radius_m, p.payload.length_m
    ballistic = env.drag_coefficient * (2 * math.pi * radius**2 + 2 * math.pi * radius * length) / 4 / p.payload.mass_kg
    base_m = np.array([1e3 * row[0] for row in VALLADO_TABLE_8_4])

    def density(h):
        k = max(0, int(np.searchsorted(base_m, h, side="right")) - 1)
        h0_km, rho0, scale_km = VALLADO_TABLE_8_4[k]
        return rho0 * math.exp(-(h - 1e3 * h0_km) / (1e3 * scale_km))

    def rhs(_, y):
        r, v = y[:3], y[3:]
        rn = np.linalg.norm(r)
        wind = v - np.cross([0.0, 0.0, env.earth_rotation_rad_s], r)
        a = -mu * r / rn**3 - 0.5 * density(rn - o.earth_radius_m) * ballistic * np.linalg.norm(wind) * wind
        return np.concatenate([v, a])

    r0, v0 = orbit.state_from_elements(o.semi_major_axis_m, o.eccentricity, o.inclination_rad, o.raan_rad,
                                       o.arg_perigee_rad, o.true_anomaly_rad, mu)
    reference = solve_ivp(rhs, (0.0, results.t[-1]), np.concatenate([r0, v0]), method="DOP853",
                          rtol=1e-11, atol=1e-6)
    a_ref = orbit.elements_from_state(reference.y[:3, -1], reference.y[3:, -1], mu).a_m
    r_end, v_end = results["r_com"].values[-1], results["v_com"].values[-1]
    a_end = orbit.elements_from_state(r_end, v_end, mu).a_m
    decay, decay_ref = o.semi_major_axis_m - a_end, o.semi_major_axis_m - a_ref
    audit = energy_audit(results)
    W_drag = float(results["W_drag"].values[-1])
    drift = np.abs(audit - audit[0]).max()
    print(f"a decay over 10 orbits: {decay:.4f} m (Exudyn) vs {decay_ref:.4f} m (scipy); "
          f"W_drag {W_drag:.4e} J, audit drift {drift:.3e} J; drag_force_max {results['drag_force_max'].values.max():.3e} N")
    assert decay_ref > 100.0
    assert decay == pytest.approx(decay_ref, rel=0.01)
    assert W_drag < 0.0
    assert drift <= 1e-5 * abs(W_drag)
    assert results["density_com"].values.max() == pytest.approx(exponential_density(np.array([350e3]))[0], rel=0.01)


def test_environment_figure(tmp_path):
    """The figure of drag work and perigee altitude: a PNG; the perigee altitude it plots starts at the
    parameters' perigee (350 km, to 1 m) and falls while the drag work grows."""
    from mmet_mb.figures import perigee_altitude_m, plot_environment
    p = drag_params()
    results = simulate(build("point_mass", p), 2.0)
    altitude = perigee_altitude_m(results)
    assert altitude[0] == pytest.approx(350e3, abs=1.0)
    assert altitude[-1] < altitude[0]
    png = plot_environment(results, tmp_path / "environment.png")
    assert png.stat().st_size > 10_000
