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

import numpy as np
import pytest

from viewer.app import ResultsViewer
from viewer.live import LiveViewer
from viewer_support import (VIEWPORT, BrowserSession, canvas_stats, capture_viewer_screenshot, chunks_from_dataset,
                            changed_box, chord_offset, colour_box, colour_fractions, earth_hues, make_results_dataset,
                            snapshot_canvas, static_part, write_results_file)

pytestmark = [pytest.mark.browser, pytest.mark.timeout(180)]

README_SCREENSHOT = Path(__file__).resolve().parents[1] / "docs" / "viewer_screenshot.png"


def screenshot_path(tmp: Path) -> Path:
    """Where the play test writes its screenshot: the README's only when MMET_VIEWER_SCREENSHOT asks."""
    wanted = os.environ.get("MMET_VIEWER_SCREENSHOT", "")
    if wanted in ("", "0"):
        return tmp / "viewer_screenshot.png"
    return README_SCREENSHOT if wanted == "1" else Path(wanted)
T_READOUT = re.compile(r"\bt = ([\d,]+\.\d) s")
# Colours as the page renders them (three.js tone mapping and the lights shift viewer.scene's):
# ORBIT_YELLOW (255, 200, 0) comes out near (231, 205, 71), its antialiased edge near (174, 154, 54);
# the lit face of the motor (225, 60, 45) (viewer.system_nodes.SYSTEM_STYLE) near (218, 57, 46). The pure red (236, 28, 36) of the
# axes gizmo in the corner lies outside the motor's tolerance.
ORBIT_DRAWN, ORBIT_TOL = (231, 205, 71), 60
MOTOR_DRAWN, MOTOR_TOL = (218, 57, 46), 25
PAYLOAD_DRAWN = (107, 200, 105)   # the payloads' (70, 210, 90), lit
TETHER_DRAWN = (240, 240, 240)    # the tether's (240, 240, 240), unlit
SALMON_DRAWN = (236, 131, 125)   # the ECI X axis (230, 40, 40) as a thin line, before issue 17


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


_LEGENDS_JS = """() => Array.from(document.querySelectorAll('.uplot')).map(u => ({
    title: (u.querySelector('.u-title') || {}).textContent || '',
    labels: Array.from(u.querySelectorAll('.u-legend .u-label')).map(e => e.textContent),
    values: Array.from(u.querySelectorAll('.u-legend .u-value')).map(e => e.textContent)}))"""


