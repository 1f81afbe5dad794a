"""Parameters: defaults, TOML round trip, and one-line errors naming the parameter and its range."""

import math

import pytest

from mmet_mb import Parameters, ParameterError
from mmet_mb.parameters import check_range, set_parameter


def test_derived_defaults():
    """docs/model.md §2.3's derived numbers: A = 5.89e-5 m², sub-span mass ≈ 2857 kg, EA/L0 ≈ 133 N/m
    (each printed to 3 digits, hence 1e-3; EA/L0 = 133.1, hence 3e-3), μ = 3.98783e14 m³/s² (6 digits)."""
    t = Parameters().tether
    assert t.area_m2 == pytest.approx(5.89e-5, rel=1e-3)
    assert t.subspan_mass_kg == pytest.approx(2857, rel=1e-3)
    assert t.axial_stiffness_N_m == pytest.approx(133, rel=3e-3)
    assert Parameters().orbit.mu == pytest.approx(3.98783e14, rel=2e-6)


def test_toml_round_trip(tmp_path):
    p = Parameters()
    p.tether.length_m = 20e3
    p.motor.reaction = "stator"
    p.discretisation.positions = [0.1, 0.5, 0.9]
    path = tmp_path / "p.toml"
    p.save_toml(path)
    assert Parameters.from_toml(path) == p


# Wrong types, NaN, ±inf and numbers too large for a float (issue 13): one line naming the parameter.
MALFORMED_VALUES = [
    ("[payload]\nmass_kg = nan\n", ["payload.mass_kg = nan", "(0, inf)"]),
    ("[payload]\nmass_kg = inf\n", ["payload.mass_kg = inf", "allowed range"]),
    ("[initial]\nspin_rate_ratio = -inf\n", ["initial.spin_rate_ratio = -inf", "[-10000, 10000]"]),
    ("[payload]\nmass_kg = " + "9" * 400 + "\n", ["payload.mass_kg", "not a valid float"]),
    ("[payload]\nmass_kg = \"heavy\"\n", ["payload.mass_kg = 'heavy' is not a valid float"]),
    ("[payload]\nmass_kg = [1.0]\n", ["payload.mass_kg = [1.0] is not a valid float"]),
    ("[payload]\nmass_kg = { value = 1.0 }\n", ["payload.mass_kg", "not a valid float"]),
    ("[payload]\nmass_kg = true\n", ["payload.mass_kg = True is not a valid float"]),
    ("[tether]\ntension_only = 1.5\n", ["tether.tension_only = 1.5 is not a valid bool"]),
    ("[discretisation]\npoints_per_subspan = inf\n", ["discretisation.points_per_subspan = inf is not a valid int"]),
    ("[discretisation]\npositions = 0.5\n", ["discretisation.positions = 0.5 is not a valid list of numbers"]),
    ("[discretisation]\npositions = [true]\n", ["discretisation.positions", "list of numbers"]),
    ("[discretisation]\npositions = [0.5, nan]\n", ["discretisation.positions = nan"]),
    ("[motor]\nreaction = 3\n", ["motor.reaction = 3 is not a valid str"]),
    ("[solver]\nmethod = [\"RK44\"]\n", ["solver.method", "not available"]),
    ("orbit = 3\n", ["[orbit] must be a table"]),
    ("[orbit.extra]\nx = 1\n", ["unknown parameter orbit.extra"]),
    ("[orbit\n", ["not valid TOML"]),
]


