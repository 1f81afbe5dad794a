"""Pure control laws of docs/model.md §5: FLC (thesis ch. 8), SkyhookSMC and HybridFSMC (ch. 9).

Truths used: scikit-fuzzy's own Mamdani evaluation (for the lookup table and
the vectorised inference), the odd symmetry of the rule table and membership
functions, and the closed forms of the SMC and skyhook laws.
"""

import dataclasses
import math
import re

import numpy as np
import pytest

from mmet_mb import ParameterError
from mmet_mb.control import FuzzyController, HybridFSMC, SkyhookSMC
from mmet_mb.control.flc import RULE_TABLE, TERMS
from mmet_mb.control.loop import make_law
from mmet_mb.parameters import ControlParams, TetherParams
from mmet_mb.figures import plot_control_surface, plot_membership_functions

NB, ZE, PB = TERMS.index("NB"), TERMS.index("ZE"), TERMS.index("PB")


CONTROL = ControlParams()                       # the adopted gains (docs/model.md §5.5)
K_AXIAL = TetherParams().axial_stiffness_N_m    # N/m


@pytest.fixture(scope="module")
def flc():
    """The FLC the control loop builds at the default gains (K_e = 5 /rad, K_ec = 20 s/rad, K_u = 2500 m)."""
    return make_law(CONTROL, K_AXIAL).flc


def skyhook_smc(**changes) -> SkyhookSMC:
    """The SMC the control loop builds, at the default gains except ``changes`` (ControlParams fields)."""
    return make_law(dataclasses.replace(CONTROL, **changes), K_AXIAL).smc


# -- construction: the gains come from ControlParams, the one home of defaults ------

def test_the_laws_have_no_default_gains():
    with pytest.raises(TypeError):
        FuzzyController()
    with pytest.raises(TypeError):
        SkyhookSMC()
    flc = FuzzyController(CONTROL.K_e, CONTROL.K_ec, CONTROL.K_u)
    with pytest.raises(TypeError):
        HybridFSMC(flc, skyhook_smc())


def test_the_loop_builds_the_laws_from_the_parameters():
    """Every gain of ControlParams reaches its law unchanged; β per controller (flc 1, smc 0, fsmc beta)."""
    control = dataclasses.replace(CONTROL, K_e=3.0, K_ec=7.0, K_u=900.0, smc_lambda=0.03, smc_phi=1e-3,
                                  smc_K=800.0, skyhook_c0=100.0, beta=0.25, period_s=2.0, controller="fsmc")
    law = make_law(control, 120.0)
    assert (law.flc.K_e, law.flc.K_ec, law.flc.K_u) == (3.0, 7.0, 900.0)
    assert (law.smc.lam, law.smc.phi, law.smc.K, law.smc.c0, law.smc.k_axial, law.smc.dt) == (
        0.03, 1e-3, 800.0, 100.0, 120.0, 2.0)
    assert law.beta == 0.25
    assert make_law(dataclasses.replace(control, controller="flc"), 120.0).beta == 1.0
    assert make_law(dataclasses.replace(control, controller="smc"), 120.0).beta == 0.0


def _physical(flc, e_n, ec_n):
    return e_n / flc.K_e, ec_n / flc.K_ec


# -- FLC: lookup table and vectorised inference against scikit-fuzzy ----------

def test_lookup_table_matches_skfuzzy(flc):
    # 9 x 9 normalised points from -1.1 to 1.1 (off the 0.02 table grid, and
    # outside the universe at the ends, where both must clip), plus 20 random
    # points. Tolerance 1 % of K_u: the only difference is bilinear
    # interpolation on a 0.02 grid of a surface with 0.12-wide Gaussian
    # flanks; the largest error seen is 0.28 % of K_u.
    axis = np.linspace(-1.1, 1.1, 9)
    points = [(a, b) for a in axis for b in axis]
    points += [tuple(p) for p in np.random.default_rng(1).uniform(-1.0, 1.0, (20, 2))]
    for e_n, ec_n in points:
        e, ec = _physical(flc, e_n, ec_n)
        assert flc(e, ec) == pytest.approx(flc.evaluate_skfuzzy(e, ec), abs=0.01 * flc.K_u), (e_n, ec_n)


def test_vectorised_inference_matches_skfuzzy(flc):
    # Same model without interpolation: the remaining difference is that
    # scikit-fuzzy inserts the cut crossings into the output universe,
    # O(dx^2) with dx = 0.01; seen 5e-5 of K_u, tolerance 1e-3 of K_u.
    e, ec, dL = flc.surface(7)
    for i in range(7):
        for j in range(7):
            assert dL[i, j] == pytest.approx(flc.evaluate_skfuzzy(e[i, j], ec[i, j]), abs=1e-3 * flc.K_u)


