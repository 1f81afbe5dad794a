"""Parameters: defaults, TOML round trip, and one-line errors naming the parameter and its range."""

import pytest

from mmet_mb import Parameters, ParameterError
from mmet_mb.parameters import set_parameter


def test_spec_defaults():
    """SPEC §2 derived numbers: A = 5.89e-5 m², sub-span mass ≈ 2857 kg, EA/L0 ≈ 133 N/m."""
    t = Parameters().tether
    assert t.area_m2 == pytest.approx(5.89e-5, rel=1e-3)
    assert t.subspan_mass_kg == pytest.approx(2857, rel=1e-3)
    assert t.axial_stiffness_N_m == pytest.approx(133, rel=3e-3)
    assert Parameters().orbit.mu == pytest.approx(3.98783e14, rel=2e-6)  # spec prints 6 digits


def test_toml_round_trip(tmp_path):
    p = Parameters()
    p.tether.length_m = 20e3
    p.motor.reaction = "stator"
    p.discretisation.positions = [0.1, 0.5, 0.9]
    path = tmp_path / "p.toml"
    p.save_toml(path)
    assert Parameters.from_toml(path) == p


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
])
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
