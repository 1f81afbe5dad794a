"""The six flexible MMET models (thesis ch. 4–7) against independent truths (issue 3, docs/model.md).

Truths: the eigenvalues of lumped spring-mass / spring-inertia chains built here with numpy from the
parameters (not from the builders' code), the analytic two-body result k(1/m_hub,eff + 1/M_P), the
static spin tension M Ω² r, energy and angular momentum conservation, the rigid model in the stiff
limit, the massless model in the light-tether limit, Exudyn's own step halving.
Free space = an Earth of 1e-6 kg (μ ≈ 7e-17 m³/s²), no spin, no torque.
"""

import math
import warnings

import numpy as np
import pytest

from mmet_mb import Parameters, build, simulate
from mmet_mb.builders.tether import LengthCommand
from mmet_mb.energy import energy_audit
from mmet_mb.observables import States
from mmet_mb.parameters import subspan_positions
from mmet_mb.simulation import solver_settings

FLEXIBLE = ["massless_axial", "massless_axial_torsional", "massless_flexible",
            "discrete_axial", "discrete_axial_torsional", "discrete_flexible"]
L0 = 50e3


# ---------------------------------------------------------------------------------------------------
# helpers (independent of the builders)
# ---------------------------------------------------------------------------------------------------
def free_space(**changes) -> Parameters:
    p = Parameters()
    p.orbit.earth_mass_kg = 1e-6
    p.initial.spin_rate_ratio = 0.0
    p.motor.torque_Nm = 0.0
    p.tether.damping_ratio = 0.0
    for dotted, value in changes.items():
        section, key = dotted.split("__")
        setattr(getattr(p, section), key, value)
    return p


def run_exudyn(scene, t_end, h, every=1, before=None):
    """Integrate with simulate()'s solver settings, recording States every `every` steps."""
    scene.assemble()
    if before is not None:
        before(scene)
        scene.mbs.Assemble()
    rows, step = [], [0]
    n = int(round(t_end / h))
    h = t_end / n

    def pre(mbs, t):
        scene.pre_step(mbs, t)
        if step[0] % every == 0:
            data = mbs.systemData
            rows.append((t - h, np.array(data.GetODE2Coordinates()), np.array(data.GetODE2Coordinates_t())))
        step[0] += 1
        return True
    scene.mbs.SetPreStepUserFunction(pre)
    scene.mbs.SolveDynamic(solver_settings(n, 0.0, t_end), updateInitialValues=True)
    scene.mbs.SetPreStepUserFunction(0)
    t = np.array([r[0] for r in rows])
    return States(scene, t, np.array([r[1] for r in rows]), np.array([r[2] for r in rows]))


def add_initial_velocity(scene, node_name, velocity=None, omega_local=None):
    node = scene.node(node_name)
    v = np.array(scene.mbs.GetNodeParameter(node.node, "initialVelocities"), float)
    if velocity is not None:
        v[:3] += velocity
    if omega_local is not None:
        v[3:6] += omega_local
    scene.mbs.SetNodeParameter(node.node, "initialVelocities", list(map(float, v)))


def zero_crossing_frequency(t, y):
    """Angular frequency from the linearly interpolated zero crossings of y − mean(y)."""
    y = np.asarray(y) - np.mean(y)
    i = np.where(np.sign(y[:-1]) * np.sign(y[1:]) < 0)[0]
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return math.pi / np.mean(np.diff(tc))


def chain_modes(masses, stiffness):
    """Eigenfrequencies and mass-normalised mode shapes of a free chain (numpy)."""
    m = np.asarray(masses, float)
    K = np.zeros((len(m), len(m)))
    for i, k in enumerate(stiffness):
        K[i:i + 2, i:i + 2] += k * np.array([[1, -1], [-1, 1]])
    s = 1 / np.sqrt(m)
    w2, v = np.linalg.eigh(s[:, None] * K * s[None, :])
    return np.sqrt(np.clip(w2, 0, None)), s[:, None] * v


