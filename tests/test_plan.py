"""Mission planning (mmet_mb.plan): targets in, the spin-up and the release that deliver them out.

The achieved orbit is checked against formulas written out here (vis-viva and the angular momentum of
the released payload's state, rigid-body kinematics for its velocity), against the payload's own
free-flight track, and the strength limit against the centripetal load of a spinning string.
Default parameters: a 50 km + 50 km tether on the thesis' 6890 km × e = 0.2 orbit, 1e5 N m motor.
"""

import math
import time

import numpy as np
import pytest

import mmet_mb
from mmet_mb import Parameters
from mmet_mb.cli import main
from mmet_mb.errors import ParameterError
from mmet_mb.plan import PlanInfeasible, parse_target, plan_targets
from mmet_mb.results import Results

TARGET_KM = 12600.0      # needs about 4.4 orbits of spin-up at 1e5 N m (the spin alone gives ~12 300 km)


def payload1_state_at_cut(results):
    """Payload 1's (r, v) at the cut from the stored series (the cut is a sample of t and of t_pose)."""
    t_cut = results.ds.attrs["release_time_s"]
    k = int(np.argmin(np.abs(results.t - t_cut)))
    j = int(np.argmin(np.abs(results["t_pose"].values - t_cut)))
    assert results.t[k] == pytest.approx(t_cut, abs=1e-6) and results["t_pose"].values[j] == pytest.approx(t_cut, abs=1e-6)
    r_c, v_c = results["r_com"].values[k], results["v_com"].values[k]
    r1 = results["body_position"].sel(body="payload1").values[j]
    n_hat = np.cross(r_c, v_c) / np.linalg.norm(np.cross(r_c, v_c))
    theta_dot = np.linalg.norm(np.cross(r_c, v_c)) / (r_c @ r_c)
    return r1, v_c + (float(results["psi_dot"].values[k]) + theta_dot) * np.cross(n_hat, r1 - r_c)


@pytest.fixture(scope="module")
def apogee_plan(tmp_path_factory):
    """One plan through the CLI: payload 1's apogee radius 12 600 km on rigid_mmet (timed)."""
    out = tmp_path_factory.mktemp("plan") / "plan.nc"
    start = time.perf_counter()
    status = main(["plan", "--model", "rigid_mmet", "--target", f"payload1.apogee_km={TARGET_KM}",
                   "--max-orbits", "10", "--out", str(out)])
    return status, Results.load(out), time.perf_counter() - start, out


def test_apogee_plan_meets_the_target_within_0_1_percent(apogee_plan):
    status, results, _, _ = apogee_plan
    a = results.ds.attrs
    assert status == 0 and a["plan_met"] == 1
    assert abs(a["release_payload1_r_apo_m"] / 1e3 - TARGET_KM) <= 1e-3 * TARGET_KM
    assert a["plan_spinup_s"] <= 10 * results.params.orbit.period_s
    assert plan_targets(a) == {"payload1.apogee_km": TARGET_KM}


def test_the_apogee_recomputed_from_the_stored_release_state(apogee_plan):
    """Two-body formulas on payload 1's state at the cut, read from the stored series.

    Position: payload 1's body_position at the release pose sample (the cut is a pose sample). Velocity:
    the rigid body's kinematics, v1 = v_com + (ψ̇ + θ̇) n̂ × (r1 − r_com), θ̇ = |r × v| / r² of the CoM.
    Then a from vis-viva, e from h² = μ a (1 − e²), r_apo = a (1 + e). The tolerance 0.1 % is the task's;
    the agreement with the summary's own elements (1e-6) checks the stored state is the one cut."""
    _, results, _, _ = apogee_plan
    a, mu = results.ds.attrs, results.ds.attrs["release_mu"]
    r1, v1 = payload1_state_at_cut(results)
    r, v = np.linalg.norm(r1), np.linalg.norm(v1)
    semi_major = 1.0 / (2.0 / r - v * v / mu)                       # vis-viva
    h = np.linalg.norm(np.cross(r1, v1))
    e = math.sqrt(1.0 - h * h / (mu * semi_major))
    r_apo = semi_major * (1.0 + e)
    assert r_apo / 1e3 == pytest.approx(TARGET_KM, rel=1e-3)
    assert r_apo == pytest.approx(a["release_payload1_r_apo_m"], rel=1e-6)