@pytest.mark.parametrize("text, words", [
    ("[orbit]\neccentricity = 1.2\n", ["orbit.eccentricity", "[0, 1)"]),
    ("[payload]\nmass_kg = -1.0\n", ["payload.mass_kg", "(0, inf"]),
    ("[tether]\ninner_radius_m = 0.01\n", ["tether.inner_radius_m", "tether.outer_radius_m"]),
    ("[tether]\nlenght_m = 1.0\n", ["unknown parameter tether.lenght_m"]),
    ("[nonsense]\nx = 1\n", ["unknown parameter section [nonsense]"]),
    ("[orbit]\nperigee_radius_m = 6.5e6\n", ["orbit.perigee_radius_m", "100 km", "allowed range"]),
    ("[motor]\nreaction = \"floor\"\n", ["motor.reaction", "external, stator"]),
    ("[discretisation]\npoints_per_subspan = 2.5\n", ["discretisation.points_per_subspan", "not a valid int"]),
    ("[discretisation]\npositions = [0.5, 0.2]\n", ["discretisation.positions"]),
] + MALFORMED_VALUES)
def test_bad_input_gets_one_line_error(text, words):
    with pytest.raises(ParameterError) as err:
        Parameters.from_toml_string(text)
    message = str(err.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_set_parameter_validates_and_coerces():
    p = Parameters()
    set_parameter(p, "tether.length_m", "25000")
    assert p.tether.length_m == 25000.0
    with pytest.raises(ParameterError, match="tether.damping_ratio"):
        set_parameter(p, "tether.damping_ratio", -0.1)


def test_skyhook_damping_is_half_critical_for_a_payload_on_one_subspan():
    """c0 = ½ · 2·sqrt(k·m_P), k = EA/L0 (docs/model.md §5.5): 364.9 N s/m, stored rounded to 365."""
    p = Parameters()
    half_critical = math.sqrt(p.tether.axial_stiffness_N_m * p.payload.mass_kg)
    assert p.control.skyhook_c0 == pytest.approx(half_critical, abs=0.5)   # rounded to the N s/m
    assert p.control.skyhook_c0 / p.tether.axial_stiffness_N_m == pytest.approx(2.7, abs=0.05)


def test_check_range_uses_the_fields_range():
    assert check_range("control.beta", 1) == 1.0
    with pytest.raises(ParameterError, match=r"^beta = 1.5 is outside the allowed range \[0, 1\]$"):
        check_range("control.beta", 1.5, "beta")
    with pytest.raises(ParameterError, match=r"^control.smc_phi = nan rad/s is outside the allowed range \(0, inf\)$"):
        check_range("control.smc_phi", math.nan)


def test_solver_method_is_retired_but_old_files_still_load(tmp_path):
    """Every model runs RK44, so solver.method is gone; files written with it ("auto", "RK44") load."""
    assert not hasattr(Parameters().solver, "method")
    for value in ("auto", "RK44"):
        assert Parameters.from_toml_string(f'[solver]\nmethod = "{value}"\n') == Parameters()
    with pytest.raises(ParameterError, match=r"^solver.method = 'RK67' is not available: .*RK44"):
        Parameters.from_toml_string('[solver]\nmethod = "RK67"\n')


def test_reentry_floor_is_the_earth_radius_plus_100_km():
    o = Parameters().orbit
    assert o.reentry_floor_m == o.earth_radius_m + 100e3


def test_non_utf8_parameter_file_is_one_line_error(tmp_path):
    """Issue 13: a parameter TOML with a Latin-1 comment gave a UnicodeDecodeError traceback."""
    path = tmp_path / "latin1.toml"
    path.write_bytes("# Längen in Metern\n[tether]\nlength_m = 20e3\n".encode("latin-1"))
    with pytest.raises(ParameterError) as err:
        Parameters.from_toml(path)
    message = str(err.value)
    assert "\n" not in message
    assert "not UTF-8" in message and "line 1" in message and "0xe4" in message and str(path) in message




@pytest.mark.parametrize("mass_kg", ["1e300", "1e-30", "1.1e20"])
def test_payload_mass_that_degenerates_gravity_is_refused(mass_kg):
    """Issue 13: payload.mass_kg = 1e300 / 1e-30 were accepted, then Exudyn's gravity-connector message and
    numpy overflow warnings. The allowed range is [1e-6, 1e20] kg (docs/model.md §2.6)."""
    with pytest.raises(ParameterError, match=r"^payload.mass_kg = .* kg is outside the allowed range \[1e-06, 1e\+20\] kg$"):
        set_parameter(Parameters(), "payload.mass_kg", mass_kg)