def lumped_chain(p: Parameters):
    """Masses along the line payload2 … rotor … payload1 and segment stiffnesses, from the parameters."""
    t = p.tether
    f = np.asarray(subspan_positions(p))
    seg = np.diff(np.concatenate([[0.0], f, [1.0]]))
    rho_A = t.density_kg_m3 * t.area_m2
    edges = np.concatenate([[0.0], 0.5 * (f[1:] + f[:-1]), [1.0]])
    pts = rho_A * L0 * np.diff(edges)
    pts[0] -= rho_A * L0 * 0.5 * f[0]
    pts[-1] -= rho_A * L0 * 0.5 * (1 - f[-1])
    rim, tip = rho_A * L0 * 0.5 * f[0], rho_A * L0 * 0.5 * (1 - f[-1])
    payload, rotor = p.payload.mass_kg + tip, p.motor.mass_kg + 2 * rim
    masses = [payload, *pts[::-1], rotor, *pts, payload]
    k = t.youngs_modulus_Pa * t.area_m2 / (seg * L0)
    return np.array(masses), np.concatenate([k[::-1], k])


def audit(results):
    return energy_audit(results)   # the one audit (mmet_mb.energy); test_energy_audit checks it independently


def spin_kinetic_energy(results, scene):
    d = results.ds
    return float(d.E_kin[0] - 0.5 * scene.total_mass_kg * np.sum(d.v_com[0].values ** 2))


# ---------------------------------------------------------------------------------------------------
# structure
# ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", FLEXIBLE)
def test_builds_with_exact_mass_and_observables(model):
    """Total mass is exact (lumping conserves the tube's mass); the model's observables are present."""
    p = Parameters()
    scene = build(model, p)
    tube = 2 * p.tether.density_kg_m3 * p.tether.area_m2 * L0 if model.startswith("discrete") else 0.0
    assert scene.total_mass_kg == pytest.approx(p.motor.mass_kg + 2 * p.payload.mass_kg + tube, rel=1e-12)
    r = simulate(scene, 0.01)
    names = {"L1", "L2", "L_cmd", "axial_P1", "axial_P2", "tension_max", "stress_max", "E_elastic",
             "E_dissipated", "W_reel", "W_motor", "gamma"}
    if model.startswith("discrete"):
        names |= {f"axial_m{i}" for i in range(1, 11)}
    if "torsional" in model or "flexible" in model:
        names |= {"torsion_P1", "torsion_P2"}
    if "flexible" in model:
        names |= {"pendular_xy_P1", "pendular_zy_P2"}
    assert names <= set(r.ds.data_vars)
    if "flexible" not in model:
        assert "pendular_xy_P1" not in r.ds
    if model in ("massless_axial", "discrete_axial"):
        assert "torsion_P1" not in r.ds


def test_prestretched_initial_state_is_the_static_spin_tension():
    """massless_axial at t = 0: axial_P1 = M κ x_P / k, κ = Ω² + μ/r³(3cos²ψ0 − 1) (static balance)."""
    p = Parameters()
    r = simulate(build("massless_axial", p), 0.001)
    o = p.orbit
    r0 = o.perigee_radius_m
    theta_dot = math.sqrt(o.mu * o.semi_major_axis_m * (1 - o.eccentricity**2)) / r0**2
    omega = theta_dot + p.initial.spin_rate_ratio * o.mean_motion
    kappa = omega**2 + 2 * o.mu / r0**3
    k = p.tether.youngs_modulus_Pa * p.tether.area_m2 / L0
    x = p.motor.radius_m + L0 + 0.5 * p.payload.length_m
    stretch = p.payload.mass_kg * kappa * x / k            # first order; x changes by 1e-4 relative
    assert r["axial_P1"].values[0] == pytest.approx(stretch, rel=1e-3)
    assert r["tension_max"].values[0] == pytest.approx(k * r["axial_P1"].values[0], rel=1e-9)