def test_inputs_outside_the_universe_are_clipped(flc):
    # Normalisation clips onto [-1, 1], so 10x full scale equals full scale.
    e_full, ec_full = _physical(flc, 1.0, -0.5)
    assert flc(10 * e_full, ec_full) == pytest.approx(flc(e_full, ec_full), abs=1e-12 * flc.K_u)
    assert flc.evaluate_skfuzzy(10 * e_full, ec_full) == pytest.approx(
        flc.evaluate_skfuzzy(e_full, ec_full), abs=1e-9 * flc.K_u)


# -- FLC: signs and symmetry ----------------------------------------------------

def test_rule_table_is_signed_anti_diagonal():
    # lagging and falling behind shortens hard; the table is constant along
    # anti-diagonals and odd under (e, ec) -> (-e, -ec)
    assert RULE_TABLE[PB, PB] == NB and RULE_TABLE[NB, NB] == PB and RULE_TABLE[ZE, ZE] == ZE
    for i in range(7):
        for j in range(7):
            if i + 1 < 7 and j - 1 >= 0:
                assert RULE_TABLE[i, j] == RULE_TABLE[i + 1, j - 1]
            assert RULE_TABLE[i, j] + RULE_TABLE[6 - i, 6 - j] == 6


@pytest.mark.parametrize("e_n, ec_n", [(0.05, 0.0), (0.3, 0.0), (1.0, 0.0), (0.2, 0.2), (0.5, 1.0), (0.02, 0.5)])
def test_lagging_spin_shortens_and_leading_spin_lengthens(flc, e_n, ec_n):
    # docs/model.md §5.1: e > 0 with ec >= 0 is a lagging spin -> dL < 0 (shorter tether,
    # lower inertia, faster spin); the mirror case lengthens.
    e, ec = _physical(flc, e_n, ec_n)
    assert flc(e, ec) < 0.0
    assert flc.evaluate_skfuzzy(e, ec) < 0.0
    assert flc(-e, -ec) > 0.0
    assert flc.evaluate_skfuzzy(-e, -ec) > 0.0


def test_zero_error_gives_zero_length_change(flc):
    # By the odd symmetry u(0, 0) = -u(0, 0); only rounding remains.
    assert abs(flc(0.0, 0.0)) < 1e-9 * flc.K_u
    assert abs(flc.evaluate_skfuzzy(0.0, 0.0)) < 1e-9 * flc.K_u


def test_output_is_odd(flc):
    # u(-e, -ec) = -u(e, ec) exactly for the model (symmetric terms, odd
    # rules); tolerance 1e-9 of K_u for rounding only.
    rng = np.random.default_rng(2)
    for e_n, ec_n in rng.uniform(-1.2, 1.2, (50, 2)):
        e, ec = _physical(flc, e_n, ec_n)
        assert flc(-e, -ec) == pytest.approx(-flc(e, ec), abs=1e-9 * flc.K_u)
    e, ec, dL = flc.surface(21)
    np.testing.assert_allclose(dL[::-1, ::-1], -dL, rtol=0, atol=1e-9 * flc.K_u)


def test_output_stays_below_K_u(flc):
    # Centroid defuzzification keeps |dL| below K_u (peak 0.889 K_u at the corners).
    e, ec, dL = flc.surface(41)
    assert np.abs(dL).max() < 0.9 * flc.K_u
    assert np.abs(dL).max() > 0.85 * flc.K_u


@pytest.mark.parametrize("law, name, value, allowed", [
    (lambda v: FuzzyController(v, CONTROL.K_ec, CONTROL.K_u), "K_e", 0.0, "(0, inf)"),
    (lambda v: FuzzyController(CONTROL.K_e, CONTROL.K_ec, v), "K_u", float("inf"), "(0, inf)"),
    (lambda v: SkyhookSMC(CONTROL.smc_lambda, v, CONTROL.smc_K, CONTROL.skyhook_c0, K_AXIAL, 1.0), "phi", -1e-3,
     "(0, inf)"),
    (lambda v: SkyhookSMC(CONTROL.smc_lambda, CONTROL.smc_phi, CONTROL.smc_K, v, K_AXIAL, 1.0), "c0", -1.0, "[0, inf)"),
])
def test_bad_gain_is_rejected_with_the_parameters_range(law, name, value, allowed):
    """The range in the message is ControlParams' own (the laws check against it, not a copy)."""
    with pytest.raises(ParameterError, match=rf"^{name} = .* is outside the allowed range {re.escape(allowed)}$"):
        law(value)


# -- SkyhookSMC -------------------------------------------------------------------

def test_smc_boundary_layer_limits_output():
    smc = skyhook_smc(skyhook_c0=0.0)
    for e, ec in [(1e3, 1e3), (-1e3, -1e3), (0.1, 1e-3), (-0.5, 0.0)]:
        u, info = smc(e, ec, 0.0, ec_dot=0.0)
        assert abs(u) <= smc.K
        assert info["u_smc"] == pytest.approx(-smc.K * math.tanh((ec + smc.lam * e) / smc.phi), rel=1e-12)
    # deep in saturation tanh -> 1, so |u| reaches K (to 1e-9)
    u, _ = smc(1e3, 0.0, 0.0, ec_dot=0.0)
    assert u == pytest.approx(-smc.K, rel=1e-9)


