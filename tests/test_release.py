"""Payload release (issue 7): the cut, the event time, the free flight, the summary and the CLI.

Truths used here:
* rigid-body kinematics at a perigee release with the tether on the local vertical: each payload moves
  at the orbital velocity ± (inertial spin rate × arm) along the local horizontal;
* an independent two-body conversion written out below in polar (conic) form, without the
  eccentricity vector that mmet_mb.orbit uses, and checked against Vallado Example 2-5 and Curtis
  Example 4.3 with their printed numbers;
* two-body invariants: after the cut each payload's specific energy and angular momentum are constant.
"""

import importlib.util
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from mmet_mb import Parameters, Results, build
from mmet_mb.cli import main
from mmet_mb.errors import ParameterError
from mmet_mb.simulation import current_states
from mmet_mb.figures import plot_release_orbits
from mmet_mb.release import (ReentryWarning, ReleaseAt, ReleaseNotFound, ReleaseWhen, hermite_crossing, in_window,
                             parse_release_when, release_bodies, release_table, simulate_with_release)
from mmet_mb.builders.rigid import payload_arm_m
from png_support import TAB_BLUE, TAB_RED, colour_pixels

TWO_PI = 2 * math.pi


# -- an independent two-body implementation ----------------------------------------------------------
def two_body_elements(r, v, mu):
    """Osculating elements from (r, v), written out in the conic's polar form.

    a from vis-viva; h = r × v; with p = h²/μ and the radial rate ṙ = r·v/r the conic
    r = p/(1 + e cos ν) gives e cos ν = p/r − 1 and e sin ν = h ṙ/μ; i and Ω from h; the argument
    of latitude u from r in the node frame (the true longitude for an equatorial orbit, measured from
    X as mmet_mb does), ω = u − ν.
    """
    r, v = np.asarray(r, float), np.asarray(v, float)
    rn = math.sqrt(r @ r)
    a = 1.0 / (2.0 / rn - (v @ v) / mu)                     # vis-viva
    h = np.cross(r, v)
    hn = math.sqrt(h @ h)
    p = hn * hn / mu
    e_cos, e_sin = p / rn - 1.0, hn * (r @ v) / (rn * mu)
    e = math.hypot(e_cos, e_sin)
    nu = math.atan2(e_sin, e_cos)
    inclination = math.atan2(math.hypot(h[0], h[1]), h[2])
    if math.hypot(h[0], h[1]) > 1e-12 * hn:
        raan = math.atan2(h[0], -h[1])
        u = math.atan2(r[2] / math.sin(inclination), r[0] * math.cos(raan) + r[1] * math.sin(raan))
    else:
        raan, u = 0.0, math.atan2(r[1], r[0])
    return dict(a_m=a, e=e, p=p, h=hn, r_per_m=p / (1 + e), r_apo_m=p / (1 - e), i_rad=inclination,
                raan_rad=raan, argp_rad=u - nu, nu_rad=nu, eps_J_kg=0.5 * (v @ v) - mu / rn)


def angle_close(a, b, tol):
    return abs(math.remainder(a - b, TWO_PI)) <= tol


def test_independent_elements_against_vallado_example_2_5():
    """Vallado, Fundamentals of Astrodynamics and Applications (4th ed.), Example 2-5 (RV2COE):
    r = (6524.834, 6862.875, 6448.296) km, v = (4.901327, 5.533756, −1.976341) km/s, μ = 398600.4418 km³/s²
    → p = 11067.790 km, a = 36127.343 km, e = 0.832853, i = 87.870°, Ω = 227.898°, ω = 53.38°, ν = 92.335°.
    Tolerances: the printed digits (p and a to 1e-6 relative: Vallado rounds μ and r, v; angles ±0.005°)."""
    el = two_body_elements([6524.834e3, 6862.875e3, 6448.296e3], [4901.327, 5533.756, -1976.341], 398600.4418e9)
    assert el["p"] == pytest.approx(11067.790e3, rel=1e-6)
    assert el["a_m"] == pytest.approx(36127.343e3, rel=1e-6)
    assert el["e"] == pytest.approx(0.832853, abs=1e-6)
    for key, printed, tol in (("i_rad", 87.870, 0.001), ("raan_rad", 227.898, 0.001), ("argp_rad", 53.38, 0.005),
                              ("nu_rad", 92.335, 0.001)):
        assert angle_close(el[key], math.radians(printed), math.radians(tol)), (key, math.degrees(el[key]) % 360)