# ---------------------------------------------------------------------------------------------------
# modes against lumped-chain eigenvalues
# ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["massless_axial", "massless_flexible"])
def test_massless_axial_modes(model):
    """Free space: symmetric mode sqrt(k/M_P) (m_hub,eff = ∞) from a length-command step, antisymmetric
    sqrt(k(1/M_P + 2/m_hub)) (m_hub,eff = m_hub/2) from a rotor kick; both within 0.5 % (measured 0.03 %)."""
    p = free_space()
    k = p.tether.youngs_modulus_Pa * p.tether.area_m2 / L0
    M, m_hub = p.payload.mass_kg, p.motor.mass_kg
    scene = build(model, p, length_command=lambda t: L0 if t < 0.25 else L0 - 10.0)
    st = run_exudyn(scene, 400.0, 0.5)
    x = np.linalg.norm(st.position["payload1"] - st.position["rotor"], axis=1)
    w = zero_crossing_frequency(st.t[2:], x[2:])
    assert w == pytest.approx(math.sqrt(k / M), rel=5e-3)

    scene = build(model, p)
    axis = scene.initial_frame.rotation[:, 0]
    st = run_exudyn(scene, 400.0, 0.5, before=lambda s: add_initial_velocity(s, "rotor", velocity=0.01 * axis))
    x1 = np.linalg.norm(st.position["payload1"] - st.position["rotor"], axis=1)
    w = zero_crossing_frequency(st.t, x1)
    print(f"{model}: antisymmetric {w:.6f} vs {math.sqrt(k * (1 / M + 2 / m_hub)):.6f} rad/s")
    assert w == pytest.approx(math.sqrt(k * (1 / M + 2 / m_hub)), rel=5e-3)


@pytest.mark.parametrize("model", ["discrete_axial", "discrete_flexible"])
def test_discrete_axial_modes_match_the_lumped_chain(model):
    """Free space, N = 5: the lowest symmetric (command step) and antisymmetric (rotor kick) axial modes,
    isolated by projecting the motion on the numpy chain's mode shapes, within 0.5 % (measured < 0.1 %)."""
    p = free_space()
    masses, stiffness = lumped_chain(p)
    w_true, shapes = chain_modes(masses, stiffness)
    names = ["payload2", *[f"m{i}" for i in range(10, 5, -1)], "rotor", *[f"m{i}" for i in range(1, 6)], "payload1"]

    def modal_frequency(st, mode):
        axis = st.rotation["rotor"][0][:, 0]
        x = np.stack([st.position[n] @ axis for n in names], axis=1)
        amplitude = (x - x[0]) @ (masses * shapes[:, mode])
        return zero_crossing_frequency(st.t, amplitude)

    # Stretching modes move the payloads apart (shape[0] = −shape[−1], hub at rest); in the others the
    # hub swings against both payloads (shape[0] = shape[−1]). Mode 0 is the rigid translation.
    kinds = np.sign(shapes[0] * shapes[-1])
    symmetric = next(j for j in range(1, len(w_true)) if kinds[j] < 0)
    antisymmetric = next(j for j in range(1, len(w_true)) if kinds[j] > 0)
    scene = build(model, p, length_command=lambda t: L0 if t < 0.25 else L0 - 10.0)
    h = scene.default_max_step_s
    st = run_exudyn(scene, 300.0, h)
    w = modal_frequency(st, symmetric)
    print(f"{model}: symmetric {w:.6f} vs chain {w_true[symmetric]:.6f} rad/s")
    assert w == pytest.approx(w_true[symmetric], rel=5e-3)

    scene = build(model, p)
    axis = scene.initial_frame.rotation[:, 0]
    st = run_exudyn(scene, 300.0, h, before=lambda s: add_initial_velocity(s, "rotor", velocity=0.01 * axis))
    w = modal_frequency(st, antisymmetric)
    print(f"{model}: antisymmetric {w:.6f} vs chain {w_true[antisymmetric]:.6f} rad/s")
    assert w == pytest.approx(w_true[antisymmetric], rel=5e-3)


