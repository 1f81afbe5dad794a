"""J2 on a point mass against first-order secular theory and an independent scipy propagation."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mmet_mb import Parameters, build, orbit, simulate
from mmet_mb.energy import energy_audit


def j2_params(inclination_deg: float) -> Parameters:
    p = Parameters()
    p.orbit.inclination_rad = math.radians(inclination_deg)
    p.orbit.raan_rad, p.orbit.arg_perigee_rad = 0.4, 0.3
    p.environment.j2 = True
    return p


def first_order_rates(p: Parameters) -> tuple[float, float]:
    """Ω̇ = −(3/2) n J2 (R/p)² cos i and ω̇ = (3/4) n J2 (R/p)² (5 cos² i − 1), rad/s (Vallado 2013, eqs.
    9-41, 9-42), of the parameters' orbit."""
    o, env = p.orbit, p.environment
    factor = o.mean_motion * env.j2_coefficient * (env.j2_reference_radius_m / (o.semi_major_axis_m * (1 - o.eccentricity**2))) ** 2
    cos_i = math.cos(o.inclination_rad)
    return -1.5 * factor * cos_i, 0.75 * factor * (5 * cos_i**2 - 1)


def test_off_adds_no_items():
    """Off means off: with j2 and drag false the point-mass scene has exactly the items it always had."""
    p = Parameters()
    plain = build("point_mass", p)
    assert plain.environment is None
    p.environment.drag_coefficient = 3.0     # changing a parameter of a switched-off effect adds nothing
    again = build("point_mass", p)
    assert again.mbs.systemData.NumberOfObjects() == plain.mbs.systemData.NumberOfObjects()
    assert again.mbs.systemData.NumberOfMarkers() == plain.mbs.systemData.NumberOfMarkers()


@pytest.mark.parametrize("inclination_deg", [28.5, 97.0])
def test_secular_node_and_perigee_rates(inclination_deg):
    """Fitted secular rates of Ω and ω over 20 orbits vs first-order theory (Vallado 2013, eqs. 9-41, 9-42):
    Ω̇ = −(3/2) n J2 (R/p)² cos i,  ω̇ = (3/4) n J2 (R/p)² (5 cos² i − 1); within 2 %.

    The osculating elements are sampled once per orbit (t = kT, the same mean anomaly up to O(J2)), so
    the short-period J2 terms nearly repeat and the straight-line fit sees the secular drift. Theory's
    rates are first order in J2 with mean elements; osculating vs mean a, e differ by O(J2) ≈ 1e-3."""
    p = j2_params(inclination_deg)
    results = simulate(build("point_mass", p), 20.0)
    raan_rate, argp_rate = fitted_rates(results, p)
    raan_theory, argp_theory = first_order_rates(p)
    print(f"i = {inclination_deg}°: dΩ/dt {raan_rate:.6e} vs {raan_theory:.6e} rad/s; "
          f"dω/dt {argp_rate:.6e} vs {argp_theory:.6e} rad/s")
    assert raan_rate == pytest.approx(raan_theory, rel=0.02)
    assert argp_rate == pytest.approx(argp_theory, rel=0.02)
    # The books balance with the J2 potential: E_kin + E_grav + E_grav_J2 constant to RK44's error.
    audit = energy_audit(results)
    assert np.abs(audit - audit[0]).max() <= 1e-9 * results["E_kin"].values[0]


def test_against_an_independent_scipy_propagation():
    """4.01 orbits of a point mass with J2 vs scipy's DOP853 at rtol 1e-12, the acceleration written here in
    its own form (radial and latitudinal parts of −∇U, U = −μ/r [1 − J2 (R/r)² (3 sin²φ − 1)/2]). The
    Exudyn RK44 run at the default step is as close as its Kepler run is to the analytic orbit (8 cm,
    tests/test_rigid_models.py): bound 1 m, as there."""
    p = j2_params(50.0)
    results = simulate(build("point_mass", p), 4.01)
    o, env = p.orbit, p.environment
    mu, J2, R = o.mu, env.j2_coefficient, env.j2_reference_radius_m

    def rhs(_, y):
        r = y[:3]
        rn = np.linalg.norm(r)
        s = r[2] / rn                                   # sin of the geocentric latitude
        # −∇ of −μ/r [1 − J2 (R/r)² (3 s² − 1)/2], with ∇s = (ẑ − s r̂)/r
        radial = -mu / rn**2 * (1 - 1.5 * J2 * (R / rn) ** 2 * (3 * s * s - 1))
        lateral = -mu / rn**2 * 3 * J2 * (R / rn) ** 2 * s
        r_hat = r / rn
        a = radial * r_hat + lateral * (np.array([0.0, 0.0, 1.0]) - s * r_hat)
        return np.concatenate([y[3:], a])

    r0, v0 = orbit.state_from_elements(o.semi_major_axis_m, o.eccentricity, o.inclination_rad, o.raan_rad,
                                       o.arg_perigee_rad, o.true_anomaly_rad, mu)
    reference = solve_ivp(rhs, (0.0, results.t[-1]), np.concatenate([r0, v0]), method="DOP853",
                          t_eval=results.t, rtol=1e-12, atol=1e-6)
    error = np.linalg.norm(results["r_com"].values - reference.y[:3].T, axis=1).max()
    shift = np.linalg.norm(reference.y[:3, -1] - orbit.kepler_state_at(
        [results.t[-1]], o.semi_major_axis_m, o.eccentricity, o.inclination_rad, o.raan_rad, o.arg_perigee_rad,
        o.true_anomaly_rad, mu)[0][0])
    print(f"J2 position error over Tn = 4.01: {error:.3e} m (J2 moves the mass {shift:.3e} m off Kepler)")
    assert shift > 1e4            # J2 matters here: the comparison is not a Kepler one in disguise
    assert error < 1.0


