"""Validation consistent with the builders (issue 13, docs/model.md §2.6): what validation accepts builds
and runs, and the physically meaningless combinations are refused in one line before any work."""

import math

import numpy as np
import pytest

from mmet_mb import Parameters, ParameterError, build, simulate
from mmet_mb.builders.tether.checks import MAX_STATIC_STRAIN, static_strain
from mmet_mb.cli import main
from mmet_mb.parameters import set_parameter
from mmet_mb.simulation import plan_time_grid
from mmet_mb.validation import MIN_STEP_S


def _run_a_few_steps(model, p, steps=3):
    scene = build(model, p)
    simulate(scene, steps * plan_time_grid(scene, 1.0).step_s / p.orbit.period_s, progress=False)


def _cli_error(capsys, tmp_path, *argv):
    """The CLI's stderr for a run that must fail with exit 2 and one line, writing nothing."""
    assert main(["run", "--no-progress", "--orbits", "0.01", "--out", str(tmp_path / "x.nc"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("mmet-mb: error:") and "Traceback" not in err
    assert not list(tmp_path.glob("*.nc"))
    return err


def _spin_load_per_metre(p: Parameters) -> float:
    """κ = Ω² + μ/R³(3cos²ψ0cos²α0 − 1) at t = 0 (docs/model.md §7.7), from the Kepler orbit at perigee
    passage: θ̇ = h/r² with h = sqrt(μ a (1 − e²)), Ω = θ̇ + ratio·n."""
    o = p.orbit
    r = o.perigee_radius_m
    theta_dot = math.sqrt(o.mu * o.semi_major_axis_m * (1 - o.eccentricity**2)) / r**2
    spin = theta_dot + p.initial.spin_rate_ratio * o.mean_motion
    return spin**2 + o.mu / r**3 * (3 * math.cos(p.initial.psi_rad)**2 * math.cos(p.initial.alpha_rad)**2 - 1)


def _soft_limit_massless_Pa(p: Parameters) -> float:
    """Smallest E holding a massless sub-span at strain 1: s = κ m x0/(k − κ m) = L0 with k = EA/L0, so
    EA/L0 = κ m (x0 + L0)/L0, i.e. E = κ m (x0 + L0)/A; x0 = r_M + L0 + h_P/2 (payload centre)."""
    t = p.tether
    x0 = p.motor.radius_m + t.length_m + 0.5 * p.payload.length_m
    return _spin_load_per_metre(p) * p.payload.mass_kg * (x0 + t.length_m) / t.area_m2


def test_static_strain_of_one_massless_subspan_is_the_spring_formula():
    """s = κ m x0/(k − κ m) (a mass on a spring spinning at Ω² = κ); no balance for κ m ≥ k."""
    kappa, m, x0, k, L = 2.6e-5, 1000.0, 50003.0, 133.1, 5e4
    assert static_strain(kappa, [m], [x0], [k], [L])[0] == pytest.approx(kappa * m * x0 / (k - kappa * m) / L,
                                                                          rel=1e-12)
    assert math.isinf(static_strain(kappa, [m], [x0], [kappa * m * 0.999], [L])[0])


def test_static_strain_of_a_chain_is_the_fixed_point_of_the_tensions():
    """Three masses on three springs: the linear solve against a plain iteration of T_i = κ Σ_{j≥i} m_j x_j,
    s_i = T_i/k_i, x_j = x0_j + Σ_{i≤j} s_i (converged to round-off, hence 1e-10)."""
    kappa, m = 1e-2, np.array([2.0, 3.0, 5.0])
    k, ell = np.array([40.0, 30.0, 20.0]), np.array([1.0, 1.5, 2.0])
    x0 = 0.5 + np.cumsum(ell)
    s = np.zeros(3)
    for _ in range(2000):
        x = x0 + np.cumsum(s)
        s = np.cumsum((kappa * m * x)[::-1])[::-1] / k
    assert static_strain(kappa, m, x0, k, ell) == pytest.approx(s / ell, rel=1e-10)


def test_soft_tether_massless_axial_refused_with_the_analytic_limit(capsys, tmp_path):
    """Issue 13: --set tether.youngs_modulus_Pa=1e3 on massless_axial was accepted, then a LinAlgError in the
    builder. Now one line naming the parameter and the smallest E that holds: the analytic limit (its
    bracketing root to 1e-12 in log E, the printed 4 digits, hence 1e-3)."""
    err = _cli_error(capsys, tmp_path, "--model", "massless_axial", "--set", "tether.youngs_modulus_Pa=1e3")
    assert "tether.youngs_modulus_Pa = 1000 Pa is too soft" in err and "no static balance exists" in err
    needed = float(err.rsplit("E ≥ ", 1)[1].split(" Pa")[0])
    assert needed == pytest.approx(_soft_limit_massless_Pa(Parameters()), rel=1e-3)


def test_soft_tether_limit_is_where_the_build_starts_to_work():
    """Just above the limit (×1.01) massless_axial builds and runs; just below (×0.99) it is refused."""
    limit = _soft_limit_massless_Pa(Parameters())
    p = Parameters()
    set_parameter(p, "tether.youngs_modulus_Pa", 1.01 * limit)
    _run_a_few_steps("massless_axial", p)
    set_parameter(p, "tether.youngs_modulus_Pa", 0.99 * limit)
    with pytest.raises(ParameterError, match=rf"static strain of 1\.0\d* \(the static strain must be at most {MAX_STATIC_STRAIN:g}\)"):
        build("massless_axial", p)


def test_zero_density_in_a_model_with_mass_points(capsys, tmp_path):
    """Issue 13: --set tether.density_kg_m3=0 on discrete_axial was a ZeroDivisionError in the builder. Now
    one line; the models without tube mass points (massless_*) and rigid_mmet (a massless tube) still run."""
    err = _cli_error(capsys, tmp_path, "--model", "discrete_axial", "--set", "tether.density_kg_m3=0")
    assert "tether.density_kg_m3 = 0.0 kg/m^3" in err and "allowed range (0, inf)" in err
    p = Parameters()
    p.tether.density_kg_m3 = 2.225073858507e-311   # points of 1e-318 kg: NaN modes (fuzz, seed 3)
    with pytest.raises(ParameterError, match=r"gives the mass points of discrete_axial .* \(at least 1e-06 kg each\): "
                                             r"allowed range ≥ 2.04e-06 kg/m\^3"):   # 1e-6 kg / (A·L0/6)
        build("discrete_axial", p)
    for model in ("massless_axial", "rigid_mmet"):
        p = Parameters()
        p.tether.density_kg_m3 = 0.0
        _run_a_few_steps(model, p)


@pytest.mark.parametrize("mass", ["1e300", "1e-30"])
def test_degenerate_payload_mass_on_the_command_line(capsys, tmp_path, mass):
    """Issue 13: payload.mass_kg = 1e300 / 1e-30 gave Exudyn's gravity-connector message and numpy overflow
    warnings; now one line with the allowed range (docs/model.md §2.6)."""
    err = _cli_error(capsys, tmp_path, "--model", "rigid_mmet", "--set", f"payload.mass_kg={mass}")
    assert "payload.mass_kg" in err and "allowed range [1e-06, 1e+20] kg" in err


def test_a_step_too_small_to_finish_is_refused():
    """A user step or a model's fastest mode that gives a step below 1 ms is refused, naming it."""
    p = Parameters()
    with pytest.raises(ParameterError, match=r"^solver.max_step_s = 1e-06 s is outside the allowed range \[0.001, inf\) s "
                                             r"\(7.95e\+09 steps per orbit\)"):
        p.solver.max_step_s = 1e-6
        build("rigid_mmet", p)
    p = Parameters()
    p.payload.mass_kg = 1e-5      # axial mode sqrt(k/m) = 3.6e3 rad/s: step 0.8·2.8/ω = 6.1e-4 s
    with pytest.raises(ParameterError, match=r"set by the axial mode at 3.6\de\+03 rad/s \(tether.youngs_modulus_Pa"):
        build("massless_axial", p)
    assert MIN_STEP_S == 1e-3


def test_bodies_larger_than_the_clearance_are_refused():
    """A motor 1e75 m long overflowed the inertias; no body may be larger than the perigee's height above
    the re-entry floor (6.89e6 − 6.471e6 = 4.19e5 m with the defaults)."""
    p = Parameters()
    with pytest.raises(ParameterError, match=r"^motor.length_m = 1e\+75 m .* allowed range \[0.001, 419000\] m$"):
        set_parameter(p, "motor.length_m", 1e75)
    with pytest.raises(ParameterError, match=r"^payload.radius_m = 1e-300 m is outside the allowed range \[0.001, "):
        set_parameter(Parameters(), "payload.radius_m", 1e-300)
    with pytest.raises(ParameterError, match=r"^tether.length_m = 0.5 m is outside the allowed range \[1, "):
        set_parameter(Parameters(), "tether.length_m", 0.5)


def test_fuzz_findings_are_one_line_errors():
    """What the fuzzing found (docs/model.md §2.6): control.kappa = 1.8e303 overflowed the tracking
    reference (now at most 1e3); a TOML key or section holding a newline broke the one-line message."""
    with pytest.raises(ParameterError, match=r"^control.kappa = 1.835e\+303 is outside the allowed range \[0, 1000\]$"):
        set_parameter(Parameters(), "control.kappa", 1.835e303)
    for text in ('[control]\n"\\n" = 1\n', '"\\n" = 1\n', '["a\\tb"]\nx = 1\n'):
        with pytest.raises(ParameterError) as err:
            Parameters.from_toml_string(text)
        assert "\n" not in str(err.value) and "\t" not in str(err.value) and "unknown parameter" in str(err.value)


def test_more_fuzz_findings_are_one_line_errors():
    """Found by bench/fuzz_long.py (seed 3): α0 = π/2 left no spin plane (0/0 in the initial frame, NaN
    warnings); μ = 2e301 m³/s² overflowed v² in the builders (the perigee speed must now be below 1 % of
    c); k_root = 5e-324 N m/rad made the rotor's static lead infinite (math domain error)."""
    with pytest.raises(ParameterError, match=r"^initial.alpha_rad = 1.5707963267948966 rad is outside the allowed "
                                             r"range \(-1.5708, 1.5708\)$"):
        set_parameter(Parameters(), "initial.alpha_rad", math.pi / 2)
    with pytest.raises(ParameterError, match=r"^initial.alpha_rad = 1.5707963267948963 rad puts the tether within 1e-06"):
        set_parameter(Parameters(), "initial.alpha_rad", 1.5707963267948963)
    with pytest.raises(ParameterError, match=r"perigee speed of .* m/s: Newtonian gravity needs it below 2.99792e\+06"):
        set_parameter(Parameters(), "orbit.earth_mass_kg", 2.17e301)
    p = Parameters()
    p.tether.root_stiffness_Nm_rad = 5e-324
    with pytest.raises(ParameterError, match=r"^tether.root_stiffness_Nm_rad = 4.94066e-324 N m/rad is too soft"):
        build("discrete_axial", p)
    p.motor.torque_Nm = 0.0               # no torque, no lead: that clamp builds
    _run_a_few_steps("discrete_axial", p)


def test_scale_fuzz_findings_are_one_line_errors():
    """Found by bench/fuzz_long.py (seed 3, third round): an Earth radius of 5.6e-44 m overflowed the gravity
    sets (now at least the reach 2 + 50e3 + 2 m); a perigee of 5.9e20 m put every body on one float (the
    apogee must resolve the smallest body, 1 m, to 1e-3: 1e-3 · 1 / 2.22e-16 = 4.5e12 m)."""
    with pytest.raises(ParameterError, match=r"^orbit.earth_radius_m = 5.64225e-44 m .* allowed range \[50004, inf\) m$"):
        set_parameter(Parameters(), "orbit.earth_radius_m", 5.642249361941998e-44)
    with pytest.raises(ParameterError, match=r"^orbit.perigee_radius_m = 5.90296e\+20 m .* at most 4.5e\+12 m$"):
        set_parameter(Parameters(), "orbit.perigee_radius_m", 5.902958103587057e20)
