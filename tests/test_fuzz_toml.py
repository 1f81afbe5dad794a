"""Property-based fuzzing of parameter files (issue 13): TOML documents with real and unknown sections and
keys, values of every type (and NaN, ±inf, integers too large for a float), and bytes that are not UTF-8.

Loading one either gives validated Parameters, which survive a TOML round trip unchanged, or a one-line
ParameterError; never another exception, never output on stdout.
"""

import datetime
import os
import tempfile

import pytest
import tomli_w
from hypothesis import given, strategies as st

from fuzz_support import FIELDS, OUTCOMES, TEST_TIMEOUT_S, captured_stdout_fd, examples, in_range_value
from mmet_mb import Parameters, ParameterError

pytestmark = pytest.mark.timeout(TEST_TIMEOUT_S)

SECTIONS = sorted({name.split(".")[0] for name, _, _ in FIELDS})
FIELDS_BY_SECTION = {s: [(name.split(".")[1], f, d) for name, f, d in FIELDS if name.startswith(s + ".")]
                     for s in SECTIONS}
NAME = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1, max_size=12)
SCALAR = st.one_of(st.text(max_size=20), st.booleans(), st.integers(), st.floats(),
                   st.sampled_from([float("nan"), float("inf"), -float("inf"), 10**400, -(10**400)]),
                   st.datetimes(min_value=datetime.datetime(1, 1, 1)), st.dates())
ANY_VALUE = st.recursive(SCALAR, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                         st.dictionaries(NAME, inner, max_size=3)), max_leaves=8)


@st.composite
def section_table(draw, section: str):
    """A table for a real section: some real keys with in-range or any values, perhaps an unknown key."""
    table = {}
    for key, f, default in draw(st.lists(st.sampled_from(FIELDS_BY_SECTION[section]), max_size=4,
                                         unique_by=lambda x: x[0])):
        table[key] = draw(st.one_of(in_range_value(f, default), ANY_VALUE) if draw(st.booleans())
                          else in_range_value(f, default))
    if draw(st.integers(0, 4)) == 0:
        table[draw(NAME)] = draw(ANY_VALUE)
    return table


@st.composite
def toml_documents(draw) -> bytes:
    """The bytes of a parameter file: mostly valid TOML, sometimes with a Latin-1 comment, random bytes
    spliced in, or random bytes altogether."""
    doc = {s: draw(section_table(s)) for s in draw(st.lists(st.sampled_from(SECTIONS), max_size=4, unique=True))}
    if draw(st.integers(0, 5)) == 0:
        doc[draw(NAME)] = draw(ANY_VALUE)                     # an unknown section, or a bare value
    data = tomli_w.dumps(doc).encode("utf-8")
    mutation = draw(st.sampled_from(["none", "none", "latin1", "splice", "binary"]))
    if mutation == "latin1":
        data = "# Länge, Masse, Größe\n".encode("latin-1") + data
    elif mutation == "splice":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.binary(min_size=1, max_size=8)) + data[at:]
    elif mutation == "binary":
        data = draw(st.binary(max_size=200))
    return data


def _load(data: bytes):
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "params.toml")
        with open(path, "wb") as f:
            f.write(data)
        return Parameters.from_toml(path)


@examples(300)
@given(toml_documents())
def test_any_parameter_file_loads_or_is_one_line_error(data):
    with captured_stdout_fd() as out:
        try:
            params = _load(data)
        except ParameterError as err:
            message = str(err)
            assert message and "\n" not in message, repr(message)
            OUTCOMES[("toml", "ParameterError")] += 1
            params = None
    assert not out[0], out[0][:200]
    if params is not None:
        OUTCOMES[("toml", "loaded")] += 1
        assert Parameters.from_toml_string(params.to_toml()) == params