def test_massless_torsional_mode():
    """Free space: opposite twist rates on the payloads excite the mode with the rotor at rest,
    sqrt(k_t/I_eff), k_t = G·J/L0, I_eff = the payload's axial inertia ½ M r²; within 0.5 % (measured 0.03 %)."""
    p = free_space()
    scene = build("massless_axial_torsional", p)

    def kick(s):
        add_initial_velocity(s, "payload1", omega_local=[1e-4, 0, 0])
        add_initial_velocity(s, "payload2", omega_local=[-1e-4, 0, 0])
    st = run_exudyn(scene, 16000.0, 1.0, every=5, before=kick)
    rel = np.einsum("nji,njk->nik", st.rotation["rotor"], st.rotation["payload1"])
    twist = np.arctan2(rel[:, 2, 1], rel[:, 1, 1])
    t = p.tether
    k_t = t.shear_modulus_Pa * 0.5 * math.pi * (t.outer_radius_m**4 - t.inner_radius_m**4) / L0
    I_eff = 0.5 * p.payload.mass_kg * p.payload.radius_m**2
    w = zero_crossing_frequency(st.t, twist)
    print(f"torsion {w:.7f} vs {math.sqrt(k_t / I_eff):.7f} rad/s")
    assert w == pytest.approx(math.sqrt(k_t / I_eff), rel=5e-3)
    assert np.abs(st.omega_local["payload1"][:, 1:]).max() < 1e-12      # no tilt is excited


# ---------------------------------------------------------------------------------------------------
# energy and angular momentum
# ---------------------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("model", FLEXIBLE)
def test_energy_audit_closes_over_four_orbits(model):
    """Default parameters (damping, motor torque), Tn = 4.01: E_kin + E_grav + E_elastic − W_motor − W_reel
    + E_dissipated constant to 1e-6 of the spin kinetic energy (0.7–1.3e8 J; measured ≤ 11 J, i.e.
    ≤ 1.6e-7; relative to the total kinetic energy ≈ 3–4e11 J that is ≤ 4e-11)."""
    scene = build(model, Parameters())
    r = simulate(scene, 4.01)
    E = audit(r)
    drift = np.abs(E - E[0]).max()
    print(f"{model}: audit drift {drift:.3g} J, dissipated {float(r['E_dissipated'][-1]):.4g} J, "
          f"spin KE {spin_kinetic_energy(r, scene):.4g} J, peak stress {r.ds.attrs['stress_peak_Pa']:.4g} Pa")
    assert drift <= 1e-6 * spin_kinetic_energy(r, scene)
    assert drift <= 1e-6 * float(r["E_kin"][0])
    assert float(r["E_dissipated"][-1]) > 0.0
    assert r.ds.attrs["stress_peak_Pa"] == pytest.approx(float(r["stress_max"].max()))


@pytest.mark.parametrize("model", FLEXIBLE)
def test_undamped_torque_free_conserves_energy_and_angular_momentum(model):
    """No damping, no torque, Tn = 0.3 on the orbit: energy to 1e-7 of the spin kinetic energy (≈7e7 J;
    that is 4e-11 of the total energy) and the angular momentum about the Earth's centre to 1e-12 relative."""
    p = Parameters()
    p.tether.damping_ratio = 0.0
    p.motor.torque_Nm = 0.0
    scene = build(model, p)
    r = simulate(scene, 0.3)
    E = (r["E_kin"] + r["E_grav"] + r["E_elastic"]).values
    assert np.all(r["E_dissipated"].values == 0.0)
    H = r["H"].values
    dE, dH = np.abs(E - E[0]).max(), np.linalg.norm(H - H[0], axis=1).max()
    spin = spin_kinetic_energy(r, scene)
    print(f"{model}: |ΔE| {dE:.3g} J (spin KE {spin:.3g} J), |ΔH|/|H| {dH / np.linalg.norm(H[0]):.2e}")
    assert dE <= 1e-7 * spin
    assert dH <= 1e-12 * np.linalg.norm(H[0])


