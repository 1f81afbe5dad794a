"""Fewer gravity points for a rigid body whose mass lies along one axis (the rigid models' tether body).

The rigid models' single body carries one gravity point per mass point (payloads, hub, tube points) plus
seven per cylinder: 34 native gravity connectors for ``rigid_mmet``, three quarters of its integration cost.
This module replaces that set by a smaller one that gives the same gravity force and torque to round-off:

* **Along the axis** (body x): the masses projected on the axis form a discrete measure. Its n-point
  Gauss quadrature (nodes ξ_j, weights w_j) reproduces the moments Σ m x^k for k = 0 … 2n − 1. The
  potential of any smooth field along the axis, e.g. −μ/|r + x·e|, is a power series in x/r, so the
  quadrature's potential, force and torque differ from the full set's only by the terms of order
  ≥ 2n: relative to the gravity-gradient torque at most ≈ 2n·(x_max/r)^(2n−2). n is the smallest with
  that bound below :data:`ROUND_OFF` at the Earth's surface (r ≥ earth radius: a run stops below it),
  so no parameter set can make the reduction visible; n = 5 for the default 50 km tether.
* **Off the axis** (the cylinders' transverse second moments, Σ m (y, z)(y, z)ᵀ, kg m²): the
  gravity-gradient torque depends only on the traceless part of the second moments, so the smaller
  principal value of that 2×2 tensor is taken off all three axes (off the axial one by shrinking the
  axis measure by sqrt(1 − shift/S_xx)) and one pair of points in the y–z plane through the centre of
  mass carries the rest. The shift changes the force at relative order shift/(M r²) ≈ 1e-14 and the
  axial fourth moment by 2·shift/S_xx ≈ 1e-9 (of a term ≈ 8e-5 of the torque). Moving the cylinders'
  transverse moments from their own centres (up to ±x_max) to the centre of mass changes their share
  of the torque by ≈ (x_max/r)² ≈ 8e-5; their share is itself ≈ I_cylinders/I_body ≈ 1e-10 of the
  torque for the default geometry, so the change is ≈ 3e-14 of the torque at the Earth's surface
  (tests/test_axial_gravity.py measures 4e-14). The roll torque about the axis is exact: an axisymmetric payload cylinder has none
  wherever it sits, and the motor cylinder sits at the centre of mass.

The reduced set keeps the body's mass, centre of mass and the traceless part of its inertia (what the
original set was built for) and is used for the forces and for E_grav alike, so the energy audit closes.
rigid_mmet: 34 points → 7 (5 on the axis, one pair off it).
"""

from __future__ import annotations

import math

import numpy as np

# Target for the neglected terms' share of the gravity-gradient torque: below double round-off.
ROUND_OFF = 1e-15
# Share of the centre-of-mass point's mass that the off-axis points take (any share in (0, 1) is
# exact; a small one keeps the centre point's weight, and so the quadrature, well away from zero).
OFF_AXIS_MASS_SHARE = 0.1


