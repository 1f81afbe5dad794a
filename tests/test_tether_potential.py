"""Tether-tube potential (thesis §3.6.2, Figs. 3.47/3.48): the exact closed form and the mass-point lumping.

Truths used: numerical quadrature (scipy.integrate.quad) of the defining integral; the radial closed form
−μλ ln(r_far/r_near); mass conservation of the lumping; the composite trapezoid rule's order 2 and its
Euler–Maclaurin leading term.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from mmet_mb.figures import plot_potential_comparison
from mmet_mb.parameters import Parameters
from mmet_mb.tether_potential import (
    discrete_tube_potential,
    full_tube_potential,
    monopole_tube_potential,
    potential_error_study,
    subspan_line,
    tube_mass_points,
)

_P = Parameters()
MU = _P.orbit.mu                               # G·M_E = 6.6742e-11 · 5.975e24 m³/s² (docs/model.md)
LINE_DENSITY = _P.tether.line_density_kg_m     # 970 kg/m³ · π(0.005² − 0.0025²) m² ≈ 0.05714 kg/m
SPAN = _P.tether.length_m                      # 50 km
R_HUB = _P.orbit.perigee_radius_m              # 6.89e6 m
R_RIM = _P.motor.radius_m                      # 2 m


def quad_potential(start, direction, length, breakpoints=()):
    """−μλ ∫₀^ℓ ds/|r₀ + s û| by adaptive quadrature, split at the given arc lengths (m)."""
    start = np.asarray(start, float)
    u_hat = np.asarray(direction, float) / np.linalg.norm(direction)
    edges = [0.0, *sorted(breakpoints), length]
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        value, _ = quad(lambda s: 1.0 / np.linalg.norm(start + s * u_hat), a, b, epsabs=0.0, epsrel=2e-14, limit=200)
        total += value
    return -MU * LINE_DENSITY * total


# (start m, direction, length m, quadrature breakpoints m)
GENERIC_LINES = {
    "oblique_3d": ((6.89e6, 1.0e5, -3.0e4), (0.3, 0.8, 0.2), 5.0e4, ()),
    "oblique_inward": ((6.9e6, 2.0e5, 1.0e5), (-0.9, 0.1, 0.3), 2.0e5, ()),
    "tangential_from_closest_point": ((7.0e6, 0.0, 0.0), (0.0, 1.0, 0.0), 1.0e5, ()),
    "crossing_closest_point": ((7.0e6, -2.0e6, 0.0), (0.0, 1.0, 0.0), 4.0e6, (2.0e6,)),
    "grazing_centre_b_1km": ((-3.0e6, 1.0e3, 0.0), (1.0, 0.0, 0.0), 6.0e6, (3.0e6,)),
    "default_subspan_psi_2rad": (*subspan_line(2.0, R_HUB, R_RIM), SPAN, ()),
}


@pytest.mark.parametrize("name", GENERIC_LINES)
def test_full_potential_matches_quadrature(name):
    # Truth: quad of the defining integral. Tolerance 1e-12 relative: the closed form and quad (epsrel
    # 2e-14, its floor is 50 ulp) are both exact to round-off, so they agree to a few ulps of the ~1e11 J result.
    start, direction, length, breakpoints = GENERIC_LINES[name]
    exact = full_tube_potential(MU, LINE_DENSITY, start, direction, length)
    assert exact == pytest.approx(quad_potential(start, direction, length, breakpoints), rel=1e-12)


@pytest.mark.parametrize("sign", [+1.0, -1.0], ids=["radial_outward", "radial_inward"])
def test_radial_tube_removable_singularity(sign):
    # b = 0 exactly (axis-aligned): the textbook ln(x + sqrt(x² + b²)) is ln(0) on the inward branch.
    # Truths: quad and the radial closed form −μλ ln(r_far/r_near); 1e-12 relative (both exact).
    r_near_end = R_HUB + R_RIM
    start, direction = (r_near_end, 0.0, 0.0), (sign, 0.0, 0.0)
    r_other_end = r_near_end + sign * SPAN
    closed_form = -MU * LINE_DENSITY * math.log(max(r_near_end, r_other_end) / min(r_near_end, r_other_end))
    exact = full_tube_potential(MU, LINE_DENSITY, start, direction, SPAN)
    assert np.isfinite(exact)
    assert exact == pytest.approx(closed_form, rel=1e-12)
    assert exact == pytest.approx(quad_potential(start, direction, SPAN), rel=1e-12)
    # Continuity: b = 1e-9 m (near-radial) differs from b = 0 by O(b²/r²) ~ 1e-32, i.e. not at all.
    near_radial = full_tube_potential(MU, LINE_DENSITY, (r_near_end, 1e-9, 0.0), direction, SPAN)
    assert near_radial == pytest.approx(exact, rel=1e-12)
    # b = 1 m is still smooth and matches quadrature.
    start_1m = (r_near_end, 1.0, 0.0)
    assert full_tube_potential(MU, LINE_DENSITY, start_1m, direction, SPAN) == pytest.approx(
        quad_potential(start_1m, direction, SPAN), rel=1e-12)


@pytest.mark.parametrize("sign", [+1.0, -1.0], ids=["outward", "inward"])
def test_radial_tube_off_axis(sign):
    # A radial line not along an axis: b = |r₀ × û| is round-off (≲ 1e-9 m), same truth and tolerance.
    u_hat = np.array([2.0, 3.0, 6.0]) / 7.0
    r_near_end = 7.0e6
    start = r_near_end * u_hat
    r_other_end = r_near_end + sign * SPAN
    closed_form = -MU * LINE_DENSITY * math.log(max(r_near_end, r_other_end) / min(r_near_end, r_other_end))
    assert full_tube_potential(MU, LINE_DENSITY, start, sign * u_hat, SPAN) == pytest.approx(closed_form, rel=1e-12)


def test_full_potential_vectorised_over_start_points():
    psi = np.linspace(0.0, 2.0 * math.pi, 13)
    start, u_hat = subspan_line(psi, R_HUB, R_RIM)
    batch = full_tube_potential(MU, LINE_DENSITY, start, u_hat, SPAN)
    one_by_one = [full_tube_potential(MU, LINE_DENSITY, s, u, SPAN) for s, u in zip(start, u_hat)]
    assert batch.shape == psi.shape
    np.testing.assert_allclose(batch, one_by_one, rtol=1e-15)
    batch_discrete = discrete_tube_potential(MU, LINE_DENSITY, start, u_hat, SPAN, 5)
    np.testing.assert_allclose(
        batch_discrete, [discrete_tube_potential(MU, LINE_DENSITY, s, u, SPAN, 5) for s, u in zip(start, u_hat)],
        rtol=1e-15)


def _fitted_order(start, direction, length, n_values):
    """−slope of log|U_discrete − U_full| against log of the point spacing ℓ/(N+1)."""
    exact = full_tube_potential(MU, LINE_DENSITY, start, direction, length)
    errors = np.array([discrete_tube_potential(MU, LINE_DENSITY, start, direction, length, n) - exact
                       for n in n_values])
    assert np.all(np.diff(np.abs(errors)) < 0.0), "error must fall monotonically with N"
    return -np.polyfit(np.log(np.asarray(n_values) + 1.0), np.log(np.abs(errors)), 1)[0]


N_FIT = (4, 6, 8, 12, 16, 24, 32, 48, 64)


@pytest.mark.parametrize("name", ["oblique_3d", "oblique_inward", "tangential_from_closest_point"])
def test_discrete_potential_converges_second_order_generic(name):
    # Truth: the composite trapezoid rule is second order in the spacing; [1.8, 2.2] allows for the
    # next Euler–Maclaurin term (relative size (h/r)², here < 1e-4) and nothing else.
    start, direction, length, _ = GENERIC_LINES[name]
    assert 1.8 <= _fitted_order(start, direction, length, N_FIT) <= 2.2


@pytest.mark.parametrize("sign", [+1.0, -1.0], ids=["radial_outward", "radial_inward"])
def test_discrete_potential_converges_second_order_radial(sign):
    start = (R_HUB + R_RIM, 0.0, 0.0)
    assert 1.8 <= _fitted_order(start, (sign, 0.0, 0.0), SPAN, N_FIT) <= 2.2


def test_error_study_default_configuration():
    study = potential_error_study(n_values=N_FIT)
    assert study.configurations == ("radial_outward", "radial_inward", "tilted_45deg")
    assert np.all((1.8 <= study.order) & (study.order <= 2.2))
    # The raw slope against N (not N+1) is lower at small N: ≈ 1.86 over N = 4..64, still within range.
    assert np.all((1.8 <= study.order_vs_n) & (study.order_vs_n <= 2.2))
    # Euler–Maclaurin: trapezoid error ≈ (h²/12)·Δf′·ℓ-terms and the part beyond the monopole ≈ (ℓ²/24)·Δf′,
    # so error / |U − U_monopole| ≈ −2/(N+1)² for every orientation; 1e-3 relative covers the (ℓ/r)²,
    # (h/r)² corrections (measured ~3e-5).
    leading_term = -2.0 / (study.n_points + 1.0) ** 2
    np.testing.assert_allclose(study.quadrupole_relative_error, np.broadcast_to(leading_term, study.error.shape),
                               rtol=1e-3)


@pytest.mark.parametrize("n_points, positions", [(0, None), (5, None), (64, None), (None, [0.05, 0.2, 0.5, 0.9])])
def test_discrete_mass_is_exact(n_points, positions):
    # Truth: the tube's mass λℓ; 1e-14 relative (a sum of ≤ 66 positive terms).
    arc_length, mass = tube_mass_points(SPAN, LINE_DENSITY, n_points, positions)
    assert mass.sum() == pytest.approx(LINE_DENSITY * SPAN, rel=1e-14)
    assert arc_length[0] == 0.0 and arc_length[-1] == SPAN
    # Far away the lumped tube looks like its total mass: U → −μ λℓ / r (difference O((ℓ/r)²) ~ 1e-15).
    far = 1.0e12
    u_far = discrete_tube_potential(MU, LINE_DENSITY, (far, 0.0, 0.0), (0.0, 1.0, 0.0), SPAN, n_points, positions)
    assert u_far == pytest.approx(-MU * LINE_DENSITY * SPAN / far, rel=1e-12)


def test_custom_positions_masses_and_equal_spacing_equivalence():
    # Each point carries the tube between the midpoints to its neighbours; ends carry the end pieces.
    positions = [0.05, 0.2, 0.5, 0.9]
    _, mass = tube_mass_points(SPAN, LINE_DENSITY, positions=positions)
    expected_fraction = [0.025, 0.1, 0.225, 0.35, 0.25, 0.05]
    np.testing.assert_allclose(mass / (LINE_DENSITY * SPAN), expected_fraction, rtol=1e-14)
    # The equal-spacing list reproduces the N-point default exactly.
    start, u_hat = subspan_line(0.7, R_HUB, R_RIM)
    by_count = discrete_tube_potential(MU, LINE_DENSITY, start, u_hat, SPAN, 5)
    by_list = discrete_tube_potential(MU, LINE_DENSITY, start, u_hat, SPAN, positions=[k / 6 for k in range(1, 6)])
    assert by_list == pytest.approx(by_count, rel=1e-15)


@pytest.mark.parametrize("positions", [[0.0, 0.5], [0.5, 1.0], [0.6, 0.4], [0.3, 0.3]])
def test_bad_positions_raise(positions):
    with pytest.raises(ValueError):
        tube_mass_points(SPAN, LINE_DENSITY, positions=positions)


@pytest.mark.parametrize("start, direction, length", [
    ((-1.0e6, 0.0, 0.0), (1.0, 0.0, 0.0), 2.0e6),                  # through the centre, along an axis
    (tuple(-1.0e6 * np.array([1.0, 2.0, 2.0]) / 3.0), (1.0, 2.0, 2.0), 2.0e6),  # through it, off-axis (b ~ round-off)
    ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 1.0e5),                     # starts at the centre
    ((-1.0e6, 0.0, 0.0), (1.0, 0.0, 0.0), 1.0e6),                  # ends at the centre
], ids=["through_axis", "through_off_axis", "starts_at_centre", "ends_at_centre"])
def test_tube_through_centre_raises(start, direction, length):
    with pytest.raises(ValueError):
        full_tube_potential(MU, LINE_DENSITY, start, direction, length)


def test_monopole_is_centre_of_mass_point():
    start, u_hat = subspan_line(0.0, R_HUB, R_RIM)
    r_centre = R_HUB + R_RIM + 0.5 * SPAN
    assert monopole_tube_potential(MU, LINE_DENSITY, start, u_hat, SPAN) == pytest.approx(
        -MU * LINE_DENSITY * SPAN / r_centre, rel=1e-15)


def test_plot_potential_comparison_writes_pngs(tmp_path):
    paths = plot_potential_comparison(tmp_path, n_psi=91)
    assert len(paths) == 2
    for path in paths:
        assert path.exists() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
