"""Growth rate of small motions about the spinning tether with the orbit's true, time-varying gravity gradient.

The mode map averages the gravity gradient. Along the real orbit it is Γ(t) = μ/R³ (3 e eᵀ − I), with e
the local vertical seen from the tether, e = (cos ψ, −sin ψ, 0), ψ = Ω t − θ(t), and R(t), θ(t) from
Kepler's equation: it modulates the stiffness at 2ψ̇ and, through the eccentric orbit, at 2ψ̇ ± k n and
k n, and the tension (quasi-statically, κ = Ω² + Γ_xx) with it. The linear system

    M q̈ + G q̇ + K(Γ(t)) q = 0,   K affine in Γ,

is integrated in the modal coordinates of the averaged system (the slow modes below a cut-off
frequency; the faster axial modes only follow quasi-statically) over a number of orbits at a fixed
spin Ω = ψ̇ + n, and the growth rate is the slope of log|z| over the second half. A positive rate is a
parametric instability: the resonance tongues on the ψ̇ axis.
"""

from __future__ import annotations

import numpy as np

from ..orbit import eccentric_from_mean, true_from_eccentric
from .campbell import frame_rate
from .layout import ChainLayout
from .linear import linear_system, mean_tidal_tensor

COMPONENTS = ((0, 0), (1, 1), (0, 1), (2, 2))     # Γ_xx, Γ_yy, Γ_xy (= Γ_yx), Γ_zz


def _unit(component) -> np.ndarray:
    i, j = component
    E = np.zeros((3, 3))
    E[i, j] = E[j, i] = 1.0
    return E


def orbit_tide(layout: ChainLayout, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(μ/R³, θ) at the times t from perigee, for the Kepler orbit of the layout."""
    n, e = layout.mean_motion_rad_s, layout.eccentricity
    E = eccentric_from_mean(n * np.asarray(t_s, float), e)
    a = (layout.mu_m3_s2 / n**2) ** (1.0 / 3.0)
    R = a * (1.0 - e * np.cos(E))
    theta = np.unwrap(true_from_eccentric(E, e))
    return layout.mu_m3_s2 / R**3, theta


def tidal_components(layout: ChainLayout, spin_rad_s: float, t_s: np.ndarray) -> np.ndarray:
    """Γ_xx, Γ_yy, Γ_xy, Γ_zz in the frame spinning at Ω, at the times t (4, n), 1/s²."""
    gamma, theta = orbit_tide(layout, t_s)
    psi = spin_rad_s * np.asarray(t_s, float) - theta
    c, s = np.cos(psi), np.sin(psi)
    return np.array([gamma * (3 * c * c - 1), gamma * (3 * s * s - 1), -3 * gamma * c * s, -gamma])


class TidalModel:
    """The slow modes of the averaged system and the parametric matrices of each Γ component in them."""

    def __init__(self, layout: ChainLayout, spin_rad_s: float, cutoff_rad_s: float):
        self.layout, self.spin = layout, spin_rad_s
        Gamma_mean = mean_tidal_tensor(layout)
        base = linear_system(layout, spin_rad_s, tidal_tensor=Gamma_mean)
        nq = len(base.mass)
        Minv = np.linalg.inv(base.mass)
        A = np.block([[np.zeros((nq, nq)), np.eye(nq)], [-Minv @ base.stiffness, -Minv @ base.gyroscopic]])
        lam, V = np.linalg.eig(A)
        W = np.linalg.inv(V)
        floor = 1e-3 * layout.mean_motion_rad_s    # rigid motions (free spin, overall twist) are left out
        keep = np.flatnonzero((np.abs(lam.imag) < cutoff_rad_s) & (np.abs(lam) > floor))
        self.eigenvalues = lam[keep]
        self.mean = np.array([Gamma_mean[i, j] for i, j in COMPONENTS])
        scale = layout.mean_tidal_rad2_s2
        self.parametric = []
        for comp in COMPONENTS:        # ∂K/∂Γ_c by a finite difference of size μ/R³ (K is affine to 1e-6)
            K1 = linear_system(layout, spin_rad_s, tidal_tensor=Gamma_mean + scale * _unit(comp)).stiffness
            dK = (K1 - base.stiffness) / scale
            B = np.zeros_like(A)
            B[nq:, :nq] = -Minv @ dK
            self.parametric.append(W[keep] @ B @ V[:, keep])

    def matrices(self, t_s: np.ndarray) -> np.ndarray:
        """The reduced state matrix Λ + Σ_c (Γ_c(t) − Γ̄_c) P_c at the times t, (n, m, m)."""
        d = tidal_components(self.layout, self.spin, t_s) - self.mean[:, None]
        return np.diag(self.eigenvalues)[None] + np.einsum("ct,cij->tij", d, np.array(self.parametric))


def growth_rate(layout: ChainLayout, spin_ratio: float, orbits: float = 12.0, cutoff_rad_s: float = 0.05,
                seed: int = 0, block_orbits: float = 0.5) -> float:
    """Largest growth rate (1/s) of the slow modes at ψ̇ = spin_ratio·n, from a random start.

    Classical RK4 with a step of 0.3/ω_max (and at most 1/20 of the 2ψ̇ period), the matrices evaluated
    in blocks of ``block_orbits``; the rate is the slope of log|z| over the second half of the run.
    """
    spin = frame_rate(layout, spin_ratio)
    model = TidalModel(layout, spin, cutoff_rad_s)
    rng = np.random.default_rng(seed)
    m = len(model.eigenvalues)
    z = (rng.normal(size=m) + 1j * rng.normal(size=m)).astype(complex)
    period = 2 * np.pi / layout.mean_motion_rad_s
    w_max = max(np.abs(model.eigenvalues).max(), 2 * spin)
    h = min(0.3 / w_max, np.pi / spin / 20)
    steps_per_block = max(1, int(round(block_orbits * period / h)))
    h = block_orbits * period / steps_per_block
    blocks = int(round(orbits / block_orbits))
    times, log_norm, offset = [], [], 0.0
    for b in range(blocks):
        t0 = b * block_orbits * period
        A = model.matrices(t0 + 0.5 * h * np.arange(2 * steps_per_block + 1))
        for k in range(steps_per_block):
            a0, a1, a2 = A[2 * k], A[2 * k + 1], A[2 * k + 2]
            k1 = a0 @ z
            k2 = a1 @ (z + 0.5 * h * k1)
            k3 = a1 @ (z + 0.5 * h * k2)
            k4 = a2 @ (z + h * k3)
            z = z + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        size = np.linalg.norm(z)
        offset += np.log(size)
        z = z / size
        times.append(t0 + block_orbits * period)
        log_norm.append(offset)
    half = len(times) // 2
    return float(np.polyfit(times[half:], log_norm[half:], 1)[0])


def growth_map(layout: ChainLayout, spin_ratios, **kwargs) -> np.ndarray:
    """growth_rate at each spin ratio (1/s)."""
    return np.array([growth_rate(layout, float(r), **kwargs) for r in spin_ratios])