def fitted_rates(results, p):
    """Straight-line rates (rad/s) of the CoM's osculating Ω and ω, sampled once per orbit."""
    every = p.solver.samples_per_orbit
    r, v, t = results["r_com"].values[::every], results["v_com"].values[::every], results.t[::every]
    elements = [orbit.elements_from_state(ri, vi, p.orbit.mu) for ri, vi in zip(r, v)]
    return (np.polyfit(t, np.unwrap([el.raan for el in elements]), 1)[0],
            np.polyfit(t, np.unwrap([el.arg_perigee for el in elements]), 1)[0])


def test_mmet_centre_of_mass_precesses_like_a_point():
    """rigid_mmet over 20 orbits at i = 40°: the J2 part of its CoM's secular Ω and ω rates (the run with
    J2 minus the same run without, which removes the small precession of the extended spinning body's
    own quadrupole) matches first-order theory within 2 %, as the point mass does."""
    p = j2_params(40.0)
    with_j2 = fitted_rates(simulate(build("rigid_mmet", p), 20.0), p)
    p_off = j2_params(40.0)
    p_off.environment.j2 = False
    without = fitted_rates(simulate(build("rigid_mmet", p_off), 20.0), p_off)
    theory = first_order_rates(p)
    measured = (with_j2[0] - without[0], with_j2[1] - without[1])
    print(f"rigid_mmet CoM: J2 rates dΩ/dt {measured[0]:.6e} vs {theory[0]:.6e}, dω/dt {measured[1]:.6e} vs "
          f"{theory[1]:.6e} rad/s (without J2: {without[0]:.3e}, {without[1]:.3e})")
    assert measured[0] == pytest.approx(theory[0], rel=0.02)
    assert measured[1] == pytest.approx(theory[1], rel=0.02)


def j2_acceleration_written_out(r, mu, J2, R):
    """Vallado (2013) eq. 8-41's J2 acceleration, component by component, m/s² (points (n, 3))."""
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    rn = np.linalg.norm(r, axis=1)
    k = -1.5 * J2 * mu * R**2 / rn**5
    return np.stack([k * x * (1 - 5 * z**2 / rn**2), k * y * (1 - 5 * z**2 / rn**2), k * z * (3 - 5 * z**2 / rn**2)], axis=1)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rigid_j2_set_carries_the_bodies_j2_force_and_torque(seed):
    """rigid_mmet's J2 set (3 of its gravity points, reweighted: pieces.j2_points) against the J2 force and
    the J2 part of the gravity-gradient torque summed over its 13 bodies (tether mass points, payloads,
    motor; cylinders as points: their own second moments are 1e-10 of the tether's), at a random attitude
    about the CoM. Both sets have the body's mass, centre of mass and second moments, so they differ at the
    next order, (d/r)² ≈ 5e-5 of the J2 terms: bound 1e-3 for the torque, 1e-6 for the force (its
    quadrupole part is itself (d/r)² of it). J2 costs no extra connector: its 3 symbolic connectors
    replace the 3 native ones at the same points."""
    from scipy.spatial.transform import Rotation
    from mmet_mb.simulation import current_states
    p = j2_params(40.0)
    scene = build("rigid_mmet", p)
    mu, J2, R = p.orbit.mu, p.environment.j2_coefficient, p.environment.j2_reference_radius_m
    states = current_states(scene, 0.0)
    r0 = states.position["tether"][0]
    attitude = Rotation.random(random_state=seed).as_matrix() @ states.rotation["tether"][0]

    def force_and_torque(local_points, masses):
        arms = np.asarray(local_points, float) @ attitude.T
        forces = np.asarray(masses, float)[:, None] * j2_acceleration_written_out(r0 + arms, mu, J2, R)
        return forces.sum(axis=0), np.cross(arms, forces).sum(axis=0)

    bodies_F, bodies_tau = force_and_torque([b.local_position for b in scene.bodies], [b.mass_kg for b in scene.bodies])
    (name, points, masses), = scene.environment["j2_sets"]
    set_F, set_tau = force_and_torque(points, masses)
    gg = 3 * mu / np.linalg.norm(r0) ** 3 * scene.nodes[0].inertia_local.max()     # gravity-gradient torque scale
    print(f"J2 force {bodies_F} N (set {set_F}); J2 torque {bodies_tau} N m (set {set_tau}; "
          f"gravity-gradient scale {gg:.3e} N m)")
    assert len(points) == 3
    np.testing.assert_allclose(set_F, bodies_F, rtol=0, atol=1e-6 * np.linalg.norm(bodies_F))
    np.testing.assert_allclose(set_tau, bodies_tau, rtol=0, atol=1e-3 * np.linalg.norm(bodies_tau))
    kinds = [scene.mbs.GetObject(k) for k in range(scene.mbs.systemData.NumberOfObjects())]
    assert sum(o["objectType"] == "ConnectorCartesianSpringDamper" for o in kinds) == 3
    assert sum(o["objectType"] == "ConnectorGravity" and not o["activeConnector"] for o in kinds) == 3
