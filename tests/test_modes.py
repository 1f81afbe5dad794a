"""The mode map (mmet_mb.modes) against independent truths (issue 12).

Truths: Legendre's solution of the centrifugally tensioned string; the continuous string with a tip
mass (shooting, mmet_mb.modes.continuum, itself checked against Legendre); tridiagonal eigenvalue
problems of the lumped chain built here with numpy from the parameters; the axial-chain eigenvalues of
tests/test_flexible_models.py at zero spin; and frequencies measured by FFT from a free-vibration run of
the Exudyn model.
"""

import math

import numpy as np
import pytest

from mmet_mb import Parameters, build, simulate
from mmet_mb.modes import chain_layout, mode_table, string_frequencies
from mmet_mb.parameters import subspan_positions
from test_flexible_models import chain_modes, free_space, lumped_chain

SPIN = 0.01          # rad/s, about the spin rate at ψ̇ = 12.7 n


def hub_fixed_free_space(N: int, stiff: bool = False) -> Parameters:
    """Zero gravity, no root clamp, a rotor so heavy that the hub does not move or turn."""
    p = free_space(discretisation__points_per_subspan=N, tether__root_stiffness_Nm_rad=0.0,
                   motor__mass_kg=1e15)
    if stiff:                    # an inextensible tether: no stretch, no Coriolis coupling with the axial motion
        p.tether.youngs_modulus_Pa *= 1e4
    return p


def independent_transverse_chain(p: Parameters, spin: float, plane: str) -> np.ndarray:
    """One sub-span as a tensioned string of point masses, hub fixed (numpy, from the parameters):
    tension T_i = Ω² Σ_outer m x, transverse stiffness T_i/ℓ_i, in plane also −m Ω²."""
    t = p.tether
    L0 = t.length_m
    f = np.asarray(subspan_positions(p))
    rho_A = t.density_kg_m3 * t.area_m2
    edges = np.concatenate([[0.0], 0.5 * (f[1:] + f[:-1]), [1.0]])
    pts = rho_A * L0 * np.diff(edges)
    pts[0] -= rho_A * L0 * 0.5 * f[0]
    pts[-1] -= rho_A * L0 * 0.5 * (1 - f[-1])
    masses = np.append(pts, p.payload.mass_kg + rho_A * L0 * 0.5 * (1 - f[-1]))
    x = p.motor.radius_m + L0 * np.append(f, 1.0)
    x[-1] += 0.5 * p.payload.length_m                      # the payload's centre
    lengths = np.diff(np.concatenate([[p.motor.radius_m], x]))
    tension = spin**2 * np.cumsum((masses * x)[::-1])[::-1]
    k = tension / lengths
    n = len(masses)
    K = np.zeros((n, n))
    for i in range(n):                                     # segment i joins body i−1 (or the hub) and body i
        K[i, i] += k[i]
        if i > 0:
            K[i - 1, i - 1] += k[i]
            K[i, i - 1] -= k[i]
            K[i - 1, i] -= k[i]
    if plane == "in_plane":
        K -= np.diag(masses) * spin**2
    s = 1 / np.sqrt(masses)
    w2 = np.linalg.eigvalsh(s[:, None] * K * s[None, :])
    return np.sqrt(np.clip(w2, 0, None))


def map_frequencies(p: Parameters, spin: float, kind: str) -> np.ndarray:
    layout = chain_layout(p)
    ratio = spin / layout.mean_motion_rad_s - 1.0
    return np.array([m.frequency_rad_s for m in mode_table(layout, ratio, gravity_gradient=False) if m.kind == kind])


