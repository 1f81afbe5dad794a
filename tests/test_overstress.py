"""Overstress (issue 13): a run whose tether stress exceeds the strength stops as "overstressed" (exit 3), or,
with ``tether.break_at_strength = true``, the sub-span breaks there and the run goes on.

Truths used here, computed from the recorded states, not from the code's stress:
* Hooke's law of the axial tether: with no damping (ζ = 0) the stress of a massless sub-span is
  σ = E·(L − L0)/L0, L the recorded stretched length (checked against the payload's recorded position);
* two-body invariants: once the payload is free its specific energy ½v² − μ/r and angular momentum |r × v|
  are constant, and equal their osculating values from its state at the cut (momentum and energy continuity).
"""

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mmet_mb import Parameters, Results, build, simulate
from mmet_mb.orbit import kepler_state_at
from mmet_mb.release import simulate_with_breaks

ORBITS = 0.2        # the 1e9 N·m torque passes the strength at t ≈ 160 s, Tn 0.02


def hooke_stress(results, p: Parameters) -> np.ndarray:
    """(n, 2) σ = E (L − L0)/L0 of both sub-spans from the recorded stretched lengths L1, L2, Pa (ζ = 0)."""
    L0, E = p.tether.length_m, p.tether.youngs_modulus_Pa
    return np.stack([E * (results[f"L{k}"].values - L0) / L0 for k in (1, 2)], axis=1)


def undamped_params(break_at_strength=False) -> Parameters:
    """The 1e9 N·m torque with ζ = 0 on a tether of strength 3e7 Pa. The torque exceeds what the root stiffness
    (1e7 N·m/rad) can pass to the tether, so the rotor whirls: with the default ζ = 0.02 the rim's speed
    through the axial damper makes the issue's overstress; undamped, the stress swings 1.7–3.9e7 Pa
    (Tn 0.2), so a strength of 3e7 Pa is crossed by the elastic stress alone, which Hooke's law gives."""
    p = Parameters()
    p.motor.torque_Nm = 1e9
    p.tether.damping_ratio = 0.0
    p.tether.tensile_strength_Pa = 3e7
    p.tether.break_at_strength = break_at_strength
    return p