def test_independent_elements_against_curtis_example_4_3():
    """Curtis, Orbital Mechanics for Engineering Students, Example 4.3: r = (−6045, −3490, 2500) km,
    v = (−3.457, 6.618, 2.533) km/s, μ = 398600 km³/s² → h = 58310 km²/s, i = 153.2°, Ω = 255.3°,
    e = 0.1712, ω = 20.07°, θ = 28.45°, r_p = 7284 km, r_a = 10290 km, a = 8788 km (4 printed digits)."""
    el = two_body_elements([-6045e3, -3490e3, 2500e3], [-3457.0, 6618.0, 2533.0], 398600e9)
    assert el["h"] == pytest.approx(58310e6, rel=2e-4)
    assert el["e"] == pytest.approx(0.1712, abs=1e-4)
    assert el["r_per_m"] == pytest.approx(7284e3, rel=2e-4)
    assert el["r_apo_m"] == pytest.approx(10290e3, abs=5e3)
    assert el["a_m"] == pytest.approx(8788e3, rel=2e-4)
    for key, printed, tol in (("i_rad", 153.2, 0.05), ("raan_rad", 255.3, 0.05), ("argp_rad", 20.07, 0.01),
                              ("nu_rad", 28.45, 0.01)):
        assert angle_close(el[key], math.radians(printed), math.radians(tol)), (key, math.degrees(el[key]) % 360)


def assert_draws_both_payload_orbits(png: Path) -> None:
    """The orbits plot holds both payloads' orbits, in their line colours (tab:red, tab:blue). The legend's
    sample line alone gives < 60 such pixels; a whole orbit (~1700 px long) ~900 (measured at perigee)."""
    for name, colour in (("payload1", TAB_RED), ("payload2", TAB_BLUE)):
        assert colour_pixels(png, colour) >= 300, f"{png.name}: no {name} orbit drawn"


# -- (1) perigee release of a rigid dumbbell ---------------------------------------------------------
@pytest.fixture(scope="module")
def perigee_release():
    """dumbbell_mmet released at t = 0: perigee, tether on the local vertical (ψ = 0), one longest new orbit."""
    return simulate_with_release("dumbbell_mmet", Parameters(), release=ReleaseAt(0.0), after_orbits="longest")


def _perigee_state(p: Parameters):
    """Analytic state at t = 0: CoM at perigee on +X moving along +Y; spin ω = θ̇ + ψ̇0 about +Z."""
    o = p.orbit
    v_per = math.sqrt(o.mu * (1 + o.eccentricity) / o.perigee_radius_m)
    omega = v_per / o.perigee_radius_m + p.initial.spin_rate_ratio * o.mean_motion
    return o.perigee_radius_m, v_per, omega, payload_arm_m(p)


def test_perigee_release_velocities_are_orbital_velocity_plus_minus_spin_times_arm():
    """At the cut each payload's velocity = facility velocity ± ω·d along the local horizontal (1e-9 relative)."""
    p = Parameters()
    scene = build("dumbbell_mmet", p)
    bodies = {b.name: b for b in release_bodies(scene, current_states(scene, 0.0))}
    r_p, v_per, omega, d = _perigee_state(p)
    horizontal = np.array([0.0, 1.0, 0.0])
    assert np.allclose(bodies["motor"].velocity, v_per * horizontal, rtol=0, atol=1e-9 * v_per)
    for name, sign in (("payload1", 1.0), ("payload2", -1.0)):
        want = (v_per + sign * omega * d) * horizontal
        assert np.linalg.norm(bodies[name].velocity - want) <= 1e-9 * np.linalg.norm(want), name
        assert np.allclose(bodies[name].position, [r_p + sign * d, 0, 0], rtol=0, atol=1e-9 * r_p)