def test_the_payload_track_reaches_the_planned_apogee(apogee_plan):
    """The free flight (1 T, past the new apogee) peaks at the planned apogee: sampled every T/100, the
    peak is within ~600 m of the true apogee (r̈ ≈ 0.7 m/s² there, ±40 s), so 0.05 %."""
    _, results, _, _ = apogee_plan
    after = results["t_pose"].values > results.ds.attrs["release_time_s"]
    track = np.linalg.norm(results["body_position"].sel(body="payload1").values[after], axis=1)
    assert track.max() / 1e3 == pytest.approx(TARGET_KM, rel=5e-4)


def test_planning_cost_under_a_minute(apogee_plan):
    """The acceptance bound: under a minute (wall, with the release run and the file) for a target
    needing up to 10 orbits of spin-up; the number of simulations is recorded in the file."""
    _, results, wall_s, _ = apogee_plan
    assert wall_s < 60.0
    assert 3 <= results.ds.attrs["plan_simulations"] <= 40
    print(f"plan: {results.ds.attrs['plan_simulations']} simulations, {wall_s:.1f} s wall")


def test_figures_draw_the_target_orbit(apogee_plan, tmp_path):
    _, _, _, out = apogee_plan
    assert main(["figures", str(out), "--out", str(tmp_path)]) == 0
    names = {p.name.split("_rigid")[0] for p in tmp_path.glob("plan_*.png")}
    assert names == {"plan_orbits", "plan_efficiency"}


def test_two_targets_apogee_and_argument_of_perigee():
    """Apogee and ω together (least squares over the spin-up's duration and start): met within their
    tolerances (0.1 %, 0.5 deg), ω recomputed here from the eccentricity vector, or the closest point."""
    result = mmet_mb.plan(["payload1.apogee_km=12600", "payload1.argp_deg=2"], max_orbits=10)
    a, mu = result.results.ds.attrs, result.results.ds.attrs["release_mu"]
    if not result.met:
        assert "closest" in result.note and set(result.residuals) == {"payload1.apogee_km", "payload1.argp_deg"}
        return
    r1, v1 = payload1_state_at_cut(result.results)
    r, v = np.linalg.norm(r1), np.linalg.norm(v1)
    semi_major = 1.0 / (2.0 / r - v * v / mu)
    e_vec = ((v * v - mu / r) * r1 - (r1 @ v1) * v1) / mu
    assert semi_major * (1.0 + np.linalg.norm(e_vec)) / 1e3 == pytest.approx(12600, rel=1e-3)
    # ω of this equatorial orbit (i = 0, Ω = 0): the eccentricity vector's angle from the x axis.
    assert abs(math.remainder(math.degrees(math.atan2(e_vec[1], e_vec[0])) - 2.0, 360.0)) <= 0.5
    assert a["plan_simulations"] <= 60


def test_torque_for_a_given_spin_up_duration():
    """--spin-up-orbits 4: solve for the torque. The apogee within 0.1 %; the motor work checked against
    W = T ∫ω dt = T (ψ_in(D) − ψ_in(0)) for a body-fixed torque on a spin that stays in the orbit plane
    (5e-4: the switch-off at t = D lies on an RK44 step boundary, whose end stage already sees no torque,
    so one 10 s step's work T ω h ≈ 1e4 J of 3.7e7 J is booked differently)."""
    result = mmet_mb.plan(["payload1.apogee_km=12600"], spin_up_orbits=4)
    a, r = result.results.ds.attrs, result.results
    T = r.params.orbit.period_s
    assert result.met and abs(a["release_payload1_r_apo_m"] / 1e3 - 12600) <= 12.6
    assert a["plan_spinup_s"] == pytest.approx(4 * T, rel=1e-12)
    k = int(np.argmin(np.abs(r.t - 4 * T)))
    assert r.t[k] == pytest.approx(4 * T, rel=1e-12)
    turned = float(np.unwrap(r["psi_inertial"].values[: k + 1])[-1] - r["psi_inertial"].values[0])
    assert float(r["W_motor"].values[k]) == pytest.approx(a["plan_torque_Nm"] * turned, rel=5e-4)


def test_the_plan_flies_in_the_environment_of_the_parameters():
    """With environment.j2 on (i = 0.7 rad), search and release run both carry J2 (they build through
    mmet_mb.models.build with the same parameters): the target is met in the J2 run itself."""
    p = Parameters()
    p.environment.j2, p.orbit.inclination_rad = True, 0.7
    result = mmet_mb.plan(["payload1.apogee_km=12450"], params=p)
    assert result.results.params.environment.j2 and result.met
    assert abs(result.results.ds.attrs["release_payload1_r_apo_m"] / 1e3 - 12450) <= 12.45


