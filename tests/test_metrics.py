"""Per-run metrics against hand-built Datasets whose answers are known in closed form."""

import math

import numpy as np
import pytest
import xarray as xr

from mmet_mb import Parameters, build, simulate
from mmet_mb.metrics import METRICS, run_metrics

N_ORBIT = 1.1e-3          # rad/s: a LEO-like orbital rate for the hand-built circular orbit
R_ORBIT = 7.0e6           # m


def dataset(t, **series) -> xr.Dataset:
    ds = xr.Dataset(coords={"t": ("t", np.asarray(t, float)), "xyz": ["x", "y", "z"]})
    for name, values in series.items():
        values = np.asarray(values, float)
        ds[name] = (("t",) if values.ndim == 1 else ("t", "xyz")), values
    return ds


def test_absent_inputs_give_absent_metrics():
    """Quantities a model lacks are absent, not zero (docs/results_schema.md) — and so are the metrics
    built on them."""
    t = np.linspace(0.0, 10.0, 11)
    assert run_metrics(dataset(t, R=np.full(11, R_ORBIT))) == {}
    assert run_metrics(dataset([], psi_dot=[])) == {}
    assert set(run_metrics(dataset(t, psi_dot=0 * t))) == {"psi_dot_end"}   # no θ̇ source: no inertial rate


def test_final_spin_rates():
    """ψ̇ = 0.01 + 1e-5 t: ψ̇(end) = 0.01 + 1e-5·100; the inertial rate adds θ̇(end)."""
    t = np.linspace(0.0, 100.0, 51)
    m = run_metrics(dataset(t, psi_dot=0.01 + 1e-5 * t, theta_dot=N_ORBIT + 0 * t))
    assert m["psi_dot_end"] == pytest.approx(0.011, rel=1e-15)
    assert m["spin_rate_inertial_end"] == pytest.approx(0.011 + N_ORBIT, rel=1e-13)


def test_peak_stress_and_tracking_error():
    """stress: a bump of known peak; e = A sin over whole periods → RMS A/√2 (exact for uniform samples), max A."""
    t = np.arange(400) * 0.25                     # 100 s = 10 whole periods of 10 s, 40 samples each
    stress = 1e8 + 2e8 * np.exp(-((t - 37.0) / 5.0) ** 2)
    e = 3e-4 * np.sin(2 * np.pi * t / 10.0 + 0.3)
    m = run_metrics(dataset(t, stress_max=stress, e=e))
    assert m["stress_peak"] == pytest.approx(3e8, rel=1e-12)        # the sample at t = 37 s is the peak
    assert m["e_rms"] == pytest.approx(3e-4 / math.sqrt(2), rel=1e-12)
    assert m["e_max"] == pytest.approx(3e-4, rel=1e-3)              # samples are within 0.3° of the crest


def test_axial_oscillation_rms_about_the_mean():
    """axial = offset + a cos: RMS about the mean is a/√2 whatever the static stretch (P1 and P2 differ)."""
    t = np.arange(200) * 0.5                      # 10 whole periods of 10 s
    phase = 2 * np.pi * t / 10.0
    m = run_metrics(dataset(t, axial_P1=0.8 + 0.02 * np.cos(phase), axial_P2=-3.0 + 0.05 * np.cos(phase)))
    assert m["axial_P1_rms"] == pytest.approx(0.02 / math.sqrt(2), rel=1e-10)
    assert m["axial_P2_rms"] == pytest.approx(0.05 / math.sqrt(2), rel=1e-10)


def test_axial_oscillation_rms_ignores_the_secular_stretch():
    """With the orbital period known: a 50 m ramp (the spin-up's growing stretch) plus a 0.02 m, 10 s
    oscillation has RMS a/√2 about the running mean over 1/10 orbit (2 % tolerance: the window holds
    10 whole periods, the rest is the edge handling)."""
    t = np.arange(20000) * 0.5                  # one "orbit" of 10 000 s
    x = 50.0 * t / t[-1] + 0.02 * np.cos(2 * np.pi * t / 10.0)
    ds = dataset(t, axial_P1=x)
    ds.attrs["orbital_period_s"] = 10000.0
    assert run_metrics(ds)["axial_P1_rms"] == pytest.approx(0.02 / math.sqrt(2), rel=2e-2)


