"""Property-based fuzzing of every parameter over its whole declared range, on every model (issue 13).

Each case sets up to three parameters anywhere in their allowed ranges on a random model: it either
raises the one-line ParameterError / SimulationDiverged or builds and runs a few steps, with nothing on
stdout and no numpy warning (tests/fuzz_support.py). The ci profile runs the example counts below; the
long profile (bench/fuzz_long.py) thousands.
"""

import pytest
from hypothesis import given

from fuzz_support import TEST_TIMEOUT_S, examples, parameter_settings, run_case

pytestmark = pytest.mark.timeout(TEST_TIMEOUT_S)


@examples(120)
@given(parameter_settings())
def test_any_parameters_in_range_build_and_run_or_are_refused_in_one_line(case):
    model, values = case
    run_case(model, values)


@examples(60)
@given(parameter_settings(max_changed=8))
def test_many_parameters_at_once(case):
    model, values = case
    run_case(model, values)
