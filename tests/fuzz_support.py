"""Property-based fuzzing of the parameters (Hypothesis): strategies and the per-case contract.

Strategies are derived from the parameter dataclasses and the ranges declared in their metadata, so a
new parameter is fuzzed without a change here. The contract of one case (issue 13, docs/model.md §2.6):
it raises the project's one-line error (ParameterError, or SimulationDiverged from the run) or builds
and runs a few steps; never another exception, never a hang (Hypothesis' per-case deadline, and
pytest-timeout around each test), never anything on the process' stdout (captured at the file
descriptor, since Exudyn prints from C++), never a numpy floating-point warning unless the run diverged.

Profiles (``MMET_FUZZ_PROFILE``): ``ci`` (the default: a few hundred cases, derandomised so CI is
reproducible) and ``long`` (bench/fuzz_long.py: thousands, random seeds).
"""

from __future__ import annotations

import collections
import dataclasses
import math
import os
import re
import sys
import tempfile
import time
import warnings
from contextlib import contextmanager

from hypothesis import HealthCheck, settings, strategies as st

from mmet_mb import MODELS, Parameters, ParameterError, SimulationDiverged, build, simulate
from mmet_mb.parameter_input import set_parameter
from mmet_mb.simulation import plan_time_grid
from mmet_mb.validation import validate