def test_perigee_release_summary_matches_independent_two_body(perigee_release):
    """Summary elements and Δv equal the independent conversion of the analytic state (1e-9)."""
    s = perigee_release.ds.attrs
    p = Parameters()
    r_p, v_per, omega, d = _perigee_state(p)
    assert s["release_time_s"] == 0.0 and s["release_psi_rad"] == 0.0
    assert s["release_spin_rate_inertial_rad_s"] == pytest.approx(omega, rel=1e-9)
    for name, sign in (("payload1", 1.0), ("payload2", -1.0)):
        want = two_body_elements([r_p + sign * d, 0, 0], [0, v_per + sign * omega * d, 0], p.orbit.mu)
        for key in ("a_m", "e", "r_per_m", "r_apo_m", "eps_J_kg"):
            assert s[f"release_{name}_{key}"] == pytest.approx(want[key], rel=1e-9), (name, key)
        for key in ("i_rad", "argp_rad", "nu_rad"):
            assert angle_close(s[f"release_{name}_{key}"], want[key], 1e-9), (name, key)
        assert s[f"release_{name}_dv_along_m_s"] == pytest.approx(sign * omega * d, rel=1e-9)
        assert abs(s[f"release_{name}_dv_radial_m_s"]) <= 1e-9 * omega * d
        assert s[f"release_{name}_dv_m_s"] == pytest.approx(omega * d, rel=1e-9)
    # Upper payload raised to a higher apogee, lower one dropped; the symmetric facility keeps the orbit.
    assert s["release_payload1_r_apo_m"] > s["release_facility_r_apo_m"] > s["release_payload2_r_apo_m"]
    assert s["release_facility_a_m"] == pytest.approx(p.orbit.semi_major_axis_m, rel=1e-12)
    assert s["release_reentry_bodies"] == ""


def test_release_results_are_continuous(perigee_release):
    """One time axis, strictly increasing, the free flight starting from the release poses."""
    ds = perigee_release.ds
    assert np.all(np.diff(ds["t"].values) > 0) and np.all(np.diff(ds["t_pose"].values) > 0)
    k = int(np.searchsorted(ds["t"].values, ds.attrs["release_time_s"]))
    assert np.isfinite(ds["psi"].values[:k + 1]).all() and np.isnan(ds["psi"].values[k + 1:]).all()
    assert np.isfinite(ds["body_position"].values).all() and np.isfinite(ds["body_quaternion"].values).all()
    # Δt after the cut: one sample interval (no jump in the energies or H at the cut).
    E = ds["E_kin"].values + ds["E_grav"].values
    H = np.linalg.norm(ds["H"].values, axis=1)
    assert abs(E[k + 1] - E[k]) <= 1e-9 * abs(E[k]) and abs(H[k + 1] - H[k]) <= 1e-9 * H[k]
    assert ds.attrs["after_orbits"] == pytest.approx(ds.attrs["release_payload1_period_s"] / ds.attrs["orbital_period_s"])


# -- (2) two-body invariants of the free payloads ------------------------------------------------------
@pytest.mark.parametrize("model", ["dumbbell_mmet", "cylindrical_mmet"])
def test_payload_energy_and_angular_momentum_constant_over_an_orbit(model, perigee_release):
    """After the cut, ε and h of each payload stay constant to ≤ 1e-9 relative over one of its orbits.

    Free flight with RK44 at the default step 4.97 s (≤ 5 s, dividing the 19.88 s sample interval).
    Measured over each payload's own orbit: ε drifts 7.7e-12 (payload 1) and 4.5e-12 (payload 2), h 1.5e-13
    and 2.3e-13, the same for cylindrical payloads (rigid bodies with gravity points). At 2.49 s: ε 5.0e-13
    (15× less: 4th order, checked below); at 9.94 s it would be 1.3e-10, so 5 s leaves a margin of 100.
    """
    r = perigee_release if model == "dumbbell_mmet" else simulate_with_release(
        model, Parameters(), release=ReleaseAt(0.0), after_orbits="longest")
    ds = r.ds
    assert ds.attrs["after_step_s"] <= 5.0
    t_rel = ds.attrs["release_time_s"]
    t = ds["t"].values
    for name in ("payload1", "payload2"):
        period = ds.attrs[f"release_{name}_period_s"]
        after = (t >= t_rel) & (t <= t_rel + period + 1e-6)
        assert t[after][-1] - t_rel >= period - ds.attrs["after_sample_interval_s"]   # a whole orbit covered
        for var in ("eps", "h"):
            x = ds[f"{var}_{name}"].values[after]
            assert np.max(np.abs(x / x[0] - 1.0)) <= 1e-9, (model, name, var)


