"""The rigid models (thesis ch. 3) and the orbit integration against analytic truths (docs/model.md)."""

import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

import exudyn as exu
from mmet_mb import Parameters, SimulationDiverged, build, simulate
from mmet_mb import orbit
from mmet_mb.builders.rigid import payload_arm_m
from mmet_mb.observables import States

RIGID = ["dumbbell_tether", "dumbbell_mmet", "cylindrical_mmet", "rigid_mmet"]


def test_kepler_point_mass_follows_the_analytic_orbit():
    """A point mass over Tn = 4.01 vs the analytic Kepler solution: position error < 1 m (measured
    ≈ 8 cm at the default 9.94 s step), energy and |H| conserved to 1e-9 relative (measured ~1e-11)."""
    p = Parameters()
    r = simulate(build("point_mass", p), 4.01)
    o = p.orbit
    exact, _ = orbit.kepler_state_at(r.t, o.semi_major_axis_m, o.eccentricity, 0.0, 0.0, 0.0, 0.0, o.mu)
    error = np.linalg.norm(r["r_com"].values - exact, axis=1).max()
    print(f"Kepler position error over Tn=4.01: {error:.3e} m")
    assert error < 1.0
    E = (r["E_kin"] + r["E_grav"]).values
    H = np.linalg.norm(r["H"].values, axis=1)
    assert np.abs(E - E[0]).max() <= 1e-9 * abs(E[0])
    assert np.abs(H - H[0]).max() <= 1e-9 * H[0]
    # θ̇ = sqrt(μ p)/r² (Kepler's second law), to 1e-9 relative.
    p_semi = o.semi_major_axis_m * (1 - o.eccentricity**2)
    assert np.allclose(r["theta_dot"].values, np.sqrt(o.mu * p_semi) / r["R"].values ** 2, rtol=1e-9)
    # The period: the sample at t = T is back at perigee (R = r_per to 1 m).
    k = int(round(o.period_s / (r.t[1] - r.t[0])))
    assert r["R"].values[k] == pytest.approx(o.perigee_radius_m, abs=1.0)


def test_recorded_states_decode_like_exudyn():
    """States (rotation vector, body-frame angular velocity) agree with Exudyn's own node outputs."""
    p = Parameters()
    p.initial.alpha_rad, p.initial.psi_rad = 0.3, 0.7
    scene = build("cylindrical_mmet", p)
    results = simulate(scene, 0.05)
    mbs, node = scene.mbs, scene.nodes[0]
    states = States(scene, results.t[-1:], mbs.systemData.GetODE2Coordinates()[None],
                    mbs.systemData.GetODE2Coordinates_t()[None])
    OVT = exu.OutputVariableType
    assert np.allclose(states.rotation[node.name][0], mbs.GetNodeOutput(node.node, OVT.RotationMatrix).reshape(3, 3),
                       atol=1e-12)
    assert np.allclose(states.omega_local[node.name][0], mbs.GetNodeOutput(node.node, OVT.AngularVelocityLocal),
                       rtol=1e-12, atol=1e-15)
    assert np.allclose(states.omega_global(node.name)[0], mbs.GetNodeOutput(node.node, OVT.AngularVelocity),
                       rtol=1e-10, atol=1e-15)
    # The last recorded pose is the final state.
    assert np.allclose(results["body_position"].values[-1, 1], states.body_position("payload1")[0], atol=1e-6)


def _fit_frequency(t, y, guess):
    model = lambda t, a, w, phi, c: a * np.cos(w * t + phi) + c
    a0 = 0.5 * (y.max() - y.min())
    popt, _ = curve_fit(model, t, y, p0=[a0, guess, 0.0, y.mean()], maxfev=20000)
    return abs(popt[1])


def _circular(p):
    p.orbit.eccentricity = 0.0
    p.initial.spin_rate_ratio = 0.0
    return p


