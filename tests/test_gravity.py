"""Gravity points and the gravity-gradient torque against the analytic second-order formula."""

import numpy as np
import pytest

from mmet_mb.gravity import cylinder_inertia, gravity_points, point_mass_inertia, torque_gravity_points


@pytest.mark.parametrize("inertia", [
    np.diag([100.0, 1000.0, 1050.0]),
    cylinder_inertia(1000.0, 1.0, 2.0, axis=0),
    np.diag([5e6, 5e12, 5e12]) ,          # the dumbbell-like rod of the MMET
])
def test_gravity_points_reproduce_mass_and_inertia(inertia):
    """Σm = M, Σm p = 0, Σ m(|p|²I − ppᵀ) = J to 1e-12 relative (exact by construction)."""
    mass = 1000.0
    positions, masses = gravity_points(mass, inertia)
    assert masses.min() >= 0.0
    assert masses.sum() == pytest.approx(mass, rel=1e-12)
    assert np.allclose(masses @ positions, 0.0, atol=1e-9 * np.sqrt(inertia.max() * mass))
    J = sum(point_mass_inertia(m, p) for m, p in zip(masses, positions))
    assert np.allclose(J, inertia, rtol=1e-12, atol=1e-12 * inertia.max())


@pytest.mark.parametrize("inertia", [
    np.diag([100.0, 1000.0, 1050.0]),
    cylinder_inertia(1000.0, 1.0, 2.0, axis=0),
    np.diag([5e6, 5e12, 5e12]),
])
def test_torque_gravity_points_reproduce_mass_and_the_traceless_inertia(inertia):
    """The four-point set: Σm = M, Σm p = 0, its inertia differs from J by a multiple of the identity only
    (which no gravity-gradient torque sees), and its third moments vanish (a symmetric body stays
    symmetric); all to 1e-12 relative (exact by construction)."""
    mass = 1000.0
    positions, masses = torque_gravity_points(mass, inertia)
    assert len(masses) == 4 and masses.min() > 0.0
    assert masses.sum() == pytest.approx(mass, rel=1e-12)
    assert np.allclose(masses @ positions, 0.0, atol=1e-9 * np.sqrt(inertia.max() * mass))
    J = sum(point_mass_inertia(m, p) for m, p in zip(masses, positions))
    shift = (J - inertia)[0, 0]
    assert np.allclose(J - inertia, shift * np.eye(3), rtol=0.0, atol=1e-12 * inertia.max())
    third = np.einsum("k,ki,kj,kl->ijl", masses, positions, positions, positions)
    assert np.allclose(third, 0.0, atol=1e-12 * mass * np.abs(positions).max() ** 3)


@pytest.mark.parametrize("points", [gravity_points, torque_gravity_points])
def test_gravity_gradient_torque_matches_second_order_formula(points):
    """Torque of μ-gravity on the points about the CoM vs 3μ/R³ (r̂ × J r̂) (Hughes, Spacecraft Attitude
    Dynamics, eq. 8.1.7); the difference is of relative order (d/R)² ≈ 1e-12 here."""
    mu, R = 3.98783e14, 7e6
    rng = np.random.default_rng(1)
    A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    J = A @ np.diag([120.0, 900.0, 1000.0]) @ A.T
    positions, masses = points(50.0, J)
    r_hat = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    centre = R * r_hat
    torque = np.zeros(3)
    for m, p in zip(masses, positions):
        r = centre + p
        torque += np.cross(p, -mu * m * r / np.linalg.norm(r) ** 3)
    analytic = 3 * mu / R**3 * np.cross(r_hat, J @ r_hat)
    assert np.allclose(torque, analytic, rtol=1e-6, atol=1e-6 * np.abs(analytic).max())


def test_cylinder_inertia_about_a_coordinate_axis_and_a_direction():
    """Solid cylinder (m = 1000 kg, r = 1 m, h = 2 m): ½ m r² about the axis, m(3r² + h²)/12 across it
    (textbook values 500 and 583.3 kg m²), exactly diagonal for axis 0; about the direction (1, 1, 0)
    the same tensor rotated, R diag Rᵀ with R built here taking x to that direction (1e-12 relative)."""
    m, r, h = 1000.0, 1.0, 2.0
    axial, transverse = 0.5 * m * r**2, m * (3 * r**2 + h**2) / 12.0
    assert np.array_equal(cylinder_inertia(m, r, h, axis=0), np.diag([axial, transverse, transverse]))
    c = s = np.sqrt(0.5)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])          # x → (1, 1, 0)/√2
    expected = R @ np.diag([axial, transverse, transverse]) @ R.T
    assert np.allclose(cylinder_inertia(m, r, h, axis=[1.0, 1.0, 0.0]), expected, rtol=0, atol=1e-12 * transverse)
