"""mmet_mb.modes.stability: the growth rate of small motions under the orbit's true gravity gradient,
against an independent Floquet exponent of the same linearised system (docs/resonance.md).

The truth. At ψ̇ = 14 n and 10 n the frame spins at Ω = 15 n and 11 n, so 2Ω/n is a whole number and
the rotating-frame gravity gradient (it turns at 2Ω against the Kepler orbit, period T = 2π/n) is
T-periodic: the system M q̈ + G q̇ + K(Γ(t)) q = 0 has Floquet multipliers, and the largest growth rate
is log max|μ| / T exactly. The monodromy matrix here is computed without anything of stability.py:
- the gravity gradient from its own Kepler solution (Newton on M = E − e sin E) as the inertial tensor
  μ/R³ (3 r̂ r̂ᵀ − I) turned into the frame spinning at Ω (not ``orbit_tide`` / ``tidal_components``);
- the full system of ``linear_system`` at each instant's tensor (all 51 coordinates: no modal
  reduction, no cut-off frequency, no finite difference for ∂K/∂Γ, the tension re-solved at each Γ_xx);
- a 4th-order Magnus (exponential) integrator, which takes the axial and twist modes (up to ≈ 3200 n)
  exactly over a step, instead of stability.py's RK4 in the slow modes;
- the exponent from the monodromy's eigenvalues, not from a fitted slope of log|z|.
"""

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import newton
from threadpoolctl import threadpool_limits

from mmet_mb.modes import chain_layout, linear_system
from mmet_mb.modes.stability import growth_rate
from mmet_mb.parameters import Parameters

MAGNUS_STEPS_PER_ORBIT = 250     # 250 -> 500 steps moved the tongue's exponent by 2.2e-4 /orbit (0.05 %)


@pytest.fixture(scope="module")
def layout():
    """The default discrete_flexible tether (N = 5, e = 0.2): the case of docs/resonance.md."""
    return chain_layout(Parameters(), "discrete_flexible")


def _tidal_tensor(layout, spin_rad_s: float, t_s: float) -> np.ndarray:
    """Γ (1/s²) in the frame spinning at Ω, x along the local vertical at perigee (t = 0)."""
    n, e, mu = layout.mean_motion_rad_s, layout.eccentricity, layout.mu_m3_s2
    a_m = (mu / n**2) ** (1.0 / 3.0)
    mean = n * t_s
    E = newton(lambda E: E - e * np.sin(E) - mean, mean, fprime=lambda E: 1.0 - e * np.cos(E), tol=1e-14)
    r_m = a_m * (1.0 - e * np.cos(E))
    theta = 2.0 * np.arctan2(np.sqrt(1.0 + e) * np.sin(E / 2), np.sqrt(1.0 - e) * np.cos(E / 2))
    r_hat = np.array([np.cos(theta), np.sin(theta), 0.0])
    inertial = mu / r_m**3 * (3.0 * np.outer(r_hat, r_hat) - np.eye(3))
    c, s = np.cos(spin_rad_s * t_s), np.sin(spin_rad_s * t_s)
    to_inertial = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return to_inertial.T @ inertial @ to_inertial


def _state_matrix(layout, spin_rad_s: float, t_s: float) -> np.ndarray:
    system = linear_system(layout, spin_rad_s, tidal_tensor=_tidal_tensor(layout, spin_rad_s, t_s))
    nq = len(system.mass)
    m_inv = np.linalg.inv(system.mass)
    return np.block([[np.zeros((nq, nq)), np.eye(nq)], [-m_inv @ system.stiffness, -m_inv @ system.gyroscopic]])


def floquet_multipliers(layout, spin_ratio: float) -> np.ndarray:
    """Eigenvalues of the monodromy matrix over one orbit (spin_ratio must make 2Ω/n whole)."""
    n = layout.mean_motion_rad_s
    spin = (spin_ratio + 1.0) * n
    assert abs(2 * spin / n - round(2 * spin / n)) < 1e-9, "the coefficients are T-periodic only if 2Ω/n is whole"
    h = 2 * np.pi / n / MAGNUS_STEPS_PER_ORBIT
    gauss = (0.5 - np.sqrt(3) / 6, 0.5 + np.sqrt(3) / 6)
    # Products of 102x102 matrices: one thread is faster, and OpenBLAS's threads spin on a loaded machine
    # (measured at load 7 on 2 cores: 0.15 s per expm threaded, 1.3 ms on one thread).
    with threadpool_limits(1):
        monodromy = np.eye(2 * len(linear_system(layout, spin).mass))
        for k in range(MAGNUS_STEPS_PER_ORBIT):
            a1, a2 = (_state_matrix(layout, spin, (k + c) * h) for c in gauss)
            magnus = 0.5 * h * (a1 + a2) + np.sqrt(3) / 12 * h**2 * (a2 @ a1 - a1 @ a2)
            monodromy = expm(magnus) @ monodromy
        return np.linalg.eigvals(monodromy)


def test_growth_in_the_tongue_is_the_floquet_exponent(layout):
    """ψ̇ = 14 n lies in the tongue of the principal resonance ω_V = ψ̇ (docs/resonance.md: 13.45-15.0 n).

    Tolerances. The full system and stability.py's 18 slow modes differ by the dropped rigid and fast
    modes, second order in the modulation Γ/Ω² ≈ 1/225 (measured: 0.1 %). The fitted slope carries
    the slower Floquet components of the random start, which fade as exp(−Δλ t) with Δλ ≈ 0.4 /orbit
    against the neutral modes: after 12 orbits (the 24-orbit fit's start) that is < 1 %, so 1 %; after
    6 (the default 12 orbits) a few %, so 4 % (measured over seeds 0-2: −2.0 % to −0.2 %).
    """
    period_s = 2 * np.pi / layout.mean_motion_rad_s
    truth = np.log(np.abs(floquet_multipliers(layout, 14.0)).max())     # per orbit
    assert truth > 0.3        # unstable: the tongue (docs/resonance.md: peak 0.42 /orbit at 14.2 n)
    assert growth_rate(layout, 14.0, orbits=24.0) * period_s == pytest.approx(truth, rel=0.01)
    assert growth_rate(layout, 14.0) * period_s == pytest.approx(truth, rel=0.04)


def test_no_growth_away_from_the_tongues(layout):
    """ψ̇ = 10 n: every multiplier on the unit circle (the system is Hamiltonian, so stable means
    |μ| = 1), and stability.py's rate is zero to within its noise floor: the beats of the neutral modes
    tilt a fitted slope of log|z| over 6 orbits by a few 1e-3 /orbit (measured |rate| ≤ 0.0045 at
    10, 11, 12 and 16.5 n, seeds 0-2), so 0.02 /orbit, 1/20 of the tongue's rate above."""
    multipliers = floquet_multipliers(layout, 10.0)
    assert np.abs(multipliers).max() == pytest.approx(1.0, abs=1e-6)
    period_s = 2 * np.pi / layout.mean_motion_rad_s
    assert abs(growth_rate(layout, 10.0) * period_s) < 0.02
