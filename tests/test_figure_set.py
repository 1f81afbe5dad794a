"""`mmet-mb figures --all` at Tn = 4.01 (issue 6: it must complete in CI), and the controller figures' input checks."""

import re

import pytest

from mmet_mb.cli import main
from mmet_mb.figures import FIGURES


@pytest.mark.slow
def test_figures_all_writes_the_thesis_set_with_an_index(tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["figures", "--all", "--out", str(out), "--no-progress"]) == 0
    index = (out / "index.md").read_text()
    linked = re.findall(r"\]\(([^)]+)\)", index)
    assert linked and all((out / name).is_file() for name in linked)   # every entry exists
    names = {p.name for p in out.glob("*.png")}
    # Every Tn = 4.01 figure of the thesis' List of Figures for models and controllers we run:
    wanted = {f.number for f in FIGURES if abs(f.orbits - 4.01) < 1e-9}
    made = {m.group(1) + "." + m.group(2) for n in names if (m := re.match(r"fig_(\d+)_(\d+)_", n))}
    missing = wanted - made
    assert not missing, sorted(missing)
    for number in ("3.47", "3.48", "8.8", "8.9", "8.10", "8.13", "9.6", "9.9"):
        assert number in made, number
    # Rerunning reuses the cached runs (no new simulation): the cache files keep their mtimes.
    cache = sorted((out / "runs").glob("*.nc"))
    stamps = [p.stat().st_mtime_ns for p in cache]
    assert main(["figures", "--all", "--out", str(out), "--no-progress"]) == 0
    assert [p.stat().st_mtime_ns for p in cache] == stamps


def test_controller_figures_name_the_bad_choice_before_drawing(tmp_path):
    from mmet_mb import ParameterError, Parameters
    from mmet_mb.control.flc import FuzzyController
    from mmet_mb.figures import plot_control_surface, plot_membership_functions
    c = Parameters().control
    flc = FuzzyController(K_e=c.K_e, K_ec=c.K_ec, K_u=c.K_u)
    with pytest.raises(ParameterError, match=r"^variable = 'x' is unknown; allowed: e, ec, dL$"):
        plot_membership_functions(flc, tmp_path / "m.png", "x")
    with pytest.raises(ParameterError, match=r"^kind = 'bars' is unknown; allowed: surface, pcolormesh$"):
        plot_control_surface(flc, tmp_path / "s.png", kind="bars")
    assert not list(tmp_path.iterdir())