def test_a_target_beyond_the_strength_is_refused_before_any_simulation(monkeypatch):
    """The spinning string's root load: T = ω² (m_P d + λ ((r_M + L)² − r_M²)/2); stress T/A = σ_u at
    ω_max. A release at perigee at ω_max (vis-viva on r_p + d, v_p + ω_max d) gives the limiting apogee."""
    def no_simulation(*args, **kwargs):
        raise AssertionError("no simulation may run before the strength check")
    monkeypatch.setattr("mmet_mb.plan.evaluate.simulate", no_simulation)
    p = Parameters()
    lam = p.tether.density_kg_m3 * math.pi * (p.tether.outer_radius_m**2 - p.tether.inner_radius_m**2)
    d = p.motor.radius_m + p.tether.length_m + 0.5 * p.payload.length_m
    outer = p.motor.radius_m + p.tether.length_m
    area = math.pi * (p.tether.outer_radius_m**2 - p.tether.inner_radius_m**2)
    omega_max = math.sqrt(p.tether.tensile_strength_Pa * area / (p.payload.mass_kg * d + 0.5 * lam * (outer**2 - p.motor.radius_m**2)))
    mu, r_p, ecc = p.orbit.mu, p.orbit.perigee_radius_m, p.orbit.eccentricity
    r, v = r_p + d, math.sqrt(mu * (1 + ecc) / r_p) + omega_max * d       # tangential at perigee
    a_lim = 1.0 / (2.0 / r - v * v / mu)
    apogee_limit_km = (2 * a_lim - r) / 1e3
    with pytest.raises(PlanInfeasible, match="strength") as err:
        mmet_mb.plan([f"payload1.apogee_km={1.1 * apogee_limit_km:.0f}"])
    assert err.value.limit / 1e0 == pytest.approx(apogee_limit_km, rel=1e-9)
    assert f"{apogee_limit_km:.6g}" in str(err.value) and f"{omega_max:.5g}" in str(err.value)


def test_a_target_beyond_max_orbits_names_the_closest():
    """3 orbits of spin-up at 1e5 N m cannot lift the apogee to 20 000 km: the answer names the closest."""
    with pytest.raises(PlanInfeasible, match="max-orbits 3") as err:
        mmet_mb.plan(["payload1.apogee_km=20000"], max_orbits=3)
    assert 10335 < err.value.closest < 20000          # above the CoM's own apogee, below the target


@pytest.mark.parametrize("text, match", [
    ("payload3.apogee_km=1", "payload1.apogee_km"), ("payload1.height_km=1", "argp_deg"),
    ("payload1.apogee_km", "payload1.apogee_km"), ("payload1.apogee_km=x", "not a number"),
    ("payload1.period_s=-5", "> 0")])
def test_bad_targets_are_one_line_errors(text, match):
    with pytest.raises(ParameterError, match=match) as err:
        parse_target(text)
    assert "\n" not in str(err.value)


def test_cli_refuses_with_one_line(capsys, tmp_path):
    assert main(["plan", "--target", "payload1.apogee_km=1e6", "--out", str(tmp_path / "x.nc")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "strength" in err
    assert main(["plan", "--model", "discrete_flexible", "--target", "payload1.apogee_km=12000",
                 "--out", str(tmp_path / "x.nc")]) == 2
    assert "rigid_mmet" in capsys.readouterr().err


@pytest.mark.slow
def test_verify_on_discrete_flexible_reports_the_miss(tmp_path):
    """The rigid plan re-run on discrete_flexible: the tether's stretch lengthens the arm, so the flexible
    release lands elsewhere; the miss is reported (value and target − value), not hidden."""
    out = tmp_path / "plan.nc"
    assert main(["plan", "--target", "payload1.apogee_km=12380", "--max-orbits", "2", "--verify",
                 "discrete_flexible", "--out", str(out)]) == 0
    verified = Results.load(out.with_suffix(".verify.nc"))
    a = verified.ds.attrs
    assert verified.model == "discrete_flexible" and a["plan_verify_model"] == "discrete_flexible"
    achieved = a["release_payload1_r_apo_m"] / 1e3
    assert a["plan_verify_payload1_apogee_km"] == pytest.approx(achieved, rel=1e-12)
    assert a["plan_verify_miss_payload1_apogee_km"] == pytest.approx(achieved - 12380, abs=1e-6)
    print(f"discrete_flexible misses by {a['plan_verify_miss_payload1_apogee_km']:+.3f} km")
