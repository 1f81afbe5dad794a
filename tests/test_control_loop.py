"""The spin-up control loop in the simulation (docs/model.md, thesis ch. 8–9), against its acceptance."""


import numpy as np
import pytest

from mmet_mb import Parameters, ParameterError, build, simulate
from mmet_mb.metrics import run_metrics
from mmet_mb.simulation import Checkpoint

MODEL = "discrete_flexible"


def params(controller="none", **control):
    p = Parameters()
    p.control.controller = controller
    for key, value in control.items():
        setattr(p.control, key, value)
    return p


def run(controller, orbits, **control):
    scene = build(MODEL, params(controller, **control))
    return scene, simulate(scene, orbits)


def test_lagging_spin_shortens_the_tether():
    """Reference 0.3 rad ahead (the spin lags, e > 0): every controller reels in (L_cmd < L0) at first."""
    for controller in ("flc", "smc", "fsmc"):
        scene, r = run(controller, 0.05, reference_offset_rad=0.3)
        L = r["L_cmd"].values
        assert r["e"].values[0] == pytest.approx(0.3, abs=1e-9)
        assert L[5] < scene.params.tether.length_m - 50.0, controller
        assert np.all(L <= scene.params.tether.length_m + 1e-6), controller


def test_reference_is_the_spec_profile():
    """ψ_ref = ψ_in(0) + ω0 t + ½ κ τ/I_nom t². Uncontrolled dumbbell far from gravity (μ 1e6× weaker):
    I_nom = 2 M_P d² (independent), and with κ = 1 the reference follows the motion to 1e-4 of the
    quadratic term (the weak gravity gradient left is ~5e-5 of τ/I). κ = 1.02 moves the reference by
    exactly ½·0.02·τ/I_nom·t² (same trajectory, 1e-9 relative)."""
    from mmet_mb.builders.rigid import payload_arm_m
    p = Parameters()
    p.orbit.earth_mass_kg = 5.975e18
    p.solver.samples_per_orbit, p.solver.pose_samples_per_orbit = 40000, 400
    orbits = 3.2e4 / p.orbit.period_s
    runs = {}
    for kappa in (1.0, 1.02):
        p.control.kappa = kappa
        scene = build("dumbbell_mmet", p)
        runs[kappa] = (scene, simulate(scene, orbits))
    scene, r = runs[1.0]
    I = 2 * p.payload.mass_kg * payload_arm_m(p) ** 2
    assert scene.control_reference.I_nom == pytest.approx(I, rel=1e-12)
    quadratic = 0.5 * p.motor.torque_Nm / I * r.t**2
    assert np.all(np.abs(r["e"].values) <= 1e-4 * quadratic + 1e-9)
    shift = runs[1.02][1]["e"].values - runs[1.0][1]["e"].values      # the faster reference leads
    assert np.allclose(shift, 0.02 * quadratic, rtol=1e-9, atol=1e-12)


def test_controller_on_a_rigid_model_is_a_clear_error():
    with pytest.raises(ParameterError, match="commanded tether length"):
        build("rigid_mmet", params("flc"))


@pytest.fixture(scope="module")
def acceptance_runs():
    return {c: run(c, 4.01)[1] for c in ("none", "flc", "fsmc", "smc")}


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["flc", "fsmc", "smc"])
def test_controllers_beat_the_uncontrolled_run_fivefold(controller, acceptance_runs):
    """Issue acceptance, discrete_flexible, Tn = 4.01: RMS tracking error ≤ 1/5 of the uncontrolled one;
    |ΔL| ≤ 0.05·L0 and |dL/dt| ≤ 10 m/s (checked on the commanded length at every sample and on the
    controller's own rate)."""
    base, r = run_metrics(acceptance_runs["none"]), run_metrics(acceptance_runs[controller])
    print(f"{controller}: e_rms {r['e_rms']:.4g} vs uncontrolled {base['e_rms']:.4g}")
    assert r["e_rms"] <= base["e_rms"] / 5
    p = Parameters()
    dL = acceptance_runs[controller]["L_cmd"].values - p.tether.length_m
    assert np.abs(dL).max() <= p.control.length_bound_fraction * p.tether.length_m + 1e-6
    assert r["reel_rate_max"] <= p.control.rate_limit_m_s + 1e-9
    assert np.abs(acceptance_runs[controller]["reel_rate"].values).max() <= p.control.rate_limit_m_s


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["fsmc", "smc"])
def test_skyhook_variants_oscillate_less_than_flc(controller, acceptance_runs):
    """β = 0.5 and β = 0 carry the skyhook term: the payloads' RMS axial oscillation is below FLC's."""
    flc, sky = run_metrics(acceptance_runs["flc"]), run_metrics(acceptance_runs[controller])
    print(f"{controller}: axial RMS P1 {sky['axial_P1_rms']:.3g} m, P2 {sky['axial_P2_rms']:.3g} m; "
          f"FLC {flc['axial_P1_rms']:.3g}, {flc['axial_P2_rms']:.3g} m")
    assert sky["axial_P1_rms"] < flc["axial_P1_rms"]
    assert sky["axial_P2_rms"] < flc["axial_P2_rms"]


def test_lyapunov_derivative_is_negative_outside_the_boundary_layer():
    """Thesis ch. 9 Lyapunov figures: V = s²/2 with V̇ ≤ 0 while |s| > Φ (the reaching phase). The run
    starts 0.5 rad behind the reference, so s starts outside the layer. On the recorded samples V̇ ≤ 0
    wherever |s| > Φ, and once s has entered the layer it stays. At the finer resolution of every
    control instant, a few V̇ ∈ (0, 3e-9] appear while the law is at full effort (tanh saturated,
    |u| ≈ K): the reaching gain just fails to cover the gravity-gradient ripple there."""
    scene, r = run("smc", 0.5, reference_offset_rad=0.5)
    phi = scene.params.control.smc_phi
    s, V, V_dot = r["s"].values, r["V"].values, r["V_dot"].values
    outside = np.abs(s) > phi
    assert outside.sum() >= 20                              # the test sees a real reaching phase
    assert np.all(V_dot[outside & np.isfinite(V_dot)] <= 0.0)
    assert np.allclose(V, 0.5 * s**2, rtol=1e-12)
    entered = np.argmax(~outside)
    assert entered > 0 and not outside[entered:].any()


def test_every_step_mode_and_control_period_agree():
    """control.period_s = 0 (every step) and 1 s give the same tracking to within the ripple (0.05 rad)."""
    a = run("fsmc", 0.3, period_s=0.0)[1]
    b = run("fsmc", 0.3)[1]
    assert np.abs(a["e"].values - b["e"].values).max() < 0.05


def test_resume_with_controller_is_bit_identical(tmp_path):
    """The controller's state travels in the checkpoint (the Exudyn state alone would not do)."""
    reference = run("fsmc", 0.6)[1]
    path = tmp_path / "ck"
    simulate(build(MODEL, params("fsmc")), 0.6, checkpoint=Checkpoint(str(path), 0.2))
    resumed = simulate(build(MODEL, params("fsmc")), 0.6, resume=str(path))
    for name in ("psi", "L_cmd", "u_ctrl", "e", "V_dot", "axial_P1"):
        assert np.array_equal(np.nan_to_num(reference[name].values), np.nan_to_num(resumed[name].values)), name