settings.register_profile("ci", max_examples=100, deadline=None, derandomize=True, database=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.register_profile("long", max_examples=int(os.environ.get("MMET_FUZZ_EXAMPLES", "2000")), deadline=None,
                          database=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
settings.load_profile(os.environ.get("MMET_FUZZ_PROFILE", "ci"))
# Examples per test in the ci profile are scaled by each test (``examples(n)``) to keep CI at ~1-2 min of CPU.
PROFILE = os.environ.get("MMET_FUZZ_PROFILE", "ci")
# Per test (pytest-timeout): a hang fails the test instead of stalling CI.
TEST_TIMEOUT_S = 900 if PROFILE == "ci" else 24 * 3600
CASE_TIME_LIMIT_S = float(os.environ.get("MMET_FUZZ_CASE_LIMIT_S", "150"))  # CPU s per case (a 1000-point build: 73 s)
STEPS = 3                                                           # integration steps per case
NUMPY_WARNING = re.compile(r"(overflow|invalid value|divide by zero|underflow) encountered")

# What the cases did, for the report (bench/fuzz_long.py prints it; the tests only check the contract).
OUTCOMES: collections.Counter = collections.Counter()


def examples(ci_count: int):
    """``settings`` for a test: ``ci_count`` examples in the ci profile, the profile's count otherwise."""
    return settings(max_examples=ci_count) if PROFILE == "ci" else settings()


# -- the parameter fields and their strategies ----------------------------------------------------------
def parameter_fields() -> list[tuple[str, dataclasses.Field, object]]:
    """(``section.key``, field, default value) of every parameter, from the dataclasses."""
    defaults = Parameters()
    out = []
    for section_field in dataclasses.fields(Parameters):
        section = getattr(defaults, section_field.name)
        for f in dataclasses.fields(section):
            out.append((f"{section_field.name}.{f.name}", f, getattr(section, f.name)))
    return out


def _float_range(meta, lo_default=-1.7976931348623157e308, hi_default=1.7976931348623157e308):
    lo = lo_default if meta.get("low") is None else float(meta["low"])
    hi = hi_default if meta.get("high") is None else float(meta["high"])
    return lo, hi


def in_range_value(f: dataclasses.Field, default) -> st.SearchStrategy:
    """Any value of the field's declared type and range: the whole range, and decades around the default."""
    meta = f.metadata
    if meta.get("choices"):
        return st.sampled_from(meta["choices"])
    if isinstance(default, bool):
        return st.booleans()
    if isinstance(default, int):
        lo = int(meta["low"]) if meta.get("low") is not None else -(2**31)
        hi = int(meta["high"]) if meta.get("high") is not None else 2**31
        return st.integers(min_value=lo + bool(meta.get("low_open")), max_value=hi - bool(meta.get("high_open")))
    if isinstance(default, list):
        fraction = st.floats(0.0, 1.0, exclude_min=True, exclude_max=True)
        return st.one_of(st.just([]), st.lists(fraction, min_size=1, max_size=12, unique=True).map(sorted),
                         st.lists(fraction, min_size=1, max_size=4))
    lo, hi = _float_range(meta)
    whole = st.floats(lo, hi, exclude_min=bool(meta.get("low_open")), exclude_max=bool(meta.get("high_open")),
                      allow_nan=False, allow_infinity=False)
    if default:
        scale = abs(float(default))
        near = st.floats(-4.0, 4.0).map(lambda d: math.copysign(scale * 10.0**d, default))
        near = near.map(lambda v: min(max(v, lo), hi)).filter(
            lambda v: not (v == lo and meta.get("low_open")) and not (v == hi and meta.get("high_open")))
        return st.one_of(whole, near)
    return whole


FIELDS = parameter_fields()
ALL_KEYS = [name for name, _, _ in FIELDS]


@st.composite
def parameter_settings(draw, max_changed: int = 3):
    """(model, {section.key: value}): a model and up to ``max_changed`` parameters anywhere in their ranges."""
    model = draw(st.sampled_from(sorted(MODELS)))
    chosen = draw(st.lists(st.sampled_from(FIELDS), max_size=max_changed, unique_by=lambda x: x[0]))
    return model, {name: draw(in_range_value(f, default)) for name, f, default in chosen}


# -- one case ------------------------------------------------------------------------------------------
@contextmanager
def captured_stdout_fd():
    """Everything written to file descriptor 1 (Python or C++) while inside, as ``box[0]`` (bytes)."""
    box = [b""]
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        try:
            yield box
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
            sink.seek(0)
            box[0] = sink.read()


def run_case(model: str, values: dict, steps: int = STEPS) -> str:
    """Apply ``values``, build ``model`` and run ``steps`` steps; the outcome's name. Fails (AssertionError)
    on output to stdout, a numpy warning outside a divergence or a case over the time limit; any other
    exception propagates."""
    start = time.process_time()
    with warnings.catch_warnings(record=True) as caught, captured_stdout_fd() as out:
        warnings.simplefilter("always")
        outcome = _build_and_run(model, values, steps)
    cpu_s = time.process_time() - start
    OUTCOMES[(model, outcome.split(":")[0])] += 1
    stdout = out[0].decode("utf-8", "replace").strip()
    assert not stdout, f"{model} {values}: printed to stdout: {stdout[:300]!r}"
    numpy_warnings = [str(w.message) for w in caught if NUMPY_WARNING.search(str(w.message))]
    assert not numpy_warnings or outcome.startswith("SimulationDiverged"), \
        f"{model} {values}: {outcome}, numpy warnings {numpy_warnings[:3]}"
    assert cpu_s < CASE_TIME_LIMIT_S, f"{model} {values}: {cpu_s:.1f} s CPU for one case"
    return outcome


def _build_and_run(model: str, values: dict, steps: int) -> str:
    p = Parameters()
    try:
        for key, value in values.items():
            set_parameter(p, key, value, validate_now=False)
        validate(p)
        scene = build(model, p)
        step_s = plan_time_grid(scene, 1.0).step_s
        simulate(scene, steps * step_s / p.orbit.period_s, progress=False)
    except ParameterError as err:
        _one_line(err)
        return f"ParameterError: {err}"
    except SimulationDiverged as err:
        _one_line(err)
        return f"SimulationDiverged: {err}"
    return "ran"


def _one_line(err: Exception) -> None:
    message = str(err)
    assert message and "\n" not in message, f"{type(err).__name__} is not one line: {message!r}"
