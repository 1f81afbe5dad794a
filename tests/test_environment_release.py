"""The free flight after a release flies in the same environment, and the drag work carries on."""

import numpy as np
import pytest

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


def test_environment_release_example():
    """The example (short: release near the perigee after Tn = 2): with J2 the CoM's osculating argument of
    perigee at the cut has moved by the first-order secular ω̇ t (Vallado 2013, eq. 9-42) within 25 % (the
    osculating ω carries short-period J2 terms of ~0.1° here); without J2 it stays at 0 within 0.05°
    (the spinning body's own quadrupole)."""
    import importlib.util
    import math
    from pathlib import Path
    path = Path(__file__).resolve().parent.parent / "examples" / "environment_release.py"
    spec = importlib.util.spec_from_file_location("environment_release", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    table = example.main(2.0)
    t_orbits = table["release time [orbits]"][1]
    p = Parameters()
    p.orbit.inclination_rad = math.radians(30.0)
    o, env = p.orbit, p.environment
    factor = o.mean_motion * env.j2_coefficient * (env.j2_reference_radius_m / (o.semi_major_axis_m * (1 - o.eccentricity**2))) ** 2
    expected_deg = math.degrees(0.75 * factor * (5 * math.cos(o.inclination_rad) ** 2 - 1) * t_orbits * o.period_s)
    plain_deg, moved_deg = table["CoM argument of perigee at the cut [deg]"]
    assert abs(plain_deg) < 0.05
    assert moved_deg == pytest.approx(expected_deg, rel=0.25)
    assert table["drag work until the cut [MJ]"][1] < 0.0


def test_checkpoint_resume_with_the_environment_is_bit_identical(tmp_path):
    """rigid_mmet with J2 and drag on an inclined orbit, Tn = 1.01, checkpointed every 0.5 orbits and
    resumed from the last one: every environment observable (E_grav_J2, P_drag, W_drag, drag_force_max,
    density_com) and the poses equal the uninterrupted run bit for bit (RK44 at a fixed step from the
    same restored state: the symbolic connectors are rebuilt by the scene, they keep no state)."""
    from mmet_mb import build, simulate
    from mmet_mb.simulation import Checkpoint

    def scene():
        p = Parameters()
        p.environment.j2 = p.environment.drag = True
        p.orbit.inclination_rad = 0.7
        return build("rigid_mmet", p)
    reference = simulate(scene(), 1.01)
    path = tmp_path / "run.checkpoint"
    simulate(scene(), 1.01, checkpoint=Checkpoint(str(path), 0.5))
    resumed = simulate(scene(), 1.01, resume=str(path))
    assert np.array_equal(reference.t, resumed.t)
    for name in ("psi", "E_kin", "E_grav_J2", "P_drag", "W_drag", "drag_force_max", "density_com", "body_position"):
        assert np.array_equal(reference[name].values, resumed[name].values), name
