"""The rigid models' reduced gravity set (mmet_mb/builders/axial_gravity.py) against the full set it replaces.

The full set (one gravity point per mass point, seven per cylinder) is what the rigid builders made
before the reduction; here it is rebuilt by switching the reduction off, and both sets' central-gravity
force and torque are summed directly (−μ m r/|r|³ per point, independent of Exudyn and of the module).
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mmet_mb import Parameters, build
from mmet_mb.builders import rigid
from mmet_mb.builders.axial_gravity import gauss_nodes, nodes_needed

RIGID = ("dumbbell_tether", "dumbbell_mmet", "cylindrical_mmet", "rigid_mmet")


def test_gauss_nodes_reproduce_the_first_2n_moments_of_a_discrete_measure():
    """13 masses on a line, 5 nodes: Σ w ξ^k = Σ m x^k for k = 0 … 9 (1e-12 of Σ m |x|^k), and not k = 10
    (the quadrature is a genuine reduction, exact to degree 2n − 1 only)."""
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(-5e4, 5e4, 13))
    m = rng.uniform(10.0, 1000.0, 13)
    nodes, weights = gauss_nodes(x, m, 5)
    assert weights.min() > 0.0 and np.all(np.abs(nodes) <= np.abs(x).max())
    for k in range(10):
        assert abs(weights @ nodes**k - m @ x**k) <= 1e-12 * (m @ np.abs(x) ** k)
    assert abs(weights @ nodes**10 - m @ x**10) > 1e-6 * (m @ x**10)


def test_nodes_needed_puts_the_neglected_terms_below_round_off():
    """2n·(x/r)^(2n−2) ≤ 1e-15: n = 5 for a 57 km arm at the Earth's surface, more for a longer one."""
    assert nodes_needed(57e3, 6.371e6, 20) == 5
    assert nodes_needed(570e3, 6.371e6, 20) == 9
    assert nodes_needed(57e3, 6.371e6, 3) == 3           # never more nodes than distinct points


def _sets(model, monkeypatch):
    reduced = build(model, Parameters()).nodes[0]
    with monkeypatch.context() as patch:
        patch.setattr(rigid, "reduce_axial_set", lambda positions, masses, r_min_m: (positions, masses))
        full = build(model, Parameters()).nodes[0]
    return full, reduced


def _force_torque(positions, masses, r, R, mu):
    """Force and torque about the CoM, both in the body frame (the CoM at r in the world, attitude R), summed
    in extended precision: in doubles the roll torque's own round-off (≈ 7e-12 N m for the full set, the
    off-axis points' a·F terms of ≈ 1e3 N m cancelling to ≈ 3e-3 N m) would hide what is compared."""
    wide = np.longdouble
    positions, masses = positions.astype(wide), masses.astype(wide)
    points = (R.T @ r).astype(wide) + positions
    force = -wide(mu) * (masses / np.sqrt((points * points).sum(axis=1)) ** 3)[:, None] * points
    return force.sum(axis=0), np.cross(positions, force).sum(axis=0)


@pytest.mark.parametrize("model", RIGID)
def test_reduced_set_keeps_mass_moments_force_and_torque(model, monkeypatch):
    """Mass and first moments equal to 1e-12, and the traceless part of the second moments (all the
    quadrupole torque depends on; the isotropic part is shifted by the smaller transverse moment);
    force and torque at 200 random attitudes at the Earth's surface, the closest a run gets. Force:
    1e-14 relative (5e-16 measured). Torque: 2e-13 of the gravity-gradient scale 3μ/r³·J_max (8.6e-14
    measured; the module's estimates: moving the cylinders' transverse moments to the CoM,
    (x_max/r)²·J_cylinders/J ≈ 8e-5 · 4e-10, and the shift's change of the axial fourth moment,
    2·J_cylinders/J ≈ 1e-9 of the hexadecapole term, itself ≈ 8e-5 of the torque). Roll torque about the
    tether axis, what drives γ: 1e-10 of its own scale 3μ/r³·|J_yy − J_zz| ≈ 8e-3 N m (1.2e-12
    measured; the full set's own double-precision round-off is 1e-9 of it)."""
    full, reduced = _sets(model, monkeypatch)
    P0, M0 = full.gravity_points_local, full.gravity_masses_kg
    P1, M1 = reduced.gravity_points_local, reduced.gravity_masses_kg
    assert M1.min() > 0.0 and len(M1) <= len(M0)
    assert M1.sum() == pytest.approx(M0.sum(), rel=1e-12)
    S0, S1 = np.einsum("k,ki,kj->ij", M0, P0, P0), np.einsum("k,ki,kj->ij", M1, P1, P1)
    assert np.abs(M1 @ P1 - M0 @ P0).max() <= 1e-12 * np.sqrt(M0.sum() * S0.max())
    traceless = [S - np.trace(S) / 3.0 * np.eye(3) for S in (S0, S1)]
    assert np.allclose(traceless[1], traceless[0], rtol=0.0, atol=1e-12 * S0.max())
    p = Parameters()
    mu, r_min = p.orbit.mu, p.orbit.earth_radius_m
    J = full.inertia_local
    torque_scale = 3 * mu / r_min**3 * J.max()
    roll_scale = 3 * mu / r_min**3 * abs(J[1, 1] - J[2, 2])
    rng = np.random.default_rng(7)
    for k in range(200):
        r = rng.normal(size=3)
        r *= r_min / np.linalg.norm(r)
        R = Rotation.random(random_state=k).as_matrix()
        f0, t0 = _force_torque(P0, M0, r, R, mu)
        f1, t1 = _force_torque(P1, M1, r, R, mu)
        assert np.linalg.norm(f1 - f0) <= 1e-14 * np.linalg.norm(f0)
        assert np.linalg.norm(t1 - t0) <= 2e-13 * torque_scale
        assert abs(t1[0] - t0[0]) <= 1e-10 * roll_scale


def test_rigid_mmet_carries_seven_gravity_connectors_instead_of_34():
    """The point of the reduction: three quarters of rigid_mmet's integration cost were its 34 connectors."""
    mbs = build("rigid_mmet", Parameters()).mbs
    kinds = [mbs.GetObject(i)["objectType"] for i in range(mbs.systemData.NumberOfObjects())]
    assert kinds.count("ConnectorGravity") == 7
