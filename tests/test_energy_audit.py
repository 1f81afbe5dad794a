"""The energy audit: its term table, and the sweep summary's energy_drift against an audit recomputed here.

The recomputation below writes the audit out term by term from the case file, on purpose without
calling :mod:`mmet_mb.energy`: a test that reused the module's table could not see a term missing from it
(issue 11: the summary once left out the reel's work W_reel).
"""

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from mmet_mb.energy import AUDIT_TERMS, audit_deviation_J, energy_audit, energy_drift
from mmet_mb.sweep import parse_sweep, run_sweep


def test_the_term_table():
    """Stored and dissipated energy count +1, work done on the system since t = 0 counts −1."""
    signs = {term.name: term.sign for term in AUDIT_TERMS}
    assert signs == {"E_kin": 1.0, "E_grav": 1.0, "E_grav_J2": 1.0, "E_elastic": 1.0, "E_dissipated": 1.0,
                     "W_motor": -1.0, "W_reel": -1.0, "W_drag": -1.0}   # J2 potential and drag work: docs/model.md §9


def test_audit_of_plain_arrays_and_missing_terms():
    """A mapping of arrays works like a Dataset; absent terms are left out; no E_kin, no audit."""
    data = {"E_kin": np.array([10.0, 12.0, 15.0]), "W_reel": np.array([0.0, 1.0, 4.0]),
            "E_grav": np.array([-5.0, -4.0, -4.0])}
    np.testing.assert_array_equal(energy_audit(data), [5.0, 7.0, 7.0])
    assert audit_deviation_J(data) == 2.0
    assert energy_drift(data) == 0.2
    with pytest.raises(KeyError, match="E_kin"):
        energy_audit({"W_reel": np.zeros(3)})
    with pytest.raises(ValueError, match="initial kinetic energy is 0"):
        energy_drift({"E_kin": np.array([0.0, 1.0])})


@pytest.fixture(scope="module")
def reel_sweep(tmp_path_factory):
    """One massless_axial case under FSMC control for Tn = 0.3 (≈ 4.6 s serial): the reel moves."""
    spec = parse_sweep({"sweep": {"model": "massless_axial", "orbits": 0.3, "name": "audit"},
                        "base": {"control.controller": "fsmc"}, "grid": {"control.beta": [0.5]}})
    out = run_sweep(spec, tmp_path_factory.mktemp("audit"), backend="serial", progress=False)
    summary = pd.read_csv(out.summary_path)
    assert list(summary["status"]) == ["complete"]
    with xr.open_dataset(out.out_dir / "cases" / "case_0000.nc") as ds:
        case = ds.load()
    return summary, case


def test_summary_energy_drift_is_the_full_audit_of_the_case_file(reel_sweep):
    """summary.csv's energy_drift = max abs(A − A₀) / abs(E_kin₀) with
    A = E_kin + E_grav + E_elastic + E_dissipated − W_motor − W_reel, from the case file's own series.

    Tolerance 1e-6 relative: the sum here adds the terms in another order than the module; each order
    rounds A (≈ 1e11 J) to a few ulps, ≈ 1e-5 J, against a deviation of ≈ 1e3 J. The CSV holds the
    shortest repr of each float, so it adds nothing.
    """
    summary, d = reel_sweep
    A = (d["W_reel"] * -1.0 + d["W_motor"] * -1.0 + d["E_dissipated"] + d["E_elastic"] + d["E_grav"]
         + d["E_kin"]).values
    expected = np.max(np.abs(A - A[0])) / abs(float(d["E_kin"][0]))
    assert float(summary["energy_drift"][0]) == pytest.approx(expected, rel=1e-6)


def test_the_books_close_to_the_integration_error(reel_sweep):
    """The audit closes to 1e-3 of the reel's work: RK44's truncation error in the integrated powers
    (measured 2.8e-4 of W_reel at the default step; the reel audit of test_flexible_models bounds it by
    5e-4). Leaving W_reel out would leave all of it, 100 % of W_reel, as the audit's deviation."""
    _, d = reel_sweep
    W_reel = abs(float(d["W_reel"][-1]))
    assert W_reel > 1e5   # the controller did reel: J (measured 2.7e6 J, 1.3e-5 of E_kin0)
    A = (d["E_kin"] + d["E_grav"] + d["E_elastic"] + d["E_dissipated"] - d["W_motor"] - d["W_reel"]).values
    assert np.max(np.abs(A - A[0])) < 1e-3 * W_reel
    without_reel = A + d["W_reel"].values
    assert np.max(np.abs(without_reel - without_reel[0])) > 0.5 * W_reel


def test_every_recorded_energy_and_work_is_in_the_table(reel_sweep):
    """A new E_* or W_* series (drag work, say) must join the audit's table, or the audit misses it."""
    _, d = reel_sweep
    recorded = {name for name in d.data_vars if name[:2] in ("E_", "W_") and d[name].dims == ("t",)}
    assert recorded <= {term.name for term in AUDIT_TERMS}