def run_cli(tmp_path, *args):
    out = tmp_path / "run.nc"
    proc = subprocess.run([sys.executable, "-m", "mmet_mb.cli", "run", "--model", "massless_axial", "--set",
                           "motor.torque_Nm=1e9", *args, "--orbits", str(ORBITS), "--out", str(out), "--no-progress"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert "Traceback" not in proc.stderr
    return proc, out


def test_default_is_to_stop():
    assert Parameters().tether.break_at_strength is False


def test_torque_1e9_massless_axial_cli_stops_overstressed_with_exit_3(tmp_path):
    """The issue's row: before, one warning, then "complete", rc 0, peak stress 1.6e12 Pa and L1 up to 298 km.
    Now the run stops at the first sample above the strength (kept), rc 3, one line saying where and why."""
    proc, out = run_cli(tmp_path)
    assert proc.returncode == 3
    lines = [line for line in proc.stderr.splitlines() if "overstressed" in line]
    assert len(lines) == 1 and "sub-span" in lines[0] and str(out) in lines[0]
    r = Results.load(out)
    a = r.ds.attrs
    p = Parameters()
    assert a["status"] == "overstressed"
    assert r.t[-1] < a["requested_end_time_s"] and r.t[-1] == a["overstress_time_s"]
    stress = r["stress_max"].values
    assert stress[-1] > p.tether.tensile_strength_Pa >= stress[:-1].max()
    assert a["stress_peak_Pa"] == stress[-1] == a["overstress_stress_Pa"]
    assert r.ds["t_pose"].values[-1] == r.t[-1]                          # the stop sample carries a pose
    # the absurd stretch is gone: L1 reached 298 km (6 L0) before; at the strength the strain is σ_u/E = 2.7 %
    assert np.nanmax(r["L1"].values) < 1.1 * p.tether.length_m


def test_overstress_stops_at_the_first_sample_above_the_strength_by_hookes_law():
    """ζ = 0: the stress from the recorded lengths (Hooke) crosses the strength first at the last sample; the
    attributes name that sub-span and its stress. L1 is checked against the payload's recorded position."""
    p = undamped_params()
    r = simulate(build("massless_axial", p), ORBITS, progress=False)
    a = r.ds.attrs
    sigma = hooke_stress(r, p)
    above = np.flatnonzero(sigma.max(axis=1) > p.tether.tensile_strength_Pa)
    assert a["status"] == "overstressed" and len(r.t) - 1 == above[0]
    assert a["overstress_subspan"] == 1 + int(np.argmax(sigma[-1])) and a["overstress_segment"] == 1
    # Hooke to round-off (1e-9: the stretch is 2.7 % of L0, so L − L0 keeps 1e-14 relative of L's digits)
    assert a["overstress_stress_Pa"] == pytest.approx(sigma[-1].max(), rel=1e-9)
    assert "sub-span" in a["status_reason"] and "tensile strength" in a["status_reason"]
    # L1 from the recorded poses: |payload centre − rim point| − half the payload; the rim point is r_M along the
    # (whirling) motor's x axis. The payload's centre is held on the line by a penalty: 1e-6 of L0.
    pos = r.ds["body_position"].transpose("t_pose", "body", "xyz").values
    quat = r.ds["body_quaternion"].transpose("t_pose", "body", "wxyz").values
    bodies = list(r.ds["body"].values)
    motor, payload = bodies.index("motor"), bodies.index("payload1")
    rim = pos[:, motor] + Rotation.from_quat(quat[:, motor][:, [1, 2, 3, 0]]).apply([p.motor.radius_m, 0.0, 0.0])
    L1_geometric = np.linalg.norm(pos[:, payload] - rim, axis=1) - 0.5 * p.payload.length_m
    at_pose = np.searchsorted(r.t, r.ds["t_pose"].values)
    assert np.allclose(L1_geometric, r["L1"].values[at_pose], rtol=0, atol=1e-6 * p.tether.length_m)


@pytest.fixture(scope="module")
def broken_run():
    """The undamped run of :func:`undamped_params` with break_at_strength."""
    p = undamped_params(break_at_strength=True)
    return p, simulate_with_breaks("massless_axial", p, ORBITS, progress=False, warn=False)


def test_break_happens_at_the_first_sample_above_the_strength(broken_run):
    p, r = broken_run
    a = r.ds.attrs
    k = int(np.searchsorted(r.t, a["break_1_time_s"]))
    assert r.t[k] == a["break_1_time_s"]
    sigma = hooke_stress(r, p)[:k + 1]
    above = np.flatnonzero(sigma.max(axis=1) > p.tether.tensile_strength_Pa)
    assert above[0] == k and a["break_1_subspan"] == 1 + int(np.argmax(sigma[k]))
    assert a["break_1_stress_Pa"] == pytest.approx(sigma[k].max(), rel=1e-9)
    assert a["status"] == "complete" and r.t[-1] == pytest.approx(a["requested_end_time_s"], rel=1e-12)
    broken = a["break_1_subspan"]
    assert np.isnan(r[f"L{broken}"].values[k + 1:]).all() and np.isfinite(r[f"L{broken}"].values[:k + 1]).all()
    # the other sub-span stays on the motor until its own break (if it comes): its length is recorded
    other = 3 - broken
    end_other = int(np.searchsorted(r.t, a["break_2_time_s"])) if a["break_count"] == 2 else len(r.t) - 1
    assert end_other > k and np.isfinite(r[f"L{other}"].values[:end_other + 1]).all()
    # tether points of the broken sub-span are NaN after the break (the viewer hides them), the others not
    tp = r.ds["tether_position"].transpose("t_pose", "tether_point", "xyz").values
    after = r.ds["t_pose"].values > a["break_1_time_s"]
    on_broken = r.ds["tether_subspan"].values == broken
    assert np.isnan(tp[np.ix_(after, on_broken)]).all() and np.isfinite(tp[np.ix_(~after, on_broken)]).all()


def test_freed_payload_keeps_the_orbit_of_its_state_at_the_cut(broken_run):
    """Momentum and energy continuity across the cut: the freed payload's two-body energy and angular momentum
    after the break equal their osculating values at the cut sample (1e-9 relative: RK44 at h ≈ 1 s over
    2000 s conserves them to ~1e-13; the payload's gravity gradient on its CoM is ~(h_P/r)² ≈ 1e-13); the
    break's elements agree with them (vis-viva, e² = 1 + 2εh²/μ²), and the payload follows that Kepler
    orbit (1e-7 of r)."""
    p, r = broken_run
    a = r.ds.attrs
    mu = p.orbit.mu
    payload = f"payload{a['break_1_subspan']}"
    k = int(np.searchsorted(r.t, a["break_1_time_s"]))
    eps, h = r[f"eps_{payload}"].values, r[f"h_{payload}"].values
    assert np.abs(eps[k:] - eps[k]).max() <= 1e-9 * abs(eps[k])
    assert np.abs(h[k:] - h[k]).max() <= 1e-9 * h[k]
    assert a["break_1_payload_a_m"] == pytest.approx(-mu / (2 * eps[k]), rel=1e-12)
    assert a["break_1_payload_e"] == pytest.approx(math.sqrt(1 + 2 * eps[k] * h[k] ** 2 / mu**2), rel=1e-9)
    # positions after the cut against the Kepler orbit of the break's elements
    t_pose = r.ds["t_pose"].values
    rows = t_pose > a["break_1_time_s"]
    bodies = list(r.ds["body"].values)
    position = r.ds["body_position"].transpose("t_pose", "body", "xyz").values[rows, bodies.index(payload)]
    g = lambda key: a[f"break_1_payload_{key}"]  # noqa: E731
    for t, x in zip(t_pose[rows], position):
        kepler, _ = kepler_state_at(t - a["break_1_time_s"], g("a_m"), g("e"), g("i_rad"), g("raan_rad"),
                                    g("argp_rad"), g("nu_rad"), mu)
        assert np.linalg.norm(np.asarray(kepler) - x) <= 1e-7 * np.linalg.norm(x)


def test_torque_1e9_cli_with_break_at_strength_goes_on_to_the_end(tmp_path):
    """The same row with --set tether.break_at_strength=true: the sub-spans break, the run reaches the end, rc 0,
    and the break is in the attributes (and as a release of the freed payload, which the viewer draws)."""
    proc, out = run_cli(tmp_path, "--set", "tether.break_at_strength=true")
    assert proc.returncode == 0, proc.stderr
    assert "broke at t =" in proc.stdout
    r = Results.load(out)
    a = r.ds.attrs
    assert a["status"] == "complete" and a["break_count"] >= 1
    assert r.t[-1] == pytest.approx(a["requested_end_time_s"], rel=1e-12)
    assert a["release_kind"] == "break" and a["release_time_s"] == a["break_1_time_s"]
    k = int(np.searchsorted(r.t, a["break_1_time_s"]))
    stress = r["stress_max"].values
    assert stress[k] > Parameters().tether.tensile_strength_Pa >= stress[:k].max()


def test_viewer_shows_the_break_as_a_release_that_keeps_the_other_sub_span(broken_run, tmp_path):
    """The viewer reads the first break as a release of the freed payload (its new orbit drawn after the cut)
    that cuts one sub-span only: the other sub-span's tether is still drawn, the broken one's segments not."""
    from viewer.data import arrays_from_dataset, geometry_from_dataset
    from viewer.system_nodes import drawable_segments, tether_segment_pairs
    from viewer.timeline import Timeline
    _, r = broken_run
    path = tmp_path / "break.nc"
    r.save(path)
    ds = Results.load(path).ds
    a = ds.attrs
    broken = a["break_1_subspan"]
    geometry = geometry_from_dataset(ds)
    assert geometry.release.one_subspan and geometry.release.time_s == a["break_1_time_s"]
    assert [orbit.body for orbit in geometry.release.orbits] == [f"payload{broken}"]
    timeline = Timeline(geometry, *arrays_from_dataset(ds))
    t_pose = ds["t_pose"].values
    end = a["break_2_time_s"] if a["break_count"] == 2 else t_pose[-1] + 1.0
    t = t_pose[(t_pose > a["break_1_time_s"]) & (t_pose < end)][0]      # a pose sample between the breaks
    tether = timeline.pose_at(float(t)).tether_offset_m
    on_broken = geometry.tether_subspan == broken
    assert np.isnan(tether[on_broken]).all() and np.isfinite(tether[~on_broken]).all()
    segments = drawable_segments(tether[tether_segment_pairs(geometry.tether_subspan)])
    assert np.isfinite(segments).all() and np.abs(segments).max() > 0.0
    from viewer.readout import release_lines
    assert release_lines(geometry.release, float(t), None)[0].startswith("**tether broke** at")


def test_energy_books_balance_on_both_sides_of_a_break():
    """A calm break (ζ = 0, from apogee, strength 2e7 Pa: the lower sub-span passes it near perigee, at
    t ≈ 3280 s, the other 80 s later): the energy audit (docs/model.md §4) is constant before the break and
    between the breaks (1e-9 of E_kin: RK44 keeps it to ~2e-10), and steps down at the break by the strain
    energy of the cut segment, ½ (E·A/L0) (L − L0)², from the recorded length (within 10 %: the rest is the
    freed payload's straight-line and attitude-hold penalty energy, which leaves with it)."""
    from mmet_mb.energy import energy_audit
    p = Parameters()
    p.tether.damping_ratio = 0.0
    p.orbit.true_anomaly_rad = math.pi
    p.tether.tensile_strength_Pa = 2e7
    p.tether.break_at_strength = True
    r = simulate_with_breaks("massless_axial", p, 0.5, progress=False, warn=False)
    a = r.ds.attrs
    assert a["status"] == "complete" and a["break_count"] >= 1 and a["break_1_time_s"] > 0.0
    A, scale = energy_audit(r.ds), float(r["E_kin"].values[0])
    k = int(np.searchsorted(r.t, a["break_1_time_s"]))
    k2 = int(np.searchsorted(r.t, a["break_2_time_s"])) if a["break_count"] == 2 else len(r.t) - 1
    assert k2 > k + 2
    assert np.abs(A[:k + 1] - A[0]).max() <= 1e-9 * scale
    assert np.abs(A[k + 1:k2 + 1] - A[k + 1]).max() <= 1e-9 * scale
    L0, EA = p.tether.length_m, p.tether.youngs_modulus_Pa * p.tether.area_m2
    strain_energy = 0.5 * EA / L0 * (r[f"L{a['break_1_subspan']}"].values[k] - L0) ** 2
    assert -1.1 * strain_energy <= A[k + 1] - A[k] <= -0.9 * strain_energy


def test_discrete_break_frees_the_outboard_piece_and_the_run_goes_on():
    """discrete_axial above the strength from the start (the tube's own mass raises the root tension): both
    sub-spans break at t = 0 at the rim, each freeing its mass points with its payload; the run reaches the
    end, and the freed pieces' stress is no longer watched (they would break again and again)."""
    p = Parameters()
    p.tether.tensile_strength_Pa = 2e7
    p.tether.break_at_strength = True
    r = simulate_with_breaks("discrete_axial", p, 0.05, progress=False, warn=False)
    a = r.ds.attrs
    assert a["status"] == "complete" and a["break_count"] == 2
    assert r.t[-1] == pytest.approx(a["requested_end_time_s"], rel=1e-12)
    n = p.discretisation.points_per_subspan
    pieces = {",".join([f"m{(s - 1) * n + i + 1}" for i in range(n)] + [f"payload{s}"]) for s in (1, 2)}
    assert {a["break_1_freed"], a["break_2_freed"]} == pieces
    assert np.isnan(r["L1"].values).all() and np.isnan(r["L2"].values).all()
