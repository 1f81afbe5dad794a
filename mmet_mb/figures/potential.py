"""Thesis Figs. 3.47/3.48 analogues: the full and the discrete (mass-point) sub-span potential compared."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure   # Agg canvas; no pyplot global state

from ..tether_potential import (default_configuration, discrete_tube_potential, full_tube_potential,
                                monopole_tube_potential, potential_error_study, subspan_line)


def plot_potential_comparison(out_dir, n_points=5, n_psi=721) -> list[Path]:
    """Thesis Figs. 3.47/3.48 analogues for one default sub-span at perigee; returns the two PNG paths.

    ``tether_potential_vs_psi.png``: full and discrete (N = ``n_points``) potential vs ψ ∈ [0, 2π], and
    below it their parts beyond the monopole −μm/|r_centre| (where the difference is visible).
    ``tether_potential_error.png``: U_discrete − U_full vs ψ (absolute and relative), and |error| vs N on
    log-log axes with the fitted order, for the radial-outward, radial-inward and 45° configurations.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    c = default_configuration()
    psi = np.linspace(0.0, 2.0 * math.pi, n_psi)
    start, u_hat = subspan_line(psi, c["hub_radius"], c["rim_radius"])
    args = (c["mu"], c["line_density"], start, u_hat, c["span_length"])
    u_full = full_tube_potential(*args)
    u_discrete = discrete_tube_potential(*args, n_points)
    u_monopole = monopole_tube_potential(*args)
    psi_deg = np.degrees(psi)

    fig = Figure(figsize=(8, 7), layout="constrained")
    ax_u, ax_q = fig.subplots(2, 1, sharex=True)
    ax_u.plot(psi_deg, u_full, "k-", lw=2.5, label="full tube (exact, closed form)")
    ax_u.plot(psi_deg, u_discrete, "C1--", lw=1.5, label=f"discrete, N = {n_points} mass points")
    ax_u.set_ylabel("potential energy U, J")
    ax_u.set_title("Sub-span potential energy at perigee (cf. thesis Fig. 3.47)")
    ax_u.legend()
    ax_q.plot(psi_deg, u_full - u_monopole, "k-", lw=2.5, label="full − monopole")
    ax_q.plot(psi_deg, u_discrete - u_monopole, "C1--", lw=1.5, label=f"discrete (N = {n_points}) − monopole")
    ax_q.axhline(0.0, color="0.6", lw=0.8)
    ax_q.set_ylabel("U − (−μm/|r_centre|), J")
    ax_q.set_xlabel("in-plane spin angle ψ, deg")
    ax_q.set_xticks(np.arange(0, 361, 45))
    ax_q.legend()
    path_psi = out_dir / "tether_potential_vs_psi.png"
    fig.savefig(path_psi, dpi=120)

    study = potential_error_study()
    fig = Figure(figsize=(8, 10), layout="constrained")
    ax_e, ax_r, ax_n = fig.subplots(3, 1)
    error = u_discrete - u_full
    ax_e.plot(psi_deg, error, "C0-", label=f"U_discrete − U_full, N = {n_points}")
    ax_e.axhline(0.0, color="0.6", lw=0.8)
    ax_e.set_ylabel("error, J")
    ax_e.set_title("Potential error of the discrete tether (cf. thesis Fig. 3.48)")
    ax_e.legend(loc="upper right")
    ax_r.plot(psi_deg, error / np.abs(u_full), "C0-", label=f"(U_discrete − U_full) / |U_full|, N = {n_points}")
    ax_r.axhline(0.0, color="0.6", lw=0.8)
    ax_r.set_ylabel("relative error")
    ax_r.legend(loc="upper right")
    for ax in (ax_e, ax_r):
        ax.set_xticks(np.arange(0, 361, 45))
        ax.set_xlabel("in-plane spin angle ψ, deg")
    for k, name in enumerate(study.configurations):
        n = study.n_points
        ax_n.loglog(n, np.abs(study.relative_error[k]), "os^"[k % 3], color=f"C{k}", mfc="none", ms=9 - 2 * (k % 3),
                    label=f"{name} (ψ = {np.degrees(study.spin_angles[k]):.0f}°): order {study.order[k]:.3f}")
        fit = n >= 4
        coeff = np.polyfit(np.log(n[fit] + 1.0), np.log(np.abs(study.relative_error[k][fit])), 1)
        ax_n.loglog(n, np.exp(np.polyval(coeff, np.log(n + 1.0))), "-", color=f"C{k}", lw=0.8)
    ax_n.set_xlabel("interior mass points per sub-span N (fit ∝ (N+1)^−order over N ≥ 4)")
    ax_n.set_ylabel("|U_discrete − U_full| / |U_full|")
    ax_n.grid(True, which="both", alpha=0.3)
    ax_n.legend()
    path_error = out_dir / "tether_potential_error.png"
    fig.savefig(path_error, dpi=120)
    return [path_psi, path_error]
