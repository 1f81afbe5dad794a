"""Viewer in a real browser: Playwright driving Debian's headless chromium (SwiftShader WebGL).

Checks the acceptance criteria of issue 5: the page loads with no request leaving 127.0.0.1 and no
page error; the GUI labels and the uPlot charts are there; the 3D canvas is not blank (Earth blue
and orbit yellow pixels); pressing "Playing" moves the time read-out and the picture. The play test
captures a screenshot through the same page into the test's temporary directory; it writes the
README's docs/viewer_screenshot.png only on request:

    MMET_VIEWER_SCREENSHOT=1 python -m pytest -q tests/test_viewer_browser.py -k play

(``MMET_VIEWER_SCREENSHOT=some/path.png`` writes it there instead). A release run
(issue 7) shows its new payload orbits only past the cut, with no page error from the cut tether.

Never `playwright install`: the browser is Debian's /usr/bin/chromium, with software WebGL (SwiftShader).
"""

from __future__ import annotations

import re
import os
import shutil
import time
from pathlib import Path

import pytest

from viewer.app import ResultsViewer
from viewer.live import LiveViewer
from viewer_support import (BrowserSession, canvas_stats, capture_viewer_screenshot, chunks_from_dataset,
                            colour_fractions, make_results_dataset, static_part, write_results_file)

pytestmark = [pytest.mark.browser, pytest.mark.timeout(180)]

README_SCREENSHOT = Path(__file__).resolve().parents[1] / "docs" / "viewer_screenshot.png"


def screenshot_path(tmp: Path) -> Path:
    """Where the play test writes its screenshot: the README's only when MMET_VIEWER_SCREENSHOT asks."""
    wanted = os.environ.get("MMET_VIEWER_SCREENSHOT", "")
    if wanted in ("", "0"):
        return tmp / "viewer_screenshot.png"
    return README_SCREENSHOT if wanted == "1" else Path(wanted)
T_READOUT = re.compile(r"\bt = ([\d,]+\.\d) s")


def _results_file(tmp: Path) -> Path:
    """A real run of the richest model the core has (falls back to the synthetic run)."""
    try:
        import mmet_mb
        model = next(m for m in ("discrete_flexible", "rigid_mmet") if m in mmet_mb.MODELS)
        results = mmet_mb.simulate(mmet_mb.build(model, mmet_mb.Parameters()), orbits=0.3)
        return results.save(tmp / f"{model}.nc")
    except (ImportError, StopIteration):
        return write_results_file(tmp / "synthetic.nc", orbits=0.3, controller=True)


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    if shutil.which("chromium") is None and not Path("/usr/bin/chromium").exists():
        if os.environ.get("CI"):
            pytest.fail("CI must run the browser tests, but Debian chromium is not installed")
        pytest.skip("Debian chromium is not installed (.ci/run installs it)")
    tmp = tmp_path_factory.mktemp("viewer_browser")
    viewer = ResultsViewer(_results_file(tmp), port=0)
    browser = BrowserSession(tmp / "profile")
    try:
        browser.open_viewer(viewer.port)
        yield viewer, browser
    finally:
        browser.close()
        viewer.close()


def readout_time(page) -> float:
    match = T_READOUT.search(page.evaluate("document.body.innerText"))
    assert match, "time read-out not found on the page"
    return float(match.group(1).replace(",", ""))


def test_page_loads_offline_without_errors(session):
    viewer, browser = session
    assert browser.blocked == []
    assert browser.page_errors == []
    hosts = {re.sub(r"^\w+://([^/:]+).*", r"\1", url) for url in browser.requests}
    assert hosts == {"127.0.0.1"}


def test_gui_labels_and_plots_present(session):
    viewer, browser = session
    page = browser.page
    for label in ("Playing", "Time [s]", "Speed [sim s / s]", "Loop", "Camera follow", "View", "Tether scale ×",
                  "Body size ×"):
        assert page.locator("label", has_text=label).count() >= 1, label
    assert page.get_by_role("button", name="Play / pause").count() == 1
    n_charts = len(viewer.player.plots.charts)
    assert n_charts >= 1
    assert page.locator(".uplot").count() == n_charts
    assert page.get_by_text("Spin rate dψ/dt [mrad/s]").count() == 1
    assert "Tn = " in page.evaluate("document.body.innerText")