# ---------------------------------------------------------------------------------------------------
# convergence and limits
# ---------------------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("model", ["discrete_flexible", "massless_axial"])
def test_step_halving(model):
    """Tn = 4.01 at the default step and at half of it: ψ within 5e-5 rad and axial_P1 within 1 cm, the
    stated accuracy of the default step (RK44: the default step's own error is 16/15 of the change;
    measured 3.5e-6 rad / 1.2 mm for discrete_flexible, 2.0e-5 rad / 4.1 mm for massless_axial, whose
    axial oscillation of ≈ 3 m is stepped at ω·h = 0.4)."""
    a = simulate(build(model, Parameters()), 4.01)
    step = a.ds.attrs["step_s"]
    b = simulate(build(model, Parameters()), 4.01, max_step_s=0.5 * step)
    assert b.ds.attrs["step_s"] <= 0.5 * step + 1e-12
    d_psi = np.abs(a["psi"].values - b["psi"].values).max()
    d_axial = np.abs(a["axial_P1"].values - b["axial_P1"].values).max()
    print(f"{model}: step {step:.3f} s, |Δψ| {d_psi:.2e} rad, |Δaxial_P1| {d_axial:.2e} m")
    assert d_psi < 5e-5
    assert d_axial < 1e-2


@pytest.mark.slow
def test_stiff_limit_approaches_rigid_mmet():
    """discrete_axial (N = 1) with E × 1e3 vs rigid_mmet over Tn = 4.01: ψ agrees to 2e-4 rad (the
    tether stretch, 1e-3 of the normal one, and the rotor's numerical inertia are what remain)."""
    p = Parameters()
    p.discretisation.points_per_subspan = 1
    rigid = simulate(build("rigid_mmet", p), 4.01)
    p.tether.youngs_modulus_Pa *= 1e3
    stiff = simulate(build("discrete_axial", p), 4.01)
    psi = np.interp(rigid.t, stiff.t, stiff["psi"].values)
    d = np.abs(psi - rigid["psi"].values).max()
    print(f"stiff limit: max |Δψ| = {d:.3e} rad over Tn = 4.01 (ψ spans {np.ptp(rigid['psi'].values):.3g} rad)")
    assert d < 2e-4


@pytest.mark.slow
def test_light_tether_limit_approaches_massless():
    """discrete_axial with the tube density × ε vs massless_axial over Tn = 0.5: the differences in ψ and
    axial_P1 shrink ∝ ε (ε = 1e-1 → 1e-2, ratio within 2× of 10)."""
    base = simulate(build("massless_axial", Parameters()), 0.5)
    diffs = []
    for eps in (1e-1, 1e-2):
        p = Parameters()
        p.discretisation.points_per_subspan = 1
        p.tether.density_kg_m3 *= eps
        r = simulate(build("discrete_axial", p), 0.5)
        diffs.append((np.abs(r["psi"].values - base["psi"].values).max(),
                      np.abs(r["axial_P1"].values - base["axial_P1"].values).max()))
    print("light limit (Δψ, Δaxial_P1):", diffs)
    for coarse, fine in zip(diffs[0], diffs[1]):
        assert 5.0 < coarse / fine < 20.0


