"""The [environment] parameter section: the issue's exact keys and defaults, one-line errors."""

import pytest

from mmet_mb import Parameters, ParameterError


def test_environment_defaults_are_the_published_values():
    """J2 = 1.08262668e-3 and R = 6378136.3 m (EGM-96, Vallado 2013 Table D-1), ω_E = 7.2921159e-5 rad/s
    (WGS-84), C_D = 2.2 (the usual flat-plate satellite value); both effects off."""
    env = Parameters().environment
    assert env.j2 is False and env.drag is False
    assert env.j2_coefficient == 1.08262668e-3
    assert env.j2_reference_radius_m == 6378136.3
    assert env.atmosphere == "exponential"
    assert env.drag_coefficient == 2.2
    assert env.earth_rotation_rad_s == 7.2921159e-5


def test_environment_section_reads_from_toml():
    p = Parameters.from_toml_string('[environment]\nj2 = true\ndrag = true\ndrag_coefficient = 2.0\n')
    assert p.environment.j2 and p.environment.drag and p.environment.drag_coefficient == 2.0


@pytest.mark.parametrize("text, words", [
    ('[environment]\natmosphere = "jacchia"\n', ["environment.atmosphere", "exponential"]),
    ("[environment]\ndrag_coefficient = -1.0\n", ["environment.drag_coefficient", "[0, 10]"]),
    ("[environment]\nj2_reference_radius_m = 0.0\n", ["environment.j2_reference_radius_m", "(0, inf)"]),
    ('[environment]\nj2 = "maybe"\n', ["environment.j2", "not a valid bool"]),
    ("[environment]\nj3 = true\n", ["unknown parameter environment.j3"]),
])
def test_bad_environment_input_gets_one_line_error(text, words):
    with pytest.raises(ParameterError) as err:
        Parameters.from_toml_string(text)
    assert "\n" not in str(err.value)
    for word in words:
        assert word in str(err.value)