def test_free_flight_step_convergence():
    """Halving the free-flight step cuts the energy drift by ≈ 2⁴ (RK44 in its asymptotic range)."""
    drifts = []
    for step in (5.0, 2.5):
        ds = simulate_with_release("dumbbell_mmet", Parameters(), release=ReleaseAt(0.0), after_orbits=1.0,
                                   after_max_step_s=step).ds
        x = ds["eps_payload2"].values[ds["t"].values >= 0.0]
        drifts.append(np.max(np.abs(x / x[0] - 1.0)))
    assert drifts[0] <= 1e-10 and drifts[1] < drifts[0] / 8


# -- (3) the condition-based event time ----------------------------------------------------------------
@pytest.fixture(scope="module")
def condition_release():
    return simulate_with_release("dumbbell_mmet", Parameters(), orbits=3.0,
                                 release=ReleaseWhen(psi=0.0, theta_window=(-math.pi / 2, math.pi / 2), pick="nearest"),
                                 after_orbits=0.1)


def test_event_time_hits_the_crossing(condition_release):
    """ψ(t*) = 0 mod 2π to 1e-9 rad, ≪ ψ̇·Δt_sample = 0.082 rad: the Hermite estimate alone is measured at
    6.9e-10 rad (1.7e-7 s), below the refinement tolerance, so no refinement step is taken here."""
    s = condition_release.ds.attrs
    step_per_sample = abs(s["release_psi_dot_rad_s"]) * s["sample_interval_s"]
    assert step_per_sample > 0.05
    assert abs(s["release_psi_residual_rad"]) <= 1e-9
    assert abs(s["release_hermite_residual_rad"]) <= 1e-6 * step_per_sample   # before any refinement
    assert s["release_sample_interval_start_s"] < s["release_time_s"] <= s["release_sample_interval_end_s"]
    assert in_window(s["release_theta_rad"], (-math.pi / 2, math.pi / 2)) and s["release_theta_in_window"] == 1
    # The grid: the last pre-release interval is partial and ends at t*.
    t = condition_release.t
    k = int(np.searchsorted(t, s["release_time_s"]))
    assert t[k] == s["release_time_s"] and 0 < t[k] - t[k - 1] < s["sample_interval_s"]
    # The tether is on the local vertical at t*: payload Δv purely along-track, ±ω·d (rigid kinematics).
    d = payload_arm_m(Parameters())
    for name, sign in (("payload1", 1.0), ("payload2", -1.0)):
        assert s[f"release_{name}_dv_along_m_s"] == pytest.approx(sign * s["release_spin_rate_inertial_rad_s"] * d,
                                                                   rel=1e-8)
        assert abs(s[f"release_{name}_dv_radial_m_s"]) <= 1e-7 * s[f"release_{name}_dv_m_s"]


def test_event_with_refinement_and_resume_is_exact():
    """A later event: phase B resumes from a phase-A checkpoint (bit-identical to a run from t = 0); a too
    strict tolerance forces the secant refinement, which drives the residual to round-off."""
    T = Parameters().orbit.period_s
    condition = ReleaseWhen(psi=0.0, theta_window=(-1.0, 1.0), payload=2, not_before_s=1.5 * T)
    runs = [simulate_with_release("dumbbell_mmet", Parameters(), orbits=4.0, release=condition, after_orbits=0.05,
                                  restart_every_orbits=every, psi_tolerance_rad=1e-13) for every in (1.0, None)]
    a, b = (r.ds for r in runs)
    assert a.attrs["release_resumed_from_s"] > 0.0 and b.attrs["release_resumed_from_s"] == 0.0
    assert a.attrs["release_time_s"] == b.attrs["release_time_s"]
    assert np.array_equal(a["body_position"].values, b["body_position"].values)
    assert a.attrs["release_refined"] == 1 and abs(a.attrs["release_psi_residual_rad"]) < 1e-12
    # payload = 2: payload 2 at the top means ψ of payload 1 = π.
    assert abs(abs(a.attrs["release_psi_rad"]) - math.pi) < 1e-12
    assert a.attrs["release_time_s"] >= 1.5 * T