# ---------------------------------------------------------------------------------------------------
# the length command, slack, stress
# ---------------------------------------------------------------------------------------------------
def test_length_command_ramp_and_reel_work():
    """A smooth 500 m reel-in over 600 s (peak 2.6 m/s): L_cmd follows the function, the stretched length
    follows the command, the reel puts energy in, and the audit E_kin + E_grav + E_elastic − W_motor −
    W_reel + E_dissipated closes to RK44's truncation error: ≤ 5e-4 of the reel work at the default step
    (measured 2.8e-4: the phase error of the axial oscillation the reel excites), ≥ 8× less at half the
    step (4th order; measured 16×)."""
    def reel(t):
        return L0 - 500.0 * (0.5 - 0.5 * math.cos(math.pi * min(t, 600.0) / 600.0))
    errors = []
    for factor in (1.0, 0.5):
        scene = build("massless_flexible", Parameters(), length_command=reel)
        r = simulate(scene, 0.1, max_step_s=factor * scene.default_max_step_s)
        assert np.allclose(r["L_cmd"].values, [reel(x) for x in r.t], rtol=0, atol=1e-6)
        assert np.allclose(r["L1"].values, r["L_cmd"].values + r["axial_P1"].values, rtol=0, atol=1e-6)
        assert 0.0 < r["axial_P1"].values.min() and r["axial_P1"].values.max() < 15.0
        W = float(r["W_reel"][-1])
        assert W > 1e6                                      # reeling in under tension puts energy in
        errors.append(np.abs(audit(r) - audit(r)[0]).max() / W)
    print(f"reel audit / W_reel: {errors[0]:.2e} (default step), {errors[1]:.2e} (half step)")
    assert errors[0] < 5e-4
    assert errors[0] / errors[1] > 8.0


def test_zero_order_hold_command_audit():
    """Set-point jumps (a zero-order hold, 1 m every 20 s): the reel's work includes the instant change of
    elastic energy at each jump, so the audit closes as without a command (measured 12 J for 94 kJ of reel
    work; bound 3e-7 of the spin kinetic energy, 39 J)."""
    def hold(t):
        return L0 - 1.0 * math.floor(t / 20.0)
    scene = build("discrete_flexible", Parameters(), length_command=hold)
    r = simulate(scene, 0.05)
    assert np.allclose(r["L_cmd"].values, [hold(x) for x in r.t], atol=1e-9)
    E = audit(r)
    print(f"ZOH audit {np.abs(E - E[0]).max():.3g} J, W_reel {float(r['W_reel'][-1]):.4g} J")
    assert np.abs(E - E[0]).max() < 3e-7 * spin_kinetic_energy(r, scene)


def test_set_length_command_from_a_controller_hook():
    """A zero-order-hold controller calling scene.set_length_command every 10 s (the lead's API)."""
    scene = build("discrete_flexible", Parameters())
    assert isinstance(scene.length_command, LengthCommand)
    calls = []

    def controller(mbs, t_s, t_end_s):
        now = scene.length_command.state_time
        assert now == t_s                 # the simulation advanced the command's clock before any hook ran
        if not calls or now - calls[-1] >= 10.0 - 1e-9:
            calls.append(now)
            scene.set_length_command(L0 - 0.5 * len(calls))
    scene.add_hook("test_controller", controller)
    r = simulate(scene, 0.05)
    held = [L0 - 0.5 * (1 + np.searchsorted(calls, x + 1e-9, side="right") - 1) for x in r.t]
    assert np.allclose(r["L_cmd"].values, held, atol=1e-9)
    with pytest.raises(Exception):
        build("rigid_mmet").set_length_command(L0)


def test_axial_springs_are_native_at_the_nominal_command_and_symbolic_once_it_moves():
    """At L_cmd = L0 with zero rate the symbolic axial law k·(ΔL + f(L0 − L_cmd)) + c·(L̇ − f·rate) is the
    native k·ΔL + c·L̇ in the same floating-point operations, so the springs start native (docs/model.md
    §7.8): a run forced onto the user functions (the command moved and set back at t = 0) equals the
    default run bit for bit; a command that moves puts every spring on its user function."""
    def user_functions(scene):
        mbs = scene.mbs
        items = [mbs.GetObject(i) for i in range(mbs.systemData.NumberOfObjects())]
        springs = [o for o in items if o["objectType"] == "ConnectorSpringDamper"]
        return [o["springForceUserFunction"] not in (0, None) for o in springs]
    native = build("discrete_flexible", Parameters())
    assert not any(user_functions(native))
    forced = build("discrete_flexible", Parameters())
    forced.set_length_command(L0 + 1.0)
    assert all(user_functions(forced))
    forced.set_length_command(L0)
    a, b = simulate(native, 0.05), simulate(forced, 0.05)
    for name in ("psi", "axial_P1", "axial_P2", "pendular_xy_P1", "E_elastic", "E_dissipated"):
        assert np.array_equal(a[name].values, b[name].values), name
    p = Parameters()
    p.tether.tension_only = True                 # the switch is in the user function: symbolic from the start
    assert all(user_functions(build("discrete_flexible", p)))


