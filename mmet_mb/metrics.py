"""Per-run metrics (one number each) for sweep summaries, computed from a run's :class:`Results`.

Every metric reads only the time series the results hold (docs/results_schema.md); a metric whose inputs a model lacks
is absent from the dict, not zero or NaN. Averages are over the samples (the grid is uniform except,
possibly, a shorter last interval).

| metric | unit | from | meaning |
|---|---|---|---|
| ``psi_dot_end`` | rad/s | ``psi_dot`` | spin rate relative to the local vertical at the last sample |
| ``spin_rate_inertial_end`` | rad/s | ``psi_dot`` + θ̇ | inertial spin rate ψ̇ + θ̇ at the last sample |
| ``stress_peak`` | Pa | ``stress_max`` | largest tether stress over the run |
| ``e_rms``, ``e_max`` | as ``e`` | ``e`` | RMS and largest magnitude of the spin tracking error (with a controller) |
| ``axial_P1_rms``, ``axial_P2_rms`` | m | ``axial_P1``, ``axial_P2`` | RMS axial oscillation about the running mean |
| ``reel_travel`` | m | ``L_cmd`` | total reel travel Σ abs(ΔL_cmd) of one sub-span |
| ``reel_rate_max`` | m/s | ``L_cmd`` | largest abs(ΔL_cmd/Δt) between samples |
| ``energy_drift`` | 1 | energy audit | max abs(A − A₀) / abs(E_kin₀) |

A is the energy audit of :mod:`mmet_mb.energy` (E_kin + E_grav + E_elastic + E_dissipated − W_motor − W_reel,
of the terms the results have; E_kin required and nonzero at t = 0).
θ̇ is the results' ``theta_dot`` (:mod:`mmet_mb.observables`).
``reel_rate_max`` sees the command only at the samples: when the control period is shorter than the
sample interval it is a lower bound on the reel's true peak rate (the rate limit bounds it from above).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .energy import energy_drift

METRICS: dict[str, tuple[str, str]] = {
    "psi_dot_end": ("rad/s", "spin rate relative to the local vertical at the end"),
    "spin_rate_inertial_end": ("rad/s", "inertial spin rate psi_dot + theta_dot at the end"),
    "stress_peak": ("Pa", "peak tether stress"),
    "e_rms": ("", "RMS spin tracking error"),
    "e_max": ("", "largest |spin tracking error|"),
    "axial_P1_rms": ("m", "RMS axial oscillation of payload 1 about its running mean"),
    "axial_P2_rms": ("m", "RMS axial oscillation of payload 2 about its running mean"),
    "reel_travel": ("m", "total reel travel sum |dL_cmd| of one sub-span"),
    "reel_rate_max": ("m/s", "largest sampled reel rate |dL_cmd/dt|"),
    "energy_drift": ("1", "energy audit: max |A - A0| / |E_kin0|"),
}


def run_metrics(results) -> dict[str, float]:
    """The metrics of one run (a :class:`~mmet_mb.results.Results` or its xarray Dataset), see the table above."""
    ds: xr.Dataset = getattr(results, "ds", results)
    if ds.sizes.get("t", 0) == 0:
        return {}
    t = ds["t"].values.astype(float)

    def series(name: str) -> np.ndarray | None:
        return ds[name].values.astype(float) if name in ds and ds[name].dims == ("t",) else None

    out: dict[str, float] = {}
    psi_dot = series("psi_dot")
    if psi_dot is not None:
        out["psi_dot_end"] = float(psi_dot[-1])
        theta_dot = series("theta_dot")
        if theta_dot is not None:
            out["spin_rate_inertial_end"] = float(psi_dot[-1] + theta_dot[-1])
    stress = series("stress_max")
    if stress is not None:
        out["stress_peak"] = float(np.max(stress))
    e = series("e")
    if e is not None:
        out["e_rms"] = float(np.sqrt(np.mean(e**2)))
        out["e_max"] = float(np.max(np.abs(e)))
    for name in ("axial_P1", "axial_P2"):
        x = series(name)
        if x is not None:
            out[f"{name}_rms"] = _oscillation_rms(x, t, ds.attrs.get("orbital_period_s"))
    L_cmd = series("L_cmd")
    if L_cmd is not None:
        dL = np.diff(L_cmd)
        out["reel_travel"] = float(np.sum(np.abs(dL)))
        out["reel_rate_max"] = float(np.max(np.abs(dL / np.diff(t)))) if len(t) > 1 else 0.0
    E_kin = series("E_kin")
    if E_kin is not None and E_kin[0] != 0.0:
        out["energy_drift"] = energy_drift(ds)
    return out


def _oscillation_rms(x: np.ndarray, t: np.ndarray, period_s: float | None) -> float:
    """RMS of x about its running mean over 1/10 orbit (the whole-run mean without a period).

    A spin-up stretches the tether secularly (tension ∝ ψ̇²): over 400 orbits the static stretch grows
    from ~20 m to ~1 km, and an RMS about the overall mean would measure that growth, not oscillation.
    Half a window at each end is left out, where the running mean is one-sided.
    """
    if period_s is None or len(t) < 3:
        return float(np.sqrt(np.mean((x - x.mean()) ** 2)))
    from scipy.ndimage import uniform_filter1d
    window = max(1, int(round(0.1 * period_s / np.median(np.diff(t)))))
    if 2 * window >= len(x):
        return float(np.sqrt(np.mean((x - x.mean()) ** 2)))
    residual = (x - uniform_filter1d(x, size=window, mode="nearest"))[window // 2: len(x) - window // 2]
    return float(np.sqrt(np.mean(residual**2)))