def test_condition_not_met_is_a_clear_error():
    with pytest.raises(ReleaseNotFound, match="not met within Tn = 0.1"):
        simulate_with_release("dumbbell_mmet", Parameters(), orbits=0.1,
                              release=ReleaseWhen(psi=0.0, theta_window=(3.0, 3.1)))
    with pytest.raises(ParameterError, match="no tether"):
        simulate_with_release("point_mass", Parameters(), orbits=1.0, release=ReleaseWhen())


def test_hermite_crossing_is_exact_for_a_cubic():
    """The Hermite interpolant reproduces a cubic, so its crossing is the cubic's root."""
    f = lambda x: 0.3 + 2.0 * x - 4.0 * x**2 + x**3      # noqa: E731
    df = lambda x: 2.0 - 8.0 * x + 3.0 * x**2           # noqa: E731
    dt = 0.5                                             # interval [1.0, 1.5] in x; f(1) = −0.7, f(1.5) = −2.325
    s = hermite_crossing(f(1.0), f(1.5), df(1.0), df(1.5), dt, level=-1.5)
    assert f(1.0 + s * dt) == pytest.approx(-1.5, abs=1e-12)


def test_parse_release_when():
    c = parse_release_when("psi=0,theta=-0.2:0.2")
    assert c == ReleaseWhen(0.0, (-0.2, 0.2), 1, 0.0, "first")
    c = parse_release_when("psi=pi/2, theta=-pi/4:pi/4, payload=2, not_before=100, pick=nearest")
    assert c.psi == pytest.approx(math.pi / 2) and c.theta_window == pytest.approx((-math.pi / 4, math.pi / 4))
    assert (c.payload, c.not_before_s, c.pick) == (2, 100.0, "nearest")
    for bad, message in (("psi=0,theta=0", "window lo:hi"), ("psi=x", "not a number"), ("spin=1", "unknown key"),
                         ("payload=3", "1 or 2"), ("theta=1:0", "high − low"), ("psi", "key=value"),
                         ("pick=best", "first or nearest"), ("psi=__import__('os')", "not a number")):
        with pytest.raises(ParameterError, match=message):
            parse_release_when(bad)


# -- (4) the command line ---------------------------------------------------------------------------------
def test_cli_release_when_prints_table_and_stores_attrs(tmp_path, capsys):
    out = tmp_path / "release.nc"
    assert main(["run", "--model", "dumbbell_mmet", "--orbits", "2", "--out", str(out), "--no-progress",
                 "--release-when", "psi=0,theta=-pi/2:pi/2,pick=nearest", "--after-orbits", "0.3",
                 "--figures", str(tmp_path / "figs")]) == 0
    printed = capsys.readouterr().out
    r = Results.load(out)
    attrs = r.ds.attrs
    assert f"Release at t = {attrs['release_time_s']:.6f} s" in printed and "re-entry check" in printed
    assert attrs["release_kind"] == "condition" and abs(attrs["release_psi_residual_rad"]) <= 1e-9
    for key in ("release_time_s", "release_payload1_a_m", "release_payload2_r_per_m", "release_facility_e",
                "release_payload1_dv_m_s", "release_perigee_floor_m"):
        assert np.isfinite(attrs[key]), key
    assert release_table(r) in printed                      # the stored summary prints the same table
    assert "eps_payload1" in r and r["eps_payload1"].attrs["units"] == "J/kg"
    assert r.orbits[-1] == pytest.approx(attrs["release_orbits"] + 0.3)
    [orbits_png] = (tmp_path / "figs").glob("release_orbits_dumbbell_mmet_*.png")
    assert_draws_both_payload_orbits(orbits_png)


