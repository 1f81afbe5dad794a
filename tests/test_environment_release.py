"""The free flight after a release flies in the same environment, and the drag work carries on."""

import numpy as np

from mmet_mb import Parameters
from mmet_mb.energy import energy_audit
from mmet_mb.release import ReleaseAt, simulate_with_release


def test_free_flight_keeps_j2_and_drag():
    """rigid_mmet with J2 and drag, cut at 0.8 orbits, 0.4 orbits of free flight through perigee: E_grav_J2 and W_drag are
    recorded on both sides, W_drag keeps decreasing through the cut (the free bodies are dragged too),
    and the audit (with the J2 potential and the drag work) stays constant across the whole run to
    1e-9 of E_kin (a rigid model has no elastic energy to lose at the cut)."""
    p = Parameters()
    p.environment.j2 = p.environment.drag = True
    p.orbit.inclination_rad = 0.7
    T = p.orbit.period_s
    results = simulate_with_release("rigid_mmet", p, release=ReleaseAt(time_s=0.8 * T), after_orbits=0.4, warn=False)
    t = results.t
    cut = int(np.searchsorted(t, 0.8 * T - 1e-6))
    W = results["W_drag"].values
    assert np.isfinite(results["E_grav_J2"].values).all() and np.isfinite(W).all()
    assert W[-1] < 1.1 * W[cut] < 0.0     # the perigee pass after the cut: the payloads and the motor are dragged
    assert np.all(np.diff(W[cut:]) <= 0.0)
    audit = energy_audit(results)
    drift = np.abs(audit - audit[0]).max()
    print(f"W_drag at the cut {W[cut]:.4e} J, at the end {W[-1]:.4e} J, audit drift {drift:.3e} J")
    assert drift <= 1e-9 * results["E_kin"].values[0]