# ---------------------------------------------------------------------------------------------------
# (a) zero gravity: the spinning string
# ---------------------------------------------------------------------------------------------------
def test_continuum_string_is_legendre():
    """No tip mass, hub at the axis: ω²/Ω² = j(2j−1) out of plane, j(2j−1) − 1 in plane (Legendre
    P_{2j−1}); the shooting solution within 1e-6."""
    j = np.arange(1, 4)
    w = string_frequencies(SPIN, 1.0, 0.0, 1000.0, 0.0, "out_of_plane", count=3, max_ratio=4.5)
    assert w / SPIN == pytest.approx(np.sqrt(j * (2 * j - 1)), rel=1e-6)
    w = string_frequencies(SPIN, 1.0, 0.0, 1000.0, 0.0, "in_plane", count=3, max_ratio=6.0)
    assert w / SPIN == pytest.approx(np.sqrt((j + 1) * (2 * j + 1) - 1), rel=1e-6)   # j = 1 (ω = 0) is the spin itself


@pytest.mark.parametrize("plane", ["out_of_plane", "in_plane"])
def test_lumped_chain_transverse_modes_match_the_independent_chain(plane):
    """N = 5, zero gravity, fixed hub, inextensible: every transverse frequency of one sub-span (each
    appears twice, once per sub-span) against the tridiagonal chain within 1e-4 (the map keeps the
    tether's bending E·I/ℓ, 1e-10 of the tension stiffness, and the axial coupling, 1e-5 with EA × 1e4).
    Left out: the in-plane swing about the rim, Ω·sqrt(r_M/L) ≈ 0.006 Ω, which feels the rotor's (finite) inertia."""
    p = hub_fixed_free_space(5, stiff=True)
    truth = independent_transverse_chain(p, SPIN, plane)
    truth = truth[truth > 0.05 * SPIN]
    got = map_frequencies(p, SPIN, plane)
    got = got[(got > 0.05 * SPIN) & (got < 1.5 * truth.max())]
    assert got[::2] == pytest.approx(truth, rel=1e-4)
    assert got[1::2] == pytest.approx(truth, rel=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("plane", ["out_of_plane", "in_plane"])
def test_fine_chain_approaches_the_continuous_string(plane):
    """N = 40, zero gravity, fixed hub, inextensible: the three lowest transverse frequencies against the
    continuous string with the payload as tip mass within 1 % (lumping error ≈ (jπ/2(N+1))²/6 for mode j;
    the payload's half-length, 2e-5 of L, is left out of the continuum)."""
    p = hub_fixed_free_space(40, stiff=True)
    t = p.tether
    tip = p.payload.mass_kg
    truth = string_frequencies(SPIN, t.line_density_kg_m, tip, t.length_m, p.motor.radius_m, plane, count=4)
    truth = truth[truth > 0.05 * SPIN][:3]
    got = map_frequencies(p, SPIN, plane)
    got = got[got > 0.05 * SPIN][::2][:3]
    print(plane, got / SPIN, truth / SPIN)
    assert got == pytest.approx(truth, rel=1e-2)


# ---------------------------------------------------------------------------------------------------
# (b) zero spin: the axial chain
# ---------------------------------------------------------------------------------------------------
def test_zero_spin_axial_modes_are_the_axial_chain_eigenvalues():
    """Free space, no spin, N = 5: the map's axial frequencies equal the eigenvalues of the free axial
    chain of tests/test_flexible_models.py (numpy, from the parameters) within 1e-8 (the same discrete system)."""
    p = free_space()
    truth, _ = chain_modes(*lumped_chain(p))
    truth = truth[truth > 1e-6]                            # the rigid translation is not a mode of the map
    layout = chain_layout(p)
    got = np.array([m.frequency_rad_s for m in mode_table(layout, -1.0, gravity_gradient=False) if m.kind == "axial"])
    assert got == pytest.approx(truth, rel=1e-8)


# ---------------------------------------------------------------------------------------------------
# (c) frequencies measured in the Exudyn model
# ---------------------------------------------------------------------------------------------------
def spectrum_peaks(t, y, floor=0.05):
    """Peak frequencies (rad/s) of a Hann-windowed, 16× zero-padded FFT, strongest first."""
    y = np.asarray(y) - np.mean(y)
    pad = 16 * len(y)
    Y = np.abs(np.fft.rfft(y * np.hanning(len(y)), pad))
    w = 2 * math.pi * np.fft.rfftfreq(pad, t[1] - t[0])
    i = np.flatnonzero((Y[1:-1] > Y[:-2]) & (Y[1:-1] > Y[2:]) & (Y[1:-1] > floor * Y.max())) + 1
    return w[i[np.argsort(-Y[i])]]


def free_run(p: Parameters, kick_m_s: float):
    """Two orbits of discrete_flexible with payload 1 kicked sideways and out of plane."""
    scene = build("discrete_flexible", p)
    scene.assemble()
    node = scene.node("payload1")
    R = scene.initial_frame.rotation
    v = np.array(scene.mbs.GetNodeParameter(node.node, "initialVelocities"), float)
    v[:3] += kick_m_s * (R[:, 1] + R[:, 2])
    scene.mbs.SetNodeParameter(node.node, "initialVelocities", list(map(float, v)))
    scene.assemble()                     # the new initial velocities take effect only after Assemble
    return simulate(scene, 2.0, progress=False).ds


@pytest.mark.slow
def test_free_vibration_of_the_exudyn_model_matches_the_map():
    """Default discrete_flexible (N = 5, gravity on) at ψ̇0 = 9 n without torque, two orbits, once with
    payload 1 kicked by 0.5 m/s sideways and out of plane and once without: the difference is the free
    response alone (the unkicked run holds the motion forced by gravity near ψ̇). Its three strongest
    in-plane and out-of-plane peaks (payload 1's pendular angles) against the nearest map mode of that
    kind at the run's mean Ω within 1 %: the FFT's bins are n/2 wide over two orbits and their
    interpolation is good to ≈ n/20 (0.5 % of the lowest mode; measured 0.5 % there, < 0.1 % above).
    ψ̇ = 9 n keeps the run away from the parametric resonance near ψ̇ ≈ 13 n, which pulls the lowest
    in-plane mode onto ψ̇."""
    p = Parameters()
    p.motor.torque_Nm = 0.0
    p.initial.spin_rate_ratio = 9.0
    p.solver.samples_per_orbit = 800
    p.solver.pose_samples_per_orbit = 1
    kicked, still = free_run(p, 0.5), free_run(p, 0.0)
    t = kicked.t.values
    layout = chain_layout(p)
    n = layout.mean_motion_rad_s
    spin_ratio = float(np.mean(kicked.psi_dot.values + kicked.theta_dot.values)) / n - 1.0
    table = mode_table(layout, spin_ratio)
    for observable, kind in (("pendular_xy_P1", "in_plane"), ("pendular_zy_P1", "out_of_plane")):
        measured = spectrum_peaks(t, kicked[observable].values - still[observable].values)[:3]
        assert len(measured) == 3
        for w in measured:
            nearest = min((m.frequency_rad_s for m in table if m.kind == kind), key=lambda f: abs(f - w))
            print(f"{observable}: measured {w / n:.3f} n, map {nearest / n:.3f} n")
            assert w == pytest.approx(nearest, rel=1e-2)


def test_cli_modes_table_and_bad_input(capsys):
    """`mmet-mb modes` prints the table (the lowest in-plane mode is 'bent' and below Ω, as the 3-body
    estimate ω² ≈ 2 M_arm Ω²/m_hub < Ω² says); a rigid model or a negative spin is a one-line error."""
    from mmet_mb.cli import main
    assert main(["modes", "--model", "discrete_flexible", "--spin-n", "12.7", "--max-frequency", "0.02"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines()[2:]]
    in_plane = [r for r in rows if r[3] == "in_plane"]
    assert in_plane[0][5] == "bent" and 0.8 < float(in_plane[0][2]) < 1.0
    assert main(["modes", "--model", "rigid_mmet"]) == 2
    assert main(["modes", "--model", "discrete_flexible", "--spin-n", "-3"]) == 2
    err = capsys.readouterr().err
    assert "--model must be" in err and "--spin-n must be" in err
