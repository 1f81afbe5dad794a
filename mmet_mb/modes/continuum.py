"""Transverse modes of a continuous, inextensible tether spinning at Ω, pinned at the hub, with a tip mass.

The string runs from r0 (the rim) to r1 = r0 + L with line density ρA and carries the centrifugal
tension T(x) = Ω² (M r1 + ρA (r1² − x²)/2). Small transverse motions (zero gravity, no bending):

    out of plane:  ρA w_tt = (T w_x)_x                      M w_tt(r1) = −T(r1) w_x(r1)
    in plane:      ρA v_tt = (T v_x)_x + ρA Ω² v            M v_tt(r1) = −T(r1) v_x(r1) + M Ω² v(r1)

with w(r0) = v(r0) = 0 (a fixed hub). The in-plane Coriolis force is axial and, the string being
inextensible, changes the tension only at second order. Without a tip mass and with r0 = 0 these are
Legendre's equation: ω²/Ω² = j(2j − 1) out of plane, j(2j − 1) − 1 in plane (j = 1, 2, …).
The frequencies come from shooting from the tip to the hub and bracketing the roots of w(r0).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def _hub_deflection(omega2: float, spin: float, rho_A: float, M: float, r0: float, r1: float, plane: str) -> float:
    """w(r0) of the solution with w(r1) = 1 that satisfies the tip condition."""
    load = omega2 + (spin**2 if plane == "in_plane" else 0.0)     # the in-plane centrifugal term adds Ω²

    def rhs(x, y):                 # y = (w, T w_x)
        return [y[1] / (spin**2 * (M * r1 + 0.5 * rho_A * (r1**2 - x**2))), -rho_A * load * y[0]]
    if M > 0.0:                    # T w_x = M (ω² [+ Ω²]) w at the tip
        start, y0 = r1, [1.0, M * load]
    else:                          # free end, T(r1) = 0: the regular series w = 1 − (r1 − x) load/(Ω² r1)
        delta = 1e-7 * (r1 - r0)
        start, y0 = r1 - delta, [1.0 - delta * load / (spin**2 * r1), rho_A * load * delta]
    sol = solve_ivp(rhs, (start, r0), y0, rtol=1e-10, atol=1e-12, method="DOP853")
    return float(sol.y[0, -1])


def string_frequencies(spin_rad_s: float, rho_A_kg_m: float, tip_mass_kg: float, length_m: float,
                       hub_radius_m: float = 0.0, plane: str = "out_of_plane", count: int = 3,
                       max_ratio: float = 12.0) -> np.ndarray:
    """The lowest ``count`` transverse frequencies (rad/s) of the spinning string (see the module docstring)."""
    if plane not in ("in_plane", "out_of_plane"):
        raise ValueError("plane must be 'in_plane' or 'out_of_plane'")
    r0, r1 = hub_radius_m, hub_radius_m + length_m
    W = spin_rad_s
    grid = np.linspace(1e-3, max_ratio, int(20 * max_ratio)) * W
    roots = []

    def f(w):
        return _hub_deflection(w * w, W, rho_A_kg_m, tip_mass_kg, r0, r1, plane)
    values = [f(w) for w in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if fa * fb < 0:
            roots.append(brentq(f, a, b, xtol=1e-14 * W, rtol=1e-12))
            if len(roots) == count:
                break
    return np.array(roots)