def test_in_plane_libration_is_sqrt3_n():
    """Rigid dumbbell, circular orbit, 5° in-plane offset: libration at √3·n (Beletsky; linear theory).
    Tolerance 0.5 % (issue); the 5° finite-amplitude shift is ≈ −0.05 %."""
    p = _circular(Parameters())
    p.initial.psi_rad = math.radians(5.0)
    r = simulate(build("dumbbell_tether", p), 3.0)
    n = p.orbit.mean_motion
    w = _fit_frequency(r.t, r["psi"].values, math.sqrt(3) * n)
    print(f"in-plane libration / (sqrt(3) n) = {w / (math.sqrt(3) * n):.6f}")
    assert w == pytest.approx(math.sqrt(3) * n, rel=5e-3)


def test_out_of_plane_libration_is_2n():
    """Rigid dumbbell, circular orbit, 5° out of plane: libration at 2·n (linear theory), 0.5 %."""
    p = _circular(Parameters())
    p.initial.alpha_rad = math.radians(5.0)
    r = simulate(build("dumbbell_tether", p), 3.0)
    n = p.orbit.mean_motion
    w = _fit_frequency(r.t, r["alpha"].values, 2 * n)
    print(f"out-of-plane libration / (2 n) = {w / (2 * n):.6f}")
    assert w == pytest.approx(2 * n, rel=5e-3)


def test_spin_up_far_from_gravity_is_tau_over_I():
    """dumbbell_mmet with gravity weakened 1e6×: ψ_in(t) is a parabola with ψ̈ = τ/I, I = 2 M_P d²
    (independent of the code's inertia bookkeeping). Tolerance 1e-3 (issue); the residual gravity
    gradient is ~1e-12 rad/s² against τ/I = 2e-8."""
    p = Parameters()
    p.orbit.earth_mass_kg = 5.975e18
    p.solver.samples_per_orbit = 40000
    p.solver.pose_samples_per_orbit = 400
    T = p.orbit.period_s
    r = simulate(build("dumbbell_mmet", p), 3.2e4 / T)
    t, psi_in = r.t, r["psi_inertial"].values
    c2, c1, c0 = np.polyfit(t, psi_in, 2)
    I = 2 * p.payload.mass_kg * payload_arm_m(p) ** 2
    print(f"psi_ddot / (tau/I) = {2 * c2 / (p.motor.torque_Nm / I):.8f}")
    assert 2 * c2 == pytest.approx(p.motor.torque_Nm / I, rel=1e-3)


@pytest.fixture(scope="module")
def rigid_runs():
    return {m: simulate(build(m, Parameters()), 4.01) for m in RIGID}


@pytest.mark.parametrize("model", RIGID)
def test_energy_audit_closes(model, rigid_runs):
    """E_kin + E_grav − W_motor constant to 1e-8 of E_kin over Tn = 4.01 (issue); measured 1e-10 at the 9.94 s step."""
    r = rigid_runs[model]
    total = (r["E_kin"] + r["E_grav"]).values
    if "W_motor" in r:
        total = total - r["W_motor"].values
    drift = np.abs(total - total[0]).max() / r["E_kin"].values[0]
    print(f"{model}: energy audit drift {drift:.2e} of E_kin")
    assert drift <= 1e-8


@pytest.mark.parametrize("model", ["dumbbell_mmet", "rigid_mmet"])
def test_motor_work_equals_torque_times_spin_angle(model, rigid_runs):
    """In plane with a constant body-fixed torque, W_motor = τ·(ψ_in(t) − ψ_in(0)) (1e-6 relative)."""
    r = rigid_runs[model]
    expected = Parameters().motor.torque_Nm * (r["psi_inertial"] - r["psi_inertial"][0]).values
    assert np.allclose(r["W_motor"].values, expected, rtol=1e-6, atol=1e-6 * expected[-1])


@pytest.mark.parametrize("model", ["dumbbell_mmet", "cylindrical_mmet"])
def test_step_halving_changes_psi_less_than_stated_accuracy(model, rigid_runs):
    """Stated accuracy of the default step: ψ at Tn = 4.01 to 1e-6 rad and R to 1 mm (measured: 2.9e-7 rad,
    2e-4 m)."""
    coarse = rigid_runs[model]
    fine = simulate(build(model, Parameters()), 4.01, max_step_s=coarse.ds.attrs["step_s"] / 2)
    assert abs(float(fine["psi"][-1] - coarse["psi"][-1])) < 1e-6
    assert abs(float(fine["R"][-1] - coarse["R"][-1])) < 1e-3