def test_smc_linear_inside_boundary_layer():
    # |s| << phi: tanh(x) = x - x^3/3, so u = -K s/phi to relative (s/phi)^2/3 ~ 2e-8
    smc = skyhook_smc(skyhook_c0=0.0)
    e, ec = 1e-4, -5e-7  # s = 5e-7 rad/s = 2.5e-4 phi
    u, info = smc(e, ec, 0.0, ec_dot=0.0)
    assert info["s"] == pytest.approx(ec + smc.lam * e, rel=1e-15)
    assert u == pytest.approx(-smc.K * info["s"] / smc.phi, rel=1e-6)


@pytest.mark.parametrize("e, ec", [(0.05, 0.0), (0.01, 1e-4), (0.1, -5e-4)])
def test_smc_lagging_spin_shortens(e, ec):
    # s = ec + lam*e > 0 for these (lam*e >= |ec|) -> dL < 0; the mirror lengthens
    smc = skyhook_smc(skyhook_c0=0.0)
    assert smc(e, ec, 0.0)[0] < 0.0
    assert smc(-e, -ec, 0.0)[0] > 0.0


def test_skyhook_term_sign_and_size():
    # outward elastic velocity -> shorten by (c0/k)*xi_dot: raises tension by c0*xi_dot
    smc = skyhook_smc()
    for xi_dot in (0.3, -0.3):
        u, info = smc(0.0, 0.0, xi_dot, ec_dot=0.0)
        assert info["u_sky"] == pytest.approx(-(smc.c0 / smc.k_axial) * xi_dot, rel=1e-15)
        assert u == info["u_sky"]  # e = ec = 0: the sliding part is exactly 0
    assert smc(0.0, 0.0, 0.3)[0] < 0.0


def test_lyapunov_terms_exact_and_differenced():
    smc = skyhook_smc(smc_lambda=0.02, period_s=0.5)
    e, ec, ec_dot = 0.03, -2e-4, 1e-6
    _, info = smc(e, ec, 0.0, ec_dot=ec_dot)
    s = ec + 0.02 * e
    assert info["V"] == pytest.approx(0.5 * s**2, rel=1e-14)
    assert info["V_dot"] == pytest.approx(s * (ec_dot + 0.02 * ec), rel=1e-14)

    smc.reset()
    assert math.isnan(smc(e, ec, 0.0)[1]["V_dot"])  # nothing to difference yet
    _, info2 = smc(e + 0.01, ec, 0.0)
    s2 = ec + 0.02 * (e + 0.01)
    assert info2["s_dot"] == pytest.approx((s2 - s) / 0.5, rel=1e-12)
    assert info2["V_dot"] == pytest.approx(s2 * (s2 - s) / 0.5, rel=1e-12)


def test_smc_state_round_trip():
    a = skyhook_smc()
    a(0.02, 1e-4, 0.0)
    saved = a.get_state()
    expected = a(0.03, 2e-4, 0.0)[1]["V_dot"]
    b = skyhook_smc()
    b.set_state(saved)
    assert b(0.03, 2e-4, 0.0)[1]["V_dot"] == expected


# -- HybridFSMC ------------------------------------------------------------------

@pytest.mark.parametrize("beta", [-0.1, 1.0001, float("nan")])
def test_beta_outside_unit_interval_is_rejected(flc, beta):
    with pytest.raises(ValueError, match=r"beta.*\[0, 1\]"):
        HybridFSMC(flc, skyhook_smc(), beta)
    hybrid = HybridFSMC(flc, skyhook_smc(), 0.5)
    with pytest.raises(ValueError, match=r"beta.*\[0, 1\]"):
        hybrid.beta = beta


@pytest.mark.parametrize("beta", [0.0, 0.5, 1.0])
def test_hybrid_weighting(flc, beta):
    # u = beta*u_FLC + (1-beta)*u_SkyhookSMC, against the laws called alone;
    # rounding only, rel 1e-12
    e, ec, xi_dot, ec_dot = 0.04, 2e-4, 0.2, 1e-6
    u_flc = flc(e, ec)
    u_smc, _ = skyhook_smc()(e, ec, xi_dot, ec_dot=ec_dot)
    u, info = HybridFSMC(flc, skyhook_smc(), beta)(e, ec, xi_dot, ec_dot=ec_dot)
    assert u == pytest.approx(beta * u_flc + (1.0 - beta) * u_smc, rel=1e-12)
    assert info["u_flc"] == u_flc and info["u_skyhook_smc"] == u_smc
    assert info["V"] > 0.0 and info["beta"] == beta


# -- figures ---------------------------------------------------------------------

def test_figures_are_written(flc, tmp_path):
    paths = [plot_membership_functions(flc, tmp_path / f"mf_{v}.png", v) for v in ("e", "ec", "dL")]
    paths.append(plot_control_surface(flc, tmp_path / "surface.png", n=21))
    paths.append(plot_control_surface(flc, tmp_path / "map.png", n=21, kind="pcolormesh"))
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
