"""Linearised dynamics of the spinning tether about its relative equilibrium, in the frame rotating with it.

The frame spins at Ω about z (the orbit normal); the tether lies straight along x, sub-span 1 along +x,
sub-span 2 along −x, each segment carrying the static spin tension. Small motions obey

    M q̈ + G q̇ + K q = 0,

with G the Coriolis (and the rotor's gyroscopic) terms and K = elastic + geometric (tension) +
centrifugal (−mΩ² in the spin plane) + optionally the orbit-averaged gravity gradient
(−m μ/R³ (½, ½, −1): the tidal term averaged over the tether's angle to the local vertical).

Coordinates: per body (rotor, m_1 … m_N, payload 1, m_{N+1} … m_{2N}, payload 2) the translation
(x, y, z) and the twist about the tether axis; the rotor also tilts about y and turns about z.
Approximations (why they do not matter for the modes below 1 rad/s): the bodies' attitudes follow
their arriving segments (the builder's alignment springs are numerical modes at 1 rad/s); the gyroscopic
coupling of a point's twist with its tilt (J_x Ω, J_x ≤ 500 kg m² against m ℓ² ≈ 1e10 kg m²) is left out;
the tidal torque on the rotor is left out; there is no damping (ζ = 0.02 shifts a frequency by ζ²/2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .layout import ChainLayout

DOF_KINDS = ("axial", "in_plane", "out_of_plane", "torsion", "rotor")


@dataclass(frozen=True)
class Equilibrium:
    """Body centres along x (signed, rotor at 0) and the segment tensions, per sub-span (outward order)."""

    positions_m: np.ndarray    # (N+1,) centres of m_1 … payload, sub-span 1 (sub-span 2 is the mirror image)
    tension_N: np.ndarray      # (N+1,) segment tensions
    kappa_rad2_s2: float       # the along-tether acceleration per metre, Ω² + Γ_xx


@dataclass(frozen=True)
class LinearSystem:
    """M q̈_r + G q̇_r + K q_r = 0 in the reduced coordinates q_r; the body coordinates are q = basis·q_r."""

    mass: np.ndarray
    gyroscopic: np.ndarray
    stiffness: np.ndarray
    basis: np.ndarray          # (n, n − 3): the centre of mass stays at the frame's origin
    coordinate_mass: np.ndarray  # (n,) mass or inertia of each body coordinate
    kinds: np.ndarray          # (n,) one of DOF_KINDS per body coordinate
    subspan: np.ndarray        # (n,) 0 rotor, 1 or 2
    equilibrium: Equilibrium


def equilibrium(layout: ChainLayout, spin_rad_s: float, along_tidal_rad2_s2: float = 0.0) -> Equilibrium:
    """Static stretch under κ x along the tether, κ = Ω² + Γ_xx (fixed point, as the builder's pre-stretch;
    Γ_xx = μ/R³ (3cos²ψ − 1) at the tether's angle ψ to the local vertical)."""
    kappa = spin_rad_s**2 + along_tidal_rad2_s2
    ell, ext, k = layout.segment_length_m, layout.extension_m, layout.axial_stiffness_N_m
    stretch = np.zeros(len(ell))
    for _ in range(100):
        centres = layout.rim_radius_m + np.cumsum(ell + stretch + ext)
        tension = np.cumsum((layout.masses_kg * kappa * centres)[::-1])[::-1]
        new = tension / k
        done = np.max(np.abs(new - stretch)) < 1e-10 * (1.0 + np.max(np.abs(new)))
        stretch = new
        if done:
            break
    centres = layout.rim_radius_m + np.cumsum(ell + stretch + ext)
    return Equilibrium(centres, np.maximum(k * stretch, 0.0), kappa)


class _Indexer:
    """Coordinate numbers: rotor (x, y, z, twist, tilt_y, turn_z), then 4 per chain body."""

    def __init__(self, n_bodies_per_subspan: int):
        self.nb = n_bodies_per_subspan
        self.n = 6 + 8 * n_bodies_per_subspan

    def body(self, subspan: int, i: int) -> int:
        """First coordinate (x) of chain body i (0-based) of a sub-span; twist at +3."""
        return 6 + 4 * ((subspan - 1) * self.nb + i)


def mean_tidal_tensor(layout: ChainLayout) -> np.ndarray:
    """The gravity gradient averaged over the orbit and the tether's angle to the local vertical, 1/s²."""
    return layout.mean_tidal_rad2_s2 * np.diag([0.5, 0.5, -1.0])


def linear_system(layout: ChainLayout, spin_rad_s: float, *, gravity_gradient: bool = True,
                  tidal_tensor: np.ndarray | None = None) -> LinearSystem:
    """M, G, K about the spinning relative equilibrium at inertial spin rate Ω = ``spin_rad_s``.

    ``tidal_tensor`` Γ (3×3, 1/s², rotating frame): the gravity-gradient acceleration Γ·r at r; default the
    average (:func:`mean_tidal_tensor`), zero without ``gravity_gradient``. The tension is the static one
    under Ω² + Γ_xx along the tether (quasi-static: the axial modes are ≥ 20 times faster than 2ψ̇).
    """
    if tidal_tensor is None:
        tidal_tensor = mean_tidal_tensor(layout) if gravity_gradient else np.zeros((3, 3))
    Gamma = np.asarray(tidal_tensor, float)
    eq = equilibrium(layout, spin_rad_s, Gamma[0, 0])
    W = spin_rad_s
    nb = len(layout.masses_kg)
    ix = _Indexer(nb)
    n = ix.n
    M, G, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    kinds = np.empty(n, dtype=object)
    subspan = np.zeros(n, int)            # 0: the rotor
    kinds[:6] = ("axial", "in_plane", "out_of_plane", "torsion", "rotor", "rotor")
    J1, J2, J3 = layout.rotor_inertia_kgm2

    def translation(first: int, m: float) -> None:
        M[first:first + 3, first:first + 3] += m * np.eye(3)
        G[first, first + 1] -= 2 * m * W                      # m·2Ω×q̇ = 2mΩ(−ẏ, ẋ, 0)
        G[first + 1, first] += 2 * m * W
        K[first:first + 3, first:first + 3] -= m * (np.diag([W**2, W**2, 0.0]) + Gamma)

    # rotor: translation, and Euler's equations linearised in the frame that spins with it
    translation(0, layout.rotor_mass_kg)
    tx, ty, tz = 3, 4, 5
    M[tx, tx], M[ty, ty], M[tz, tz] = J1, J2, J3
    h = (J1 + J2 - J3) * W
    G[tx, ty] -= h
    G[ty, tx] += h
    K[tx, tx] -= (J2 - J3) * W**2
    K[ty, ty] += (J3 - J1) * W**2
    for k, sign in ((1, 1.0), (2, -1.0)):
        for i in range(nb):
            c = ix.body(k, i)
            translation(c, layout.masses_kg[i])
            M[c + 3, c + 3] = layout.twist_inertia_kgm2[i]
            kinds[c:c + 4] = ("axial", "in_plane", "out_of_plane", "torsion")
            subspan[c:c + 4] = k

        # the attach points as linear maps of q: the rim moves with the rotor's rotation
        def point(i: int) -> np.ndarray:
            C = np.zeros((3, n))
            if i < 0:
                C[:, 0:3] = np.eye(3)
                r = sign * layout.rim_radius_m       # θ × (r e_x) = r (0, θ_z, −θ_y)
                C[1, tz], C[2, ty] = r, -r
            else:
                c = ix.body(k, i)
                C[:, c:c + 3] = np.eye(3)
            return C

        centres = np.concatenate([[layout.rim_radius_m], eq.positions_m])
        transverse = []
        for i in range(nb):
            D = point(i) - point(i - 1)
            length = centres[i + 1] - centres[i]
            T = eq.tension_N[i]
            H = np.diag([layout.axial_stiffness_N_m[i], T / length, T / length])
            K += D.T @ H @ D
            transverse.append(D[1:] / length)                  # the segment direction's (y, z) change
            tw = np.zeros(n)
            tw[ix.body(k, i) + 3] = 1.0
            tw[tx if i == 0 else ix.body(k, i - 1) + 3] -= 1.0
            K += layout.twist_stiffness_Nm_rad[i] * np.outer(tw, tw)
        # the tension at the rim: ½ T r_M (θ_y² + θ_z²) from the rim's second-order displacement
        K[ty, ty] += eq.tension_N[0] * layout.rim_radius_m
        K[tz, tz] += eq.tension_N[0] * layout.rim_radius_m
        for i in range(1, nb):
            B = transverse[i] - transverse[i - 1]
            K += layout.bending_stiffness_Nm_rad[i] * B.T @ B
        # root clamp: (y, z) of the first body relative to the rotor, in the rotor frame
        x1 = sign * eq.positions_m[0]
        C = point(0)
        C[:, 0:3] -= np.eye(3)
        C[1, tz] -= x1
        C[2, ty] += x1
        K += layout.clamp_stiffness_N_m * (C[1:].T @ C[1:])
    K = 0.5 * (K + K.T)
    basis = _fixed_centre_of_mass(np.diag(M), kinds, n)
    return LinearSystem(basis.T @ M @ basis, basis.T @ G @ basis, basis.T @ K @ basis, basis, np.diag(M).copy(),
                        kinds, subspan, eq)


def _fixed_centre_of_mass(masses: np.ndarray, kinds: np.ndarray, n: int) -> np.ndarray:
    """Coordinates without the rotor's translation, which follows from a fixed centre of mass: the
    frame's origin is the orbiting centre of mass, whose motion is the orbit, not a tether mode."""
    keep = np.arange(3, n)
    basis = np.zeros((n, n - 3))
    basis[keep, np.arange(n - 3)] = 1.0
    for axis, kind in enumerate(("axial", "in_plane", "out_of_plane")):
        cols = np.flatnonzero(kinds[keep] == kind)
        basis[axis, cols] = -masses[keep][cols] / masses[axis]
    return basis