def gauss_nodes(x: np.ndarray, m: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n-point Gauss quadrature of the discrete measure Σ m_i δ(x − x_i), m_i > 0 (Golub–Welsch).

    Lanczos on diag(x) from the start vector sqrt(m/M) (with full reorthogonalisation) gives the Jacobi
    matrix; its eigenvalues are the nodes and the squared first components of its eigenvectors times M
    the weights. Exact for Σ m x^k, k = 0 … 2n − 1.
    """
    scale = float(np.max(np.abs(x))) or 1.0
    xs = np.asarray(x, float) / scale
    total = float(np.sum(m))
    q = np.sqrt(np.asarray(m, float) / total)
    basis, alpha, beta = [q], [], []
    for k in range(n):
        v = xs * basis[k]
        alpha.append(float(basis[k] @ v))
        for b in basis:                              # full reorthogonalisation (k ≤ 10 here)
            v = v - (b @ v) * b
        if k < n - 1:
            beta.append(float(np.linalg.norm(v)))
            basis.append(v / beta[-1])
    jacobi = np.diag(alpha) + np.diag(beta, 1) + np.diag(beta, -1)
    nodes, vectors = np.linalg.eigh(jacobi)
    return nodes * scale, total * vectors[0] ** 2


def nodes_needed(x_max_m: float, r_min_m: float, distinct: int) -> int:
    """Smallest n with 2n·(x_max/r_min)^(2n−2) ≤ ROUND_OFF, at most the number of distinct axis points."""
    ratio = x_max_m / r_min_m
    n = 1
    while n < distinct and 2 * n * ratio ** (2 * n - 2) > ROUND_OFF:
        n += 1
    return n


def reduce_axial_set(positions, masses, r_min_m: float, axis_tol_m: float = 1e-9):
    """The reduced gravity set (positions (k, 3) about the CoM in the body frame, masses (k,)), or the
    input unchanged when it is not of the axial kind (off-axis points with first or axial-cross moments,
    no mass at the centre to lend the off-axis points, or nothing to gain)."""
    positions, masses = np.asarray(positions, float), np.asarray(masses, float)
    keep = masses > 0.0
    positions, masses = positions[keep], masses[keep]
    transverse = positions[:, 1:]
    off = np.linalg.norm(transverse, axis=1) > axis_tol_m
    x = positions[:, 0]
    # The axis measure: every mass at its x (off-axis ones projected), equal x merged.
    xs, inverse = np.unique(np.round(x / axis_tol_m) * axis_tol_m, return_inverse=True)
    weights = np.bincount(inverse, weights=masses)
    moment_scale = float(masses @ (x * x)) + 1e-300
    out_positions, out_masses = [], []
    if off.any():
        m_off, t_off, x_off = masses[off], transverse[off], x[off]
        first = m_off @ t_off
        cross = (m_off * x_off) @ t_off
        if np.abs(first).max() > 1e-12 * math.sqrt(moment_scale * masses.sum()) or \
                np.abs(cross).max() > 1e-12 * moment_scale:
            return positions, masses
        centre = np.flatnonzero(np.abs(xs) <= axis_tol_m)
        if centre.size == 0:
            return positions, masses
        lent = OFF_AXIS_MASS_SHARE * weights[centre[0]]
        weights[centre[0]] -= lent
        tensor = np.einsum("k,ki,kj->ij", m_off, t_off, t_off)
        values, vectors = np.linalg.eigh(tensor)
        # The torque depends only on the traceless part of the second moments: take the smaller
        # transverse one off all three (the axial one by shrinking the axis measure, below), so one
        # pair at ±a along the larger direction carries the rest, mass lent/2 each: lent·a² = λ₁ − λ₀.
        # A pair, not a triangle: a set symmetric about the axis has no third moment, which would
        # torque the body about the axis (roll) at (a/r) of the quadrupole's torque.
        shift = float(values[0])
        if values[1] - shift > 0.0:
            arm = math.sqrt((values[1] - shift) / lent)
            for sign in (1.0, -1.0):
                out_positions.append(np.concatenate([[0.0], sign * arm * vectors[:, 1]]))
                out_masses.append(0.5 * lent)
        axial = float(weights @ (xs * xs))
        xs = xs * math.sqrt(1.0 - shift / axial)
    n = nodes_needed(float(np.max(np.abs(xs))), r_min_m, len(xs))
    if n >= len(xs):
        nodes, node_weights = xs, weights
    else:
        nodes, node_weights = gauss_nodes(xs, weights, n)
        # A node at the CoM to round-off (a symmetric measure's middle node, ≈ 3e-12 m) is put exactly there:
        # common.py then reads it through a node marker, without the marker's rotation part.
        nodes = np.where(np.abs(nodes) <= axis_tol_m, 0.0, nodes)
    if len(nodes) + len(out_masses) >= len(masses):
        return positions, masses
    for xi, w in zip(nodes, node_weights):
        out_positions.insert(0, np.array([xi, 0.0, 0.0]))
        out_masses.insert(0, w)
    return np.array(out_positions), np.array(out_masses)