def test_canvas_shows_earth_and_orbit(session):
    _, browser = session
    stats = canvas_stats(browser.page)
    assert "SwiftShader" in stats["renderer"]
    assert stats["width"] > 400 and stats["height"] == 800
    assert stats["colours"] > 10            # a blank or one-colour canvas has 1-2 (black sky, glyph)
    assert stats["blue"] > 0.02, stats      # the Earth: a disc many tens of px wide, > 2 % of 1280x800
    assert stats["yellow"] > 5e-4, stats    # the orbit line: 2 px wide and > 256 px long, > 5e-4 of the canvas


def test_play_moves_time_readout_and_picture(session, tmp_path):
    viewer, browser = session
    page = browser.page
    t_before = readout_time(page)
    hash_before = canvas_stats(page)["hash"]
    slider_before = float(page.locator("[role=slider]").first.get_attribute("aria-valuenow"))
    page.locator("label", has_text="Playing").first.click()
    deadline = time.time() + 10.0
    while readout_time(page) == t_before and time.time() < deadline:
        page.wait_for_timeout(200)
    assert viewer.player.gui_playing.value is True
    page.wait_for_timeout(1000)
    assert readout_time(page) > t_before
    assert float(page.locator("[role=slider]").first.get_attribute("aria-valuenow")) > slider_before
    assert canvas_stats(page)["hash"] != hash_before
    page.locator("label", has_text="Playing").first.click()   # pause for a steady README picture
    page.wait_for_timeout(800)
    assert viewer.player.gui_playing.value is False
    # A blank or GUI-only page compresses to a few kB; the scene, panel and plots to well over 100 kB.
    assert capture_viewer_screenshot(page, screenshot_path(tmp_path)).stat().st_size > 20_000


def test_closing_the_browser_does_not_disturb_a_live_run(tmp_path):
    """A tab watching a live run is closed mid-run: every later push still succeeds and the
    render loop keeps going without errors."""
    ds = make_results_dataset(orbits=0.5)
    chunks = chunks_from_dataset(ds, 40)
    live = LiveViewer(static_part(ds), port=0, max_frames=50)
    try:
        for chunk in chunks[:10]:
            assert live.push(chunk)
        browser = BrowserSession(tmp_path / "profile")
        try:
            browser.open_viewer(live.port)
            for chunk in chunks[10:20]:
                assert live.push(chunk)
                browser.page.wait_for_timeout(30)
            assert readout_time(browser.page) > 0.0
            assert browser.blocked == [] and browser.page_errors == []
        finally:
            browser.close()
        frames = live.player.frames_rendered
        for chunk in chunks[20:]:
            assert live.push(chunk)
            time.sleep(0.03)
        assert live.player.frames_rendered > frames and live.player.render_errors == 0
        assert live.timeline.t_range()[1] == pytest.approx(ds["t_pose"].values[-1])
    finally:
        live.close()


def test_release_run_draws_the_new_orbits_after_the_cut(tmp_path):
    """A release run (dumbbell_mmet cut at t = 2000 s): before the cut no new-orbit colour is on the
    canvas; scrubbed past it the payload orbits appear, the read-out says "released at", and the
    hidden (NaN) tether causes no page error."""
    mmet_mb = pytest.importorskip("mmet_mb")
    from mmet_mb.release import ReleaseAt, simulate_with_release
    from viewer.scene import RELEASE_ORBIT_COLOURS
    path = simulate_with_release("dumbbell_mmet", mmet_mb.Parameters(), release=ReleaseAt(2000.0),
                                 after_orbits=0.3).save(tmp_path / "release.nc")
    colours = [RELEASE_ORBIT_COLOURS["payload1"], RELEASE_ORBIT_COLOURS["payload2"]]
    viewer = ResultsViewer(path, port=0)
    browser = BrowserSession(tmp_path / "profile")
    try:
        browser.open_viewer(viewer.port)
        page = browser.page
        viewer.player.gui_time.value = 1000.0
        page.wait_for_timeout(1000)
        before = colour_fractions(page, colours)
        assert "released at" not in page.evaluate("document.body.innerText")
        viewer.player.gui_time.value = 2600.0
        page.get_by_text("released at").first.wait_for(timeout=10_000)
        page.wait_for_timeout(1000)
        after = colour_fractions(page, colours)
        assert max(before) < 5e-5, before        # measured ≤ 2e-6 (antialiased edges of other lines)
        assert min(after) > 5e-4, after          # 2 px lines through the view: measured 1.6e-3 and up
        assert browser.page_errors == [] and browser.blocked == []
        assert viewer.player.render_errors == 0
    finally:
        browser.close()
        viewer.close()
