"""Every model's end values at Tn = 1.01 against the stored reference file, at 1e-12 relative.

These are regression values, not truths: they guard refactorings (behaviour kept bit for bit) and make
every change of numerics visible. How to update the file deliberately: see tests/reference_results.py.
"""

import json

import pytest

import reference_results as ref

STORED = json.loads(ref.PATH.read_text())["runs"]


def test_every_model_has_a_stored_reference():
    from mmet_mb import MODELS
    assert set(MODELS) <= set(STORED)


@pytest.mark.parametrize("name,run", ref.runs(), ids=[name for name, _ in ref.runs()])
def test_end_values_match_the_stored_reference(name, run):
    bad = ref.compare(STORED[name], ref.values_of(name, run()))
    assert not bad, f"{name} moved from the stored reference:\n" + "\n".join(bad)
