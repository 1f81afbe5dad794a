"""Central point-mass gravity −μ m r/|r|^3 on every mass, with Exudyn's native connector.

Rigid bodies get the gravity-gradient torque by *gravity points*: body-fixed point masses that reproduce
the body's mass, centre of mass and inertia tensor exactly, each pulled by its own
``ObjectConnectorGravity``. The resulting force and torque are exact to quadrupole (second) order, which is
all the gravity-gradient torque depends on; point masses that really are points (dumbbell payloads,
tether mass points) are their own gravity point and are exact to all orders.
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import ObjectConnectorGravity, VObjectConnectorGravity


def cylinder_inertia(mass_kg: float, radius_m: float, length_m: float, axis) -> np.ndarray:
    """Inertia tensor (kg m^2) of a solid cylinder about its centre; symmetry axis along local ``axis``
    (0, 1, 2) or along the direction ``axis`` (a 3-vector).

    J = J_t (I − a aᵀ) + J_a a aᵀ with J_a = ½ m r², J_t = m (3r² + h²)/12: exactly diagonal for a
    coordinate axis.
    """
    if isinstance(axis, (int, np.integer)):
        a = np.zeros(3)
        a[axis] = 1.0
    else:
        a = np.asarray(axis, float)
        a = a / np.linalg.norm(a)
    axial = 0.5 * mass_kg * radius_m**2
    transverse = mass_kg * (3.0 * radius_m**2 + length_m**2) / 12.0
    along = np.outer(a, a)
    return transverse * (np.eye(3) - along) + axial * along


def point_mass_inertia(mass_kg: float, position) -> np.ndarray:
    """Inertia (kg m^2) of a point mass at ``position`` about the origin: m(|p|^2 I − p pᵀ)."""
    p = np.asarray(position, float)
    return mass_kg * ((p @ p) * np.eye(3) - np.outer(p, p))


def gravity_points(mass_kg: float, inertia: np.ndarray, min_arm_m: float = 0.0):
    """Point masses at ±d_k e_k (principal axes) plus a centre mass with the same mass, CoM and inertia.

    Returns (positions (n, 3) in the body frame about the CoM, masses (n,)). With principal moments
    J_k, the second moments are S_k = (J_1 + J_2 + J_3)/2 − J_k; a pair of points of mass S_k/(2 d_k^2)
    at ±d_k reproduces S_k. The arms d_k are chosen so the six outer points take at most half the mass,
    which keeps the centre mass positive.
    """
    J = np.asarray(inertia, float)
    moments, axes = np.linalg.eigh(0.5 * (J + J.T))
    second = 0.5 * moments.sum() - moments
    second = np.where(second > 1e-12 * max(moments.max(), 1e-300), second, 0.0)
    positions, masses = [], []
    if second.sum() > 0.0:
        # Equal share of half the mass per axis that has a second moment.
        n_axes = int(np.count_nonzero(second))
        for k in range(3):
            if second[k] == 0.0:
                continue
            pair_mass = 0.5 * mass_kg / n_axes
            arm = max(np.sqrt(second[k] / pair_mass), min_arm_m)
            pair_mass = second[k] / arm**2
            for sign in (1.0, -1.0):
                positions.append(sign * arm * axes[:, k])
                masses.append(0.5 * pair_mass)
    centre = mass_kg - sum(masses)
    positions.append(np.zeros(3))
    masses.append(centre)
    return np.array(positions), np.array(masses)


def torque_gravity_points(mass_kg: float, inertia: np.ndarray):
    """Four points, two symmetric pairs, with the body's mass, centre of mass and gravity-gradient torque.

    The torque 3μ/R³ r̂ × J r̂ depends only on the traceless part of the second moments S (J = tr S·I − S),
    so S is shifted by its smallest principal value and the two larger ones are carried by pairs of
    mass m/4 at ±sqrt(2 S'_k/m) along their principal axes. The set is symmetric like the body (no odd
    moments, so a body in the orbital plane stays there); torque exact to quadrupole order with 4
    connectors instead of :func:`gravity_points`' 7. The shift changes the force only at relative order
    (d/R)² (≈ 1e-13 for d = 1 m at R = 7e6 m) and the potential by μ·S_min/R³, a constant to that order.
    Returns (positions (4, 3) in the body frame about the CoM, masses (4,)).
    """
    J = np.asarray(inertia, float)
    moments, axes = np.linalg.eigh(0.5 * (J + J.T))    # ascending J: descending second moments
    second = 0.5 * moments.sum() - moments
    shifted = np.clip(second[:2] - second[2], 0.0, None)
    positions = []
    for k in range(2):
        arm = np.sqrt(2.0 * shifted[k] / mass_kg)
        positions += [arm * axes[:, k], -arm * axes[:, k]]
    return np.array(positions), np.full(4, 0.25 * mass_kg)


def add_gravity_connector(mbs, earth_marker: int, marker: int, mass_kg: float, mu: float) -> int:
    """One native gravity connector between the Earth's centre and ``marker`` (force μ·m/r^2)."""
    return mbs.AddObject(ObjectConnectorGravity(
        markerNumbers=[earth_marker, marker], gravitationalConstant=mu, mass0=1.0, mass1=mass_kg,
        visualization=VObjectConnectorGravity(show=False)))


def gravity_potential(mu: float, masses, positions) -> np.ndarray:
    """−μ Σ m_k/|r_k| for positions (..., n, 3), J."""
    r = np.linalg.norm(np.asarray(positions), axis=-1)
    return -mu * np.sum(np.asarray(masses) / r, axis=-1)


__all__ = ["cylinder_inertia", "point_mass_inertia", "gravity_points", "torque_gravity_points",
           "add_gravity_connector",
           "gravity_potential"]