@pytest.mark.parametrize("model", ["dumbbell_mmet", "rigid_mmet"])
def test_stator_mode_conserves_angular_momentum(model):
    """With the stator reacting the torque, |H(t) − H(0)| ≤ 1e-9 |H| (issue); measured ~7e-13, while the
    external mode changes H by τ·t (≈ 8e-6 relative at Tn = 4.01)."""
    p = Parameters()
    p.motor.reaction = "stator"
    r = simulate(build(model, p), 4.01)
    H = r["H"].values
    assert np.linalg.norm(H - H[0], axis=1).max() <= 1e-9 * np.linalg.norm(H[0])
    total = (r["E_kin"] + r["E_grav"] + r["E_elastic"] - r["W_motor"]).values
    assert np.abs(total - total[0]).max() <= 1e-8 * r["E_kin"].values[0]


def test_external_torque_changes_H_by_tau_t(rigid_runs):
    """External mode: dH/dt = τ·ẑ_body ≈ τ·ĥ, so H(t) − H(0) = τ t ĥ (1e-4 relative; the body axis
    wobbles by ~1e-5 rad under the gravity gradient)."""
    r = rigid_runs["dumbbell_mmet"]
    dH = r["H"].values[-1] - r["H"].values[0]
    expected = Parameters().motor.torque_Nm * r.t[-1] * np.array([0.0, 0.0, 1.0])
    assert np.allclose(dH, expected, rtol=0, atol=1e-4 * np.linalg.norm(expected))


def test_chunking_does_not_change_the_samples():
    """Samples recorded inside a chunk (pre-step recorder) equal chunk-end states: one chunk per sample
    vs 20 chunks per orbit give the same trajectory to round-off (1e-6 m on 1e7 m coordinates)."""
    a = simulate(build("cylindrical_mmet"), 0.2)
    p = Parameters()
    p.solver.chunks_per_orbit = p.solver.samples_per_orbit
    b = simulate(build("cylindrical_mmet", p), 0.2)
    assert np.allclose(a["r_com"].values, b["r_com"].values, rtol=0, atol=1e-6)
    assert np.allclose(a["psi"].values, b["psi"].values, rtol=0, atol=1e-12)


def test_checking_every_10_orbits_changes_no_bit():
    """The rigid models run their checks and observables once per 10 orbits, over 50 solves of 1/5 orbit;
    after every solve instead (as for a caller that streams) every variable is the same bit for bit.
    Over Tn = 12.01: two chunks of checks and a short one, and Exudyn closes some solves with a round-off
    step that must not shift the samples."""
    a = simulate(build("dumbbell_tether"), 12.01)
    scene = build("dumbbell_tether")
    assert scene.check_samples == 4000
    scene.check_samples = 0
    streamed = []
    b = simulate(scene, 12.01, on_chunk=lambda chunk: streamed.append(len(chunk["t"])))
    assert streamed[:3] == [81, 80, 80]                       # 5 chunks per orbit, the first with t = 0
    for name in a.ds.variables:
        assert np.array_equal(a.ds[name].values, b.ds[name].values), name


def test_divergence_is_reported_with_partial_results():
    """A torque law that returns NaN after 2000 s: SimulationDiverged, and the samples before survive."""
    def bad_torque(t, omega_rel):
        return float("nan") if t > 2000.0 else 1e5
    with pytest.raises(SimulationDiverged) as err:
        simulate(build("dumbbell_mmet", Parameters(), torque_function=bad_torque), 1.0)
    partial = err.value.partial
    assert "\n" not in str(err.value)
    assert 0 < partial.t[-1] <= 2000.0 + Parameters().orbit.period_s / 20
    assert np.isfinite(partial["psi"].values).all()


def test_user_torque_function_matches_constant_torque(rigid_runs):
    """A Python torque law returning the constant τ reproduces the built-in constant torque (1e-9 rad)."""
    tau = Parameters().motor.torque_Nm
    r = simulate(build("dumbbell_mmet", Parameters(), torque_function=lambda t, w: tau), 0.5)
    ref = rigid_runs["dumbbell_mmet"]
    n = len(r.t)
    assert np.allclose(r["psi"].values, ref["psi"].values[:n], rtol=0, atol=1e-9)