def test_every_trace_is_named_with_units_and_hover_reads_values(session):
    """Issue 17: every data trace of every chart has a legend name with a unit in brackets (the
    first legend entry is t [s], the last the "now" cursor); pointing at a chart fills the legend
    with numbers at that time (uPlot shows "--" away from the chart)."""
    _, browser = session
    page = browser.page
    legends = page.evaluate(_LEGENDS_JS)
    assert legends and all(chart["labels"][0] == "t [s]" and chart["labels"][-1] == "now" for chart in legends)
    for chart in legends:
        for label in chart["labels"][1:-1]:
            assert re.fullmatch(r".+ \[[^\]]+\]", label), (chart["title"], label)
    axial = next(chart for chart in legends if chart["title"].startswith("Axial displacement"))
    assert {"P1 [m]", "P2 [m]", "m1 [m]"} <= set(axial["labels"]), axial
    over = page.locator(".uplot .u-over").first
    box = over.bounding_box()
    page.mouse.move(box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"])
    page.wait_for_timeout(300)
    values = page.evaluate(_LEGENDS_JS)[0]["values"]
    assert values and all(re.search(r"\d", v) for v in values[:-1]), values
    page.mouse.move(5, 5)


def test_canvas_shows_earth_and_orbit(session):
    _, browser = session
    stats = canvas_stats(browser.page)
    assert "SwiftShader" in stats["renderer"]
    assert stats["width"] > 400 and stats["height"] == VIEWPORT["height"]
    assert stats["colours"] > 10            # a blank or one-colour canvas has 1-2 (black sky, glyph)
    assert stats["blue"] > 0.02, stats      # the Earth: a disc many tens of px wide, > 2 % of 1280x800
    assert stats["yellow"] > 5e-4, stats    # the orbit line: 2 px wide and > 256 px long, > 5e-4 of the canvas


def test_overview_frames_the_whole_orbit_with_the_earth(session):
    """Issue 17: at load the orbit's pixels lie inside the 3D canvas (none on its 3-px border) and
    span at least 40 % of its width; the textured Earth shows sea and land hues, not one blue."""
    _, browser = session
    orbit = colour_box(browser.page, ORBIT_DRAWN, ORBIT_TOL)
    w, h = orbit["width"], orbit["height"]
    assert orbit["count"] > 300, orbit          # a 2-px line around the Earth: thousands of pixels
    assert orbit["x0"] >= 3 and orbit["x1"] <= w - 4 and orbit["y0"] >= 3 and orbit["y1"] <= h - 4, orbit
    assert (orbit["x1"] - orbit["x0"]) / w >= 0.40, orbit
    hues = earth_hues(browser.page)
    # Natural Earth: oceans blue; land green, brown and ochre; the disc fills > 10 % of the canvas.
    assert hues["sea"] > 0.03 and hues["land"] > 0.01, hues
    assert sum(f > 0.002 for f in hues["hues"]) >= 3, hues      # at least three 30° hue bands


def marker_box(viewer, page) -> dict:
    """The marker's pixels: what changes on the canvas when the "System marker" box is unticked."""
    page.wait_for_timeout(1500)                  # camera and scene settled
    snapshot_canvas(page)
    viewer.player.gui_marker.value = False
    page.wait_for_timeout(1000)
    box = changed_box(page)
    viewer.player.gui_marker.value = True
    page.wait_for_timeout(1000)
    return box


def test_marker_is_a_screen_space_pin(session):
    """The system's label is drawn inside the 3D view at the overview and after "Fly to system",
    at the same size in pixels (a map pin), although the camera is hundreds of times closer."""
    viewer, browser = session
    page = browser.page
    far = marker_box(viewer, page)
    assert far["count"] > 50, far                # a label of several characters: hundreds of px
    assert far["x0"] >= 0 and far["x1"] < far["width"] and far["y0"] >= 0 and far["y1"] < far["height"], far
    page.get_by_role("button", name="Fly to system").click()
    near = marker_box(viewer, page)
    page.get_by_role("button", name="Back to overview").click()
    size = lambda b: (b["x1"] - b["x0"], b["y1"] - b["y0"])  # noqa: E731
    assert near["count"] > 50, near
    # the same label box to a few pixels (what the camera sees behind it differs)
    assert size(near) == pytest.approx(size(far), abs=6), (far, near)


def test_fly_to_system_centres_the_motor_and_back(session):
    """Issue 17: after "Fly to system" the motor's pixels are near the canvas centre (within 5 % of
    the width and height: the camera looks at the CoM, and the motor sits within a few drawn metres
    of it); "Back to overview" brings the whole orbit back."""
    viewer, browser = session
    page = browser.page
    page.get_by_role("button", name="Fly to system").click()
    deadline = time.time() + 15.0
    while True:
        motor = colour_box(page, MOTOR_DRAWN, MOTOR_TOL)
        w, h = motor["width"], motor["height"]
        centred = motor["count"] > 20 and abs(motor["cx"] - w / 2) < 0.05 * w and abs(motor["cy"] - h / 2) < 0.05 * h
        if centred or time.time() > deadline:
            break
        page.wait_for_timeout(300)
    assert centred, motor
    # t = 0 (perigee on +X): the ECI X axis drawn through the system showed as a salmon line
    # (236, 131, 125) from the system off the canvas; the axes are now off by default.
    assert viewer.player.t == viewer.timeline.t_range()[0]
    assert colour_box(page, SALMON_DRAWN, 20)["count"] < 20
    assert viewer.player.cameras.mode == "system"
    page.get_by_role("button", name="Back to overview").click()
    deadline = time.time() + 15.0
    while True:
        orbit = colour_box(page, ORBIT_DRAWN, ORBIT_TOL)
        if (orbit["count"] > 300 and (orbit["x1"] - orbit["x0"]) / orbit["width"] >= 0.40) or time.time() > deadline:
            break
        page.wait_for_timeout(300)
    assert (orbit["x1"] - orbit["x0"]) / orbit["width"] >= 0.40, orbit


def test_deformation_exaggeration_grows_the_offset_from_the_rigid_line(session):
    """Issue 17: in the body-centred view (the tension colours off, so the tether is white), a mass
    point's pixel offset from the rigid line (motor to payload) grows about in proportion from ×100
    to ×1000. Truth: the exaggeration is linear in D about the rigid line (viewer.deformation), so
    the ratio is 10 up to the lines' 2-px width and the bodies' pixel blobs: 6 to 13 is accepted."""
    viewer, browser = session
    page = browser.page
    p = viewer.player
    lo, hi = viewer.timeline.t_range()
    p.gui_time.value = lo + 0.5 * (hi - lo)          # the chain bends by metres mid-run (straight at t = 0)
    p.gui_tension.value = False
    p.gui_marker.value = False
    p.gui_view.value = "Body-centred"
    offsets = {}
    try:
        for factor in (100.0, 1000.0):
            p.gui_deformation.value = factor
            page.wait_for_timeout(1500)
            deadline = time.time() + 15.0      # on a loaded machine the camera move can take seconds
            while True:
                offsets[factor] = chord_offset(page, MOTOR_DRAWN, PAYLOAD_DRAWN, TETHER_DRAWN)
                if (offsets[factor] or {}).get("chord", 0) > 100 or time.time() > deadline:
                    break                      # the body view: the sub-span is a few hundred px long
                page.wait_for_timeout(500)
            assert offsets[factor] is not None and offsets[factor]["count"] > 20, offsets
        assert offsets[100.0]["offset"] > 3, offsets     # visible at ×100 already
        # Measured 12.3 px and 89.7 px (ratio 7.3): the 2-px line adds its half-width and antialiased
        # edge to the small ×100 offset, which pulls the ratio below 10.
        assert 6 <= offsets[1000.0]["offset"] / offsets[100.0]["offset"] <= 13, offsets
    finally:
        p.gui_deformation.value = 1.0
        p.gui_view.value = "Earth-centred"
        p.gui_tension.value = True
        p.gui_marker.value = True
        p.gui_time.value = lo
        page.wait_for_timeout(1500)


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


def test_live_release_run_draws_the_new_orbits_in_the_browser(tmp_path):
    """Issue 17, "Live release: after the cut the payloads' new orbits appear", in the page: the release
    run of the playback test above (dumbbell_mmet cut at t = 2000 s) streamed through
    ``simulate_with_release(..., on_chunk=live.push)`` as ``mmet-mb live --release-at-time 2000`` wires it,
    with the browser watching from the first chunk on. Mid-stream, before the cut, no new-orbit colour is on
    the canvas; once the stream has passed the cut both payload orbits are drawn (same thresholds as the
    playback test: the same orbits in the same overview) and the read-out names the cut."""
    mmet_mb = pytest.importorskip("mmet_mb")
    from mmet_mb.release import ReleaseAt, simulate_with_release
    from mmet_mb.results import static_dataset
    from viewer.scene import RELEASE_ORBIT_COLOURS
    colours = [RELEASE_ORBIT_COLOURS["payload1"], RELEASE_ORBIT_COLOURS["payload2"]]
    params = mmet_mb.Parameters()
    live = LiveViewer(static_dataset(mmet_mb.build("dumbbell_mmet", params)), port=0)
    browser = BrowserSession(tmp_path / "profile")
    before = []

    def on_chunk(chunk) -> bool:
        going_on = live.push(chunk)
        if live.chunks_pushed == 1:
            browser.open_viewer(live.port)                 # the plots appear with the first data
        t_last = float(np.max(chunk.get("t_pose", [0.0])))
        if not before and 1000.0 < t_last < 2000.0:        # mid-stream, the tether still holds
            browser.page.wait_for_timeout(1500)            # the render loop draws the newest chunk meanwhile
            assert "released at" not in browser.page.evaluate("document.body.innerText")
            before.append(colour_fractions(browser.page, colours))
        return going_on

    try:
        results = simulate_with_release("dumbbell_mmet", params, release=ReleaseAt(2000.0), after_orbits=0.3,
                                        on_chunk=on_chunk)
        assert before, "no chunk ended between t = 1000 s and the cut"
        page = browser.page
        page.get_by_text("released at").first.wait_for(timeout=15_000)
        page.wait_for_timeout(1000)
        after = colour_fractions(page, colours)
        assert max(before[0]) < 5e-5, before[0]
        assert min(after) > 5e-4, after
        assert live.player.scene.released(float(results.ds["t_pose"].values[-1]))
        assert browser.page_errors == [] and browser.blocked == []
        assert live.player.render_errors == 0 and live.push_errors == 0
    finally:
        browser.close()
        live.close()


def test_two_run_view_draws_both_systems_and_both_traces(tmp_path):
    """Issue 17: ``view a.nc b.nc`` draws both systems (the ghost b turned 1 rad ahead: hiding it
    changes hundreds of pixels away from a's own) and the charts carry both runs' traces."""
    a = write_results_file(tmp_path / "a.nc", orbits=0.3)
    b = write_results_file(tmp_path / "b.nc", orbits=0.3, spin_phase_rad=1.0)
    viewer = ResultsViewer(a, port=0, ghost=b)
    browser = BrowserSession(tmp_path / "profile")
    try:
        browser.open_viewer(viewer.port)
        page = browser.page
        page.get_by_role("button", name="Fly to system").click()
        page.wait_for_timeout(3000)
        assert colour_box(page, MOTOR_DRAWN, MOTOR_TOL)["count"] > 20          # a's motor
        snapshot_canvas(page)
        viewer.player.scene.ghost.frame.visible = False                         # paused: nothing redraws it
        page.wait_for_timeout(1500)
        ghost = changed_box(page)
        viewer.player.scene.ghost.frame.visible = True
        assert ghost["count"] > 200, ghost                                      # b's tether, bodies, points
        legends = page.evaluate(_LEGENDS_JS)
        axial = next(chart for chart in legends if chart["title"].startswith("Axial displacement"))
        assert "P1 [m]" in axial["labels"] and "b: P1 [m]" in axial["labels"], axial
        assert all(any(label.startswith("b: ") for label in chart["labels"]) for chart in legends), legends
        assert browser.page_errors == [] and viewer.player.render_errors == 0
    finally:
        browser.close()
        viewer.close()


@pytest.mark.timeout(360)
def test_record_writes_the_requested_frames_and_they_differ(tmp_path):
    """Issue 17: ``mmet-mb view run.nc --record clip.mp4 --fps 6 --duration 2`` writes 12 frames
    (6 fps × 2 s), drawn by the browser client: the first and last differ (the system has moved a
    third of an orbit and the Earth turned), and the frames are not blank."""
    imageio = pytest.importorskip("imageio.v2")
    pytest.importorskip("imageio_ffmpeg")
    import subprocess
    import sys
    path = write_results_file(tmp_path / "run.nc", orbits=0.3)
    clip = tmp_path / "clip.mp4"
    # A process of its own: Playwright's sync API allows one instance per thread, and this module's
    # page fixture holds one.
    done = subprocess.run([sys.executable, "-m", "mmet_mb.cli", "view", str(path), "--record", str(clip),
                           "--fps", "6", "--duration", "2"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("clip.mp4")
    with imageio.get_reader(clip) as reader:
        frames = [np.asarray(frame, float) for frame in reader]
    assert len(frames) == 12
    assert frames[0].shape == (720, 1280, 3)
    assert all(frame.max() > 100 for frame in frames)                     # the lit Earth, not black
    changed = np.abs(frames[-1] - frames[0]).max(axis=2) > 40
    assert changed.mean() > 1e-3, changed.mean()                           # thousands of pixels moved