def test_cli_release_at_time_and_bad_input(tmp_path, capsys):
    out = tmp_path / "at.nc"
    assert main(["run", "--model", "cylindrical_mmet", "--out", str(out), "--no-progress",
                 "--release-at-time", "1000", "--after-orbits", "0.1"]) == 0
    assert Results.load(out).ds.attrs["release_time_s"] == pytest.approx(1000.0)
    capsys.readouterr()
    assert main(["run", "--model", "dumbbell_mmet", "--out", str(out), "--release-when", "psi=0,theta=0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mmet-mb: error: --release-when: theta needs a window") and err.count("\n") == 1
    assert main(["run", "--model", "dumbbell_mmet", "--out", str(out), "--release-at-time", "-5"]) == 2
    assert "outside the allowed range" in capsys.readouterr().err
    with pytest.raises(SystemExit) as usage:       # argparse: the two release flags exclude each other
        main(["run", "--model", "dumbbell_mmet", "--release-at-time", "1", "--release-when", "psi=0"])
    assert usage.value.code == 2 and "not allowed with argument" in capsys.readouterr().err


# -- (5) re-entry check -------------------------------------------------------------------------------------
def test_reentry_warning_for_a_low_perigee():
    """Spin 25 n at perigee: the lower payload leaves at 8076 − 1050 m/s and dips below R_E + 100 km."""
    p = Parameters()
    p.initial.spin_rate_ratio = 25.0
    with pytest.warns(ReentryWarning, match="payload2"):
        r = simulate_with_release("dumbbell_mmet", p, release=ReleaseAt(0.0), after_orbits=0.05)
    s = r.ds.attrs
    assert s["release_reentry_bodies"] == "payload2"
    assert s["release_payload2_r_per_m"] < s["release_perigee_floor_m"] < s["release_payload1_r_per_m"]
    assert "RE-ENTRY WARNING" in release_table(r)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate_with_release("dumbbell_mmet", Parameters(), release=ReleaseAt(0.0), after_orbits=0.05)  # no warning


# -- every body flies; the plot; the example ------------------------------------------------------------------
def test_rigid_mmet_release_frees_every_body(tmp_path):
    """rigid_mmet in stator mode: rotor, stator, payloads and all ten tether mass points fly on; H and E
    continue across the cut to round-off (1e-12 relative)."""
    p = Parameters()
    p.motor.reaction = "stator"
    r = simulate_with_release("rigid_mmet", p, release=ReleaseAt(2000.0), after_orbits=0.1)
    ds = r.ds
    assert set(ds["body"].values) == {"rotor", "stator", "payload1", "payload2", *[f"m{i}" for i in range(1, 11)]}
    k = int(np.searchsorted(ds["t"].values, 2000.0))
    H = np.linalg.norm(ds["H"].values, axis=1)
    E = ds["E_kin"].values + ds["E_grav"].values + ds["E_elastic"].values
    assert abs(H[k + 1] / H[k] - 1) < 1e-12 and abs(E[k + 1] / E[k] - 1) < 1e-12
    assert ds["W_motor"].values[-1] == ds["W_motor"].values[k] and ds["E_elastic"].values[-1] == 0.0
    path = plot_release_orbits(r, tmp_path / "orbits.png")
    assert_draws_both_payload_orbits(path)


def test_release_example_runs():
    spec = importlib.util.spec_from_file_location(
        "release_at_perigee", Path(__file__).resolve().parent.parent / "examples" / "release_at_perigee.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    r = module.main()
    s = r.ds.attrs
    # The example's defaults: the ψ = 0 crossing nearest the 5th perigee (Tn 4.5 … 5.5) with |θ| ≤ 0.9 rad.
    assert 4.5 <= s["release_orbits"] <= 5.5 and abs(s["release_theta_rad"]) <= 0.9
    assert abs(s["release_psi_residual_rad"]) <= 1e-9
    assert s["release_payload1_a_m"] > s["release_facility_a_m"] > s["release_payload2_a_m"]