def test_reel_travel_and_rate():
    """L_cmd reels out 30 m at 3 m/s, holds, reels in 50 m at 5 m/s: travel 80 m, peak rate 5 m/s."""
    t = np.arange(0.0, 41.0)
    L = np.piecewise(t, [t <= 10, (t > 10) & (t <= 20), t > 20],
                     [lambda x: 1000 + 3 * x, 1030.0, lambda x: 1030 - 5 * (x - 20)])
    L[t > 30] = 980.0
    m = run_metrics(dataset(t, L_cmd=L))
    assert m["reel_travel"] == pytest.approx(80.0, rel=1e-14)
    assert m["reel_rate_max"] == pytest.approx(5.0, rel=1e-14)


def test_energy_audit_drift():
    """Motor work going exactly into kinetic energy balances (drift 0); a leak of 1 kJ by the end over
    E_kin0 = 1 MJ reads 1e-3. E_grav, E_elastic and E_dissipated join the sum when present."""
    t = np.linspace(0.0, 100.0, 101)
    W = 50.0 * t
    balanced = dataset(t, E_kin=1e6 + W, E_grav=-5e6 + 0 * t, W_motor=W)
    assert run_metrics(balanced)["energy_drift"] == pytest.approx(0.0, abs=1e-15)
    leaking = dataset(t, E_kin=1e6 + W - 10.0 * t, E_grav=-5e6 + 0 * t, W_motor=W)
    assert run_metrics(leaking)["energy_drift"] == pytest.approx(1e-3, rel=1e-12)
    # elastic ↔ kinetic exchange plus damper heat: the books balance again
    exchange = 2e3 * np.sin(t / 7.0)
    full = dataset(t, E_kin=1e6 + W - exchange - 5.0 * t, E_grav=-5e6 + 0 * t, W_motor=W,
                   E_elastic=exchange, E_dissipated=5.0 * t)
    assert run_metrics(full)["energy_drift"] == pytest.approx(0.0, abs=1e-15)


def test_energy_audit_counts_the_reel_work():
    """The reel hauling the tether in does work W_reel on the system, which shows as kinetic and elastic
    energy: the books balance (drift 0). Without W_reel in the audit, this run would read 2 kJ / 1 MJ = 2e-3."""
    t = np.linspace(0.0, 100.0, 101)
    W_reel = 20.0 * t
    reeling = dataset(t, E_kin=1e6 + 0.75 * W_reel, E_elastic=0.25 * W_reel, W_reel=W_reel)
    assert run_metrics(reeling)["energy_drift"] == pytest.approx(0.0, abs=1e-15)
    leaking = dataset(t, E_kin=1e6 + 0.75 * W_reel, E_elastic=0.25 * W_reel - 3.0 * t, W_reel=W_reel)
    assert run_metrics(leaking)["energy_drift"] == pytest.approx(3e-4, rel=1e-12)   # 300 J / 1 MJ


def test_metrics_of_a_real_run_are_consistent():
    """On a cylindrical MMET run: every metric is documented; ψ̇ + θ̇ at the end equals the numerical
    derivative of ψ_inertial there (2nd order one-sided, measured 2.2e-4 rel: the difference's truncation
    error; bound 1e-3) and the rigid model's energy books balance to the integrator's error (measured
    5.7e-11 of E_kin0; bound 1e-8)."""
    p = Parameters()
    p.tether.length_m = 20e3
    r = simulate(build("cylindrical_mmet", p), 0.2, progress=False)
    m = run_metrics(r)
    assert set(m) <= set(METRICS) and {"psi_dot_end", "spin_rate_inertial_end", "energy_drift"} <= set(m)
    assert m["psi_dot_end"] == r["psi_dot"].values[-1]
    slope = np.gradient(r["psi_inertial"].values, r.t, edge_order=2)[-1]
    assert m["spin_rate_inertial_end"] == pytest.approx(slope, rel=1e-3)
    assert m["energy_drift"] < 1e-8