def test_slack_episode_gives_zero_tension_and_recovers():
    """tension_only: L_cmd stepped up by 300 m (far beyond the 11 m spin stretch) at t = 200 s: every
    segment goes slack (tension exactly 0) while the payload coasts out, then the tether snaps taut and
    carries tension again; the run completes."""
    p = Parameters()
    p.tether.tension_only = True
    scene = build("massless_axial", p, length_command=lambda t: L0 if t < 200.0 else L0 + 300.0)
    r = simulate(scene, 0.6)
    T = r["tension_max"].values
    t = r.t
    slack = (t > 220.0) & (r["axial_P1"].values < 0) & (r["axial_P2"].values < 0)
    assert slack.sum() >= 3
    assert np.all(T[slack] == 0.0)
    assert T[t < 190.0].min() > 1000.0
    assert T[-20:].max() > 500.0                          # taut again
    assert r.ds.attrs["status"] == "complete"


def test_stress_warning_once_and_in_attrs():
    """Above the tensile strength: one RuntimeWarning per run, and the message in the results' attrs."""
    p = Parameters()
    p.tether.tensile_strength_Pa = 1e6                      # the initial stress is ≈ 2.5e7 Pa
    scene = build("massless_flexible", p)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(scene, 0.05)
    ours = [w for w in caught if "tensile strength" in str(w.message)]
    assert len(ours) == 1
    assert "exceeds the tensile strength" in r.ds.attrs["stress_warning"]
    assert r.ds.attrs["stress_peak_Pa"] == pytest.approx(float(r["stress_max"].max()))


def test_stator_mode_conserves_angular_momentum():
    """Motor reacted by the stator (docs/model.md): the torque is internal, so H about the Earth's centre is
    conserved (damping on) to 1e-12 relative over Tn = 0.2, and the stator counter-rotates."""
    p = Parameters()
    p.motor.reaction = "stator"
    r = simulate(build("massless_flexible", p), 0.2)
    H = r["H"].values
    assert np.linalg.norm(H - H[0], axis=1).max() <= 1e-12 * np.linalg.norm(H[0])
    E = audit(r)
    assert np.abs(E - E[0]).max() < 1e-6 * float(r["E_kin"][0])


@pytest.mark.slow
def test_default_discrete_flexible_four_orbits_reports_peak_stress():
    """The default discrete_flexible run over Tn = 4.01 completes; the peak stress is reported (≈ 7e7 Pa,
    far below the strength, so no warning)."""
    r = simulate(build("discrete_flexible", Parameters()), 4.01)
    assert r.ds.attrs["status"] == "complete"
    peak = r.ds.attrs["stress_peak_Pa"]
    assert 1e7 < peak < Parameters().tether.tensile_strength_Pa
    assert "stress_warning" not in r.ds.attrs


def test_checkpoint_resume_is_bit_identical(tmp_path):
    """Checkpoint/resume (simulation.Checkpoint) carries the tether's own state (length command history,
    integrated E_dissipated, W_reel, W_motor): the resumed run equals the uninterrupted one bit for bit."""
    from mmet_mb.simulation import Checkpoint

    def reel(t):
        return L0 - 0.5 * max(0.0, t - 300.0)
    names = ("psi", "axial_P1", "L_cmd", "E_dissipated", "W_reel", "W_motor", "E_elastic", "body_position")
    reference = simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25)
    path = tmp_path / "run.checkpoint"
    simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25,
             checkpoint=Checkpoint(str(path), 0.1))
    resumed = simulate(build("massless_flexible", Parameters(), length_command=reel), 0.25, resume=str(path))
    assert np.array_equal(reference.t, resumed.t)
    for name in names:
        assert np.array_equal(reference[name].values, resumed[name].values), name
