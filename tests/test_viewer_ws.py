"""Viewer, Python level: the viser server started on a free port with a small results file,
its scene nodes and GUI elements, playback stepping, live streaming and the error messages.

Truths used: the synthetic run of tests/viewer_support.py (analytic Kepler orbit of the thesis'
default orbit, rigidly spinning tether, exact body positions on a 4x finer pose grid) and that
orbit's numbers (r_apo = rp (1 + e) / (1 − e) = 1.0335e7 m for rp = 6.89e6 m, e = 0.2). Release runs (issue 7): a real
dumbbell_mmet release, checked against the conic equation of its stored elements and against
the analytic Kepler motion from them (mmet_mb.orbit.kepler_state_at).
"""

from __future__ import annotations

import math
import re
import time
import warnings

import numpy as np
import pytest
import viser

from viewer.app import ResultsViewer
from viewer.server import NonLoopbackHostWarning, is_loopback, make_server
from viewer.data import ResultsFileError, ResultsFileNotFoundError
from mmet_mb.orbit import conic_points as osculating_orbit_points
from viewer.live import LiveViewer
from viewer.plots import CURSOR_OFF, panel_layout, with_cursor
from viewer.ring import RingBuffer
from viewer.scene import SCENE_UNIT_M
from viewer.timeline import decimate_envelope
from viewer_support import (EARTH_RADIUS, MU, PERIOD, R_PERIGEE, chunks_from_dataset, make_results_dataset,
                            static_part, write_results_file)

pytestmark = pytest.mark.timeout(120)


@pytest.fixture
def results_file(tmp_path):
    return write_results_file(tmp_path / "run.nc", orbits=0.1, controller=True)


@pytest.fixture
def viewer(results_file):
    v = ResultsViewer(results_file, port=0, start=False)  # the test drives the loop with step()
    yield v
    v.close()


def node(v, name):
    handle = v.server.scene.get_handle_by_name(name)
    assert handle is not None, f"scene node {name} missing"
    return handle


# --- scene and GUI -------------------------------------------------------------------------------

def test_scene_nodes(viewer):
    assert viewer.port > 0 and viewer.url.startswith("http://127.0.0.1:")
    assert isinstance(node(viewer, "/world/earth"), viser.GlbHandle)   # the textured sphere
    for name in ("/world", "/world/orbit", "/world/trail", "/world/eci_axes", "/world/mmet",
                 "/world/mmet/motor", "/world/mmet/payload1", "/world/mmet/payload2"):
        node(viewer, name)
    assert node(viewer, "/world/mmet/mass_points").batched_positions.shape == (10, 3)
    # Two sub-spans of 7 points (rim, 5 mass points, payload face): 6 segments each, none between them.
    assert node(viewer, "/world/mmet/tether").points.shape == (12, 2, 3)
    # The orbit is the osculating ellipse: its points lie between perigee and apogee, rp (1 + e) / (1 − e).
    radii = np.linalg.norm(node(viewer, "/world/orbit").points, axis=1) * SCENE_UNIT_M
    assert radii.min() == pytest.approx(R_PERIGEE, rel=1e-4)
    assert radii.max() == pytest.approx(1.0335e7, rel=1e-4)


def test_cylinders_have_real_proportions(viewer):
    """Motor r = 2 m, h = 4 m along the body z axis; payload r = 1 m, h = 2 m along body x."""
    for name, radius, length, axis in (("motor", 2.0, 4.0, 2), ("payload1", 1.0, 2.0, 0)):
        v = node(viewer, f"/world/mmet/{name}").vertices * SCENE_UNIT_M
        extent = v.max(axis=0) - v.min(axis=0)
        assert extent[axis] == pytest.approx(length, rel=1e-5)
        others = [k for k in range(3) if k != axis]
        assert extent[others] == pytest.approx([2 * radius] * 2, rel=1e-2)


def test_gui_elements(viewer):
    p = viewer.player
    labels = {h.label for h in (p.gui_playing, p.gui_play_button, p.gui_time, p.gui_speed, p.gui_loop,
                                p.gui_follow, p.gui_view, p.gui_exaggeration, p.gui_body_size)}
    assert labels == {"Playing", "Play / pause", "Time [s]", "Speed [sim s / s]", "Loop", "Camera follow", "View",
                      "Tether scale ×", "Body size ×"}
    lo, hi = viewer.timeline.t_range()
    assert (p.gui_time.min, p.gui_time.max) == (lo, pytest.approx(hi))
    assert p.speed == pytest.approx(PERIOD / 60.0, rel=1e-3)  # one orbit per wall minute
    titles = [c.handle.title for c in p.plots.charts]
    # dψ/dt ≈ 4e-3 rad/s is shown in mrad/s (uPlot's tick labels keep three decimals).
    assert titles[:4] == ["Spin rate dψ/dt [mrad/s]", "Tether length [m]", "Axial displacement [m]", "Tension max [N]"]
    assert "Controller output u_ctrl (ΔL) [m]" in titles
    spin = p.plots.charts[0]
    assert spin.factor == 1e3 and np.nanmax(spin.handle.data[1]) == pytest.approx(1e3 * 5 * 2 * math.pi / PERIOD)
    content = p.gui_readout.content
    for key in ("**t**", "**Tn**", "**R**", "**dψ/dt**", "**L**", "**tension**"):
        assert key in content


def test_plots_only_for_variables_present(tmp_path):
    path = write_results_file(tmp_path / "plain.nc", orbits=0.05, controller=False)
    with ResultsViewer(path, port=0, start=False) as v:
        titles = [c.handle.title for c in v.player.plots.charts]
    assert not any("Controller" in t or "Tracking" in t or "Lyapunov" in t for t in titles)
    layout = {title: names for title, _, names in panel_layout(["psi_dot", "axial_m10", "axial_m2", "axial_P1", "L1"])}
    assert layout["Axial displacement"] == ["axial_P1", "axial_m2", "axial_m10"]  # natural order
    assert layout["Tether length"] == ["L1"]


# --- playback ------------------------------------------------------------------------------------

def test_playback_step_moves_the_bodies(viewer):
    p = viewer.player
    payload = node(viewer, "/world/mmet/payload1")
    tether = node(viewer, "/world/mmet/tether")
    before_pos, before_tether = np.array(payload.position), np.array(tether.points)
    p.gui_playing.value = True
    assert p.step(1.0)                              # one wall second
    assert p.t == pytest.approx(p.gui_speed.value, rel=1e-9)  # simulated seconds per wall second
    p.render(p.t)                                   # forced: read-out and slider are rate-limited
    assert not np.allclose(payload.position, before_pos)
    assert not np.allclose(tether.points, before_tether)
    assert p.gui_time.value == pytest.approx(p.t, abs=p.gui_time.step)
    assert f"{p.t:,.1f} s" in p.gui_readout.content


def test_pose_interpolation_against_the_exact_motion():
    """Between pose samples (poses every 79.5 s, the tether turns ~22° per sample) the interpolated
    payload stays within 20 m of the exact position; linear interpolation would be ~800 m off."""
    from viewer.data import arrays_from_dataset, geometry_from_dataset
    from viewer.timeline import Timeline
    ds = make_results_dataset(orbits=0.2, poses_per_orbit=100)
    fine = make_results_dataset(orbits=0.2, poses_per_orbit=400)
    tl = Timeline(geometry_from_dataset(ds), *arrays_from_dataset(ds))
    exact = fine["body_position"].values
    errors = [np.abs(tl.pose_at(t).com_m + tl.pose_at(t).body_offset_m - exact[k]).max()
              for k, t in enumerate(fine["t_pose"].values)]
    assert max(errors) < 20.0


def test_scrub_loop_and_stop_at_end(viewer):
    p = viewer.player
    lo, hi = viewer.timeline.t_range()
    p.gui_time.value = 0.5 * (lo + hi)              # as if the user dragged the slider
    p.step(0.0)
    expected = viewer.timeline.pose_at(0.5 * (lo + hi))
    k = p.settings.exaggeration
    assert node(viewer, "/world/mmet/payload1").position == pytest.approx(
        expected.body_offset_m[1] * k / SCENE_UNIT_M, rel=1e-6)
    p.gui_playing.value = True
    p.gui_loop.value = True
    p.step((hi - p.t) / p.speed + 2.0)              # runs past the end: wraps to the start
    assert lo <= p.t < hi and p.gui_playing.value
    p.gui_loop.value = False
    p.step((hi - lo) / p.speed * 1.5)
    assert p.t == hi and not p.gui_playing.value


def test_exaggeration_is_applied_per_child(viewer):
    p = viewer.player
    p.gui_exaggeration.value = 10.0
    p.gui_body_size.value = 100.0
    p.render(p.t)
    pose = viewer.timeline.pose_at(p.t)
    payload = node(viewer, "/world/mmet/payload1")
    assert payload.position == pytest.approx(pose.body_offset_m[1] * 10.0 / SCENE_UNIT_M, rel=1e-9)
    assert payload.scale == pytest.approx(1000.0)
    assert node(viewer, "/world/mmet").position == pytest.approx(pose.com_m / SCENE_UNIT_M)


def test_body_centred_view_is_true_scale_with_floating_origin(viewer):
    p = viewer.player
    chosen = p.gui_exaggeration.value
    p.gui_view.value = "Body-centred"
    p.render(p.t)
    pose = viewer.timeline.pose_at(p.t)
    assert p.gui_exaggeration.value == 1.0
    assert node(viewer, "/world").position == pytest.approx(-pose.com_m / SCENE_UNIT_M)
    assert node(viewer, "/world/mmet").position == pytest.approx(pose.com_m / SCENE_UNIT_M)
    assert node(viewer, "/world/mmet/payload1").position == pytest.approx(pose.body_offset_m[1] / SCENE_UNIT_M)
    p.gui_view.value = "Earth-centred"
    assert p.gui_exaggeration.value == chosen          # leaving the body view restores the exaggeration


def test_background_loop_runs_and_stops(results_file):
    v = ResultsViewer(results_file, port=0, fps=30.0)
    try:
        v.player.gui_playing.value = True
        time.sleep(0.6)
        # 30 fps for 0.6 s is 18 frames; 5 leaves room for a loaded 2-core machine and still
        # proves the thread loops rather than drawing once.
        assert v.player.frames_rendered >= 5 and v.player.render_errors == 0
        assert v.player.t > 0.0
    finally:
        v.close()
    assert v.player._thread is None


# --- helpers: orbit, plots, ring buffer ------------------------------------------------------------

def test_osculating_orbit_matches_spec_numbers():
    a = R_PERIGEE / 0.8
    v_p = math.sqrt(MU * (2 / R_PERIGEE - 1 / a))
    pts, closed = osculating_orbit_points(np.array([R_PERIGEE, 0, 0]), np.array([0, v_p, 0]), MU, 512)
    r = np.linalg.norm(pts, axis=1)
    assert closed
    assert r.min() == pytest.approx(6.89e6, rel=1e-9) and r.max() == pytest.approx(1.0335e7, rel=1e-9)
    hyper, closed = osculating_orbit_points(np.array([R_PERIGEE, 0, 0]), np.array([0, 1.5 * v_p, 0]), MU, 64)
    assert not closed and np.linalg.norm(hyper, axis=1).min() == pytest.approx(R_PERIGEE, rel=1e-3)


def test_plot_cursor_and_thinning():
    t = np.linspace(0.0, 100.0, 10001)
    y = np.sin(t)
    t_d, (y_d,) = decimate_envelope(t, [y], 600)
    assert len(t_d) <= 600 and y_d.max() == pytest.approx(1.0, abs=1e-3) and y_d.min() == pytest.approx(-1.0, abs=1e-3)
    x, y_c, cursor = with_cursor(t_d, [y_d], 42.0)
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(y_c)) and np.all(np.diff(x) >= 0)
    on = np.flatnonzero(cursor > CURSOR_OFF)
    assert x[on].tolist() == [42.0, 42.0] and cursor[on].tolist() == [0.0, 1.0]
    with_nan = y_d.copy()
    with_nan[5:9] = np.nan
    assert np.all(np.isfinite(with_cursor(t_d, [with_nan], 42.0)[1]))


def test_ring_buffer_keeps_last_frames_and_old_views_stay_valid():
    ring = RingBuffer(5, "t")
    ring.append({"t": np.arange(3.0), "x": np.arange(3.0) * 10})
    view = ring.view()
    for start in range(3, 40, 2):
        ring.append({"t": np.array([start, start + 1.0]), "x": np.array([start, start + 1.0]) * 10})
    assert len(ring) == 5 and ring.view()["t"].tolist() == [36.0, 37.0, 38.0, 39.0, 40.0]
    assert view["t"].tolist() == [0.0, 1.0, 2.0]     # an old snapshot is not overwritten
    ring.append({"t": np.array([40.0, 41.0]), "x": np.array([0.0, 410.0])})  # repeated first sample dropped
    assert ring.view()["t"][-2:].tolist() == [40.0, 41.0] and ring.view()["x"][-2:].tolist() == [400.0, 410.0]
    ring.append({"t": np.arange(42.0, 61.0), "x": np.zeros(19)})             # a chunk larger than the ring
    assert ring.view()["t"].tolist() == [56.0, 57.0, 58.0, 59.0, 60.0]


# --- live ----------------------------------------------------------------------------------------

def test_live_viewer_streams_synthetic_chunks():
    ds = make_results_dataset(orbits=0.5, controller=True)
    chunks = chunks_from_dataset(ds, 50)
    live = LiveViewer(static_part(ds), port=0, max_frames=20)
    try:
        costs = []
        for chunk in chunks:
            t0 = time.perf_counter()
            assert live.push(chunk) is True
            costs.append(time.perf_counter() - t0)
            time.sleep(0.005)
        deadline = time.time() + 5.0
        while live.player.t < ds["t"].values[-1] and time.time() < deadline:
            time.sleep(0.05)
        lo, hi = live.timeline.t_range()
        assert hi == pytest.approx(ds["t_pose"].values[-1])
        assert len(live.timeline.poses) == 20                 # the last N frames stay scrubbable
        assert lo == pytest.approx(ds["t_pose"].values[-20])
        assert live.player.t == pytest.approx(hi)             # "Follow latest" chases the head
        assert live.player.plots is not None and live.player.render_errors == 0
        assert float(np.median(costs)) < 5e-3                 # push only copies (measured ~0.1–0.3 ms)
        assert live.push({"t": "garbage"}) is True            # a bad chunk never reaches the simulation
        live.player.request_stop()                            # what the "Stop simulation" button does
        assert live.push(chunks[-1]) is False                 # "Stop simulation" ends the run cleanly
    finally:
        live.close()


def test_live_frames_with_nothing_new_are_not_forced_full_renders():
    """Between chunks (and after the run) nothing moves: the render loop draws nothing, only the
    rate-limited read-out catches up with the time drawn. A forced full frame there (orbit, trail,
    slider and plots all redrawn) was what made live mode cost +21 % on rigid_mmet Tn = 40."""
    ds = make_results_dataset(orbits=0.2, controller=True)
    live = LiveViewer(static_part(ds), port=0, max_frames=200)
    try:
        for chunk in chunks_from_dataset(ds, 10):
            assert live.push(chunk)
            time.sleep(0.02)
        t_end = ds["t_pose"].values[-1]
        deadline = time.time() + 10.0
        while live.player._rendered_t != t_end and time.time() < deadline:
            time.sleep(0.05)
        calls = []
        render = live.player.render
        live.player.render = lambda t, rng=None, *, force=True: calls.append(force) or render(t, rng, force=force)
        time.sleep(1.0)        # 30 frames of nothing new
        assert calls == []
        assert f"{t_end:,.1f} s" in live.player.gui_readout.content    # caught up (10 Hz)
        assert live.player.render_errors == 0
    finally:
        live.close()


def test_several_series_at_once_match_one_by_one_interpolation():
    """``values_at`` (one search for all names, every frame's tension colours) against numpy's interp."""
    from viewer.data import arrays_from_dataset, geometry_from_dataset
    from viewer.timeline import Timeline
    ds = make_results_dataset(orbits=0.05, controller=True)
    tl = Timeline(geometry_from_dataset(ds), *arrays_from_dataset(ds))
    names = ["axial_m1", None, "psi_dot", "no_such_series", "L1"]
    ts = ds["t"].values
    for t in (ts[0] - 5.0, ts[0], 0.37 * ts[-1], ts[7], ts[-1], ts[-1] + 5.0):
        got = tl.values_at(names, t)
        want = [np.nan if n is None or n not in ds else np.interp(t, ts, ds[n].values) for n in names]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)


# --- errors and host -----------------------------------------------------------------------------

def test_missing_file_is_a_one_line_error(tmp_path):
    missing = tmp_path / "nope.nc"
    with pytest.raises(ResultsFileNotFoundError) as info:
        ResultsViewer(missing, port=0)
    assert isinstance(info.value, FileNotFoundError) and isinstance(info.value, ValueError)
    assert str(missing) in str(info.value) and "\n" not in str(info.value)


def test_malformed_files_are_one_line_errors(tmp_path):
    garbage = tmp_path / "garbage.nc"
    garbage.write_bytes(b"this is not netcdf")
    with pytest.raises(ResultsFileError, match="cannot be read as a NetCDF results file") as info:
        ResultsViewer(garbage, port=0)
    assert "\n" not in str(info.value) and str(garbage) in str(info.value)
    no_poses = tmp_path / "no_poses.nc"
    make_results_dataset(orbits=0.02).drop_vars(["body_position"]).to_netcdf(no_poses)
    with pytest.raises(ResultsFileError) as info:
        ResultsViewer(no_poses, port=0)
    assert "missing variables body_position" in str(info.value) and str(no_poses) in str(info.value)
    no_mu = tmp_path / "no_mu.nc"
    ds = make_results_dataset(orbits=0.02)
    del ds.attrs["mu"]
    ds.to_netcdf(no_mu)
    with pytest.raises(ResultsFileError, match="attributes mu"):
        ResultsViewer(no_mu, port=0)
    with pytest.raises(ResultsFileError, match="strictly increasing"):
        ResultsViewer(make_results_dataset(orbits=0.02).isel(t=[0, 2, 1]), port=0)
    with pytest.raises(ResultsFileError, match="expected a results file path"):
        ResultsViewer(42, port=0)


def test_loopback_default_and_warning_otherwise(monkeypatch):
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.5") and not is_loopback("example.org")
    import viser

    class FakeServer:  # the warning is the point; do not bind a public address in a test
        def __init__(self, host, port, verbose):
            self.gui = type("G", (), {"configure_theme": lambda *a, **k: None,
                                      "main_panel": type("M", (), {"dock_right": lambda self: None})()})()

    monkeypatch.setattr(viser, "ViserServer", FakeServer)
    with pytest.warns(NonLoopbackHostWarning, match="0.0.0.0"):
        make_server("0.0.0.0", 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        make_server("127.0.0.1", 0)


# --- with the real simulation core -----------------------------------------------------------------

def test_real_results_file_from_mmet_mb(tmp_path):
    mmet_mb = pytest.importorskip("mmet_mb")
    results = mmet_mb.simulate(mmet_mb.build("rigid_mmet", mmet_mb.Parameters()), orbits=0.05)
    path = results.save(tmp_path / "real.nc")
    with ResultsViewer(path, port=0, start=False) as v:
        assert v.timeline.t_range()[1] == pytest.approx(0.05 * results.ds.attrs["orbital_period_s"], rel=1e-6)
        node(v, "/world/mmet/payload1")
        before = np.array(node(v, "/world/mmet/payload1").position)
        v.player.gui_playing.value = True
        v.player.step(1.0)
        assert not np.allclose(node(v, "/world/mmet/payload1").position, before)


def test_live_viewer_as_simulate_callback():
    mmet_mb = pytest.importorskip("mmet_mb")
    from mmet_mb.results import static_dataset
    scene = mmet_mb.build("dumbbell_mmet", mmet_mb.Parameters())
    with LiveViewer(static_dataset(scene), port=0) as live:
        results = mmet_mb.simulate(scene, orbits=0.05, on_chunk=live.push)
        assert live.chunks_pushed >= 1 and live.push_errors == 0
        assert live.timeline.t_range()[1] == pytest.approx(results.t[-1])
        deadline = time.time() + 5.0
        while live.player.frames_rendered == 0 and time.time() < deadline:
            time.sleep(0.05)
        assert live.player.frames_rendered >= 1 and live.player.render_errors == 0
        assert node(live, "/world/mmet/payload1") is not None


# --- release runs (issue 7: "after the release the payloads keep moving and their new osculating
# orbits are drawn") --------------------------------------------------------------------------------

RELEASE_BODIES = ("payload1", "payload2", "facility")


@pytest.fixture(scope="module")
def release_file(tmp_path_factory):
    """A real release run: dumbbell_mmet cut at t = 2000 s (ψ ≈ 1.6 rad, tether near the local
    horizontal), then 0.3 orbit of free flight (~0.3 s to simulate)."""
    mmet_mb = pytest.importorskip("mmet_mb")
    from mmet_mb.release import ReleaseAt, simulate_with_release
    results = simulate_with_release("dumbbell_mmet", mmet_mb.Parameters(), release=ReleaseAt(2000.0),
                                    after_orbits=0.3)
    return results.save(tmp_path_factory.mktemp("release") / "release.nc")


@pytest.fixture
def release_viewer(release_file):
    v = ResultsViewer(release_file, port=0, start=False)
    yield v
    v.close()


def scrub(v, t: float) -> None:
    """What dragging the time slider does, then one frame of the render loop."""
    v.player.gui_time.value = t
    v.player.step(0.0)


def test_release_orbits_appear_after_the_cut_and_the_tether_hides(release_viewer, release_file):
    import xarray as xr
    with xr.open_dataset(release_file) as ds:
        attrs = dict(ds.attrs)
    v = release_viewer
    t_release = v.timeline.geometry.release.time_s
    assert t_release == 2000.0                                        # ReleaseAt(2000.0) in the fixture
    # The read-out as formatted from the stored attributes (radii in km, thousands separated).
    cut = f"at t = {t_release:,.1f} s"
    payload1 = (f"payload1 (orange): r_per {attrs['release_payload1_r_per_m'] / 1e3:,.0f} km, "
                f"r_apo {attrs['release_payload1_r_apo_m'] / 1e3:,.0f} km")
    orbits = [node(v, f"/world/release/orbit_{b}") for b in RELEASE_BODIES]
    tether = node(v, "/world/mmet/tether")
    for t, released in ((t_release - 500.0, False), (t_release, False), (t_release + 1.0, True),
                        (t_release + 1500.0, True), (t_release - 100.0, False)):   # the last: scrubbing back
        scrub(v, t)
        assert [o.visible for o in orbits] == [released] * 3, t
        assert tether.visible is not released, t
        assert node(v, "/world/orbit").visible is not released, t   # the CoM's orbit gives way to the new ones
        assert np.all(np.isfinite(tether.points)), t                  # NaN never reaches the browser
        readout = v.player.gui_readout.content.replace("**", "")      # as the page shows the markdown
        assert (f"released {cut}" in readout) is released, readout
        assert (f"release {cut}" in readout) is not released, readout
        if released:
            assert payload1 in readout
            assert "nan" not in readout and "dψ/dt" not in readout     # no tether values after the cut
    assert v.player.render_errors == 0


def test_release_orbits_lie_on_the_conic_of_the_release_elements(release_viewer, release_file):
    """Truth: the conic equation r = p / (1 + e cos ν) in the perifocal frame of the stored elements
    (release_<body>_a_m, _e, _i_rad, _raan_rad, _argp_rad), perigee and apogee radii r_per, r_apo
    from the attributes; the vertices are float32 scene units, so 1e-6 relative."""
    import xarray as xr

    from mmet_mb.orbit import perifocal_to_eci
    v = release_viewer
    with xr.open_dataset(release_file) as ds:
        attrs = dict(ds.attrs)
    scrub(v, 3000.0)
    for body in RELEASE_BODIES:
        g = lambda k: float(attrs[f"release_{body}_{k}"])  # noqa: E731
        handle = node(v, f"/world/release/orbit_{body}")
        assert handle.closed and len(handle.points) >= 256
        pts = np.asarray(handle.points, np.float64) * SCENE_UNIT_M
        radii = np.linalg.norm(pts, axis=1)
        assert radii.min() == pytest.approx(g("r_per_m"), rel=1e-6)
        assert radii.max() == pytest.approx(g("r_apo_m"), rel=1e-6)
        assert np.all(radii >= g("r_per_m") * (1 - 1e-6)) and np.all(radii <= g("r_apo_m") * (1 + 1e-6))
        perifocal = pts @ perifocal_to_eci(g("i_rad"), g("raan_rad"), g("argp_rad"))
        a, e = g("a_m"), g("e")
        nu = np.arctan2(perifocal[:, 1], perifocal[:, 0])
        conic = a * (1 - e * e) / (1 + e * np.cos(nu))
        assert np.max(np.abs(radii / conic - 1.0)) < 1e-6
        assert np.max(np.abs(perifocal[:, 2])) < 1e-6 * a               # in the orbit plane
    # the cut at ψ ≈ π/2 (tether near the local horizontal) gives payload 2 the larger orbit, payload 1 the smaller
    assert attrs["release_payload2_r_apo_m"] > attrs["release_facility_r_apo_m"] > attrs["release_payload1_r_apo_m"]


def test_bodies_ride_on_their_new_orbits_after_the_exaggeration_fades(release_viewer, release_file):
    """After the cut the payloads follow their own Kepler orbits (truth: mmet_mb.orbit.kepler_state_at
    from the stored release elements; the free flight of point masses is Kepler up to the integrator,
    the viewer's gravity-aware interpolation between 80 s pose samples adds ~2 m). Exaggeration fades
    from k to ×1 over RELEASE_FADE_ORBITS orbits, so then the drawn position is the true one."""
    import xarray as xr

    from mmet_mb.orbit import kepler_state_at
    from viewer.data import RELEASE_ELEMENT_KEYS
    from viewer.scene import RELEASE_FADE_ORBITS, release_exaggeration
    v = release_viewer
    with xr.open_dataset(release_file) as ds:
        attrs = dict(ds.attrs)
    t_release, k = attrs["release_time_s"], v.player.settings.exaggeration
    assert k > 1.0
    fade_s = RELEASE_FADE_ORBITS * PERIOD
    mmet = node(v, "/world/mmet")

    def drawn_offset(body):
        return np.asarray(node(v, f"/world/mmet/{body}").position) * SCENE_UNIT_M

    scrub(v, t_release + 1e-3)                                        # just after the cut: still ×k
    assert np.linalg.norm(drawn_offset("payload1")) / np.linalg.norm(
        v.timeline.pose_at(v.player.t).body_offset_m[1]) == pytest.approx(k, rel=1e-4)
    scrub(v, t_release + 0.5 * fade_s)                                # halfway: between
    assert release_exaggeration(k, v.player.t, t_release, fade_s) == pytest.approx(0.5 * (k + 1.0))
    assert np.linalg.norm(drawn_offset("payload1")) / np.linalg.norm(
        v.timeline.pose_at(v.player.t).body_offset_m[1]) == pytest.approx(0.5 * (k + 1.0), rel=1e-9)
    for t in (t_release + fade_s + 123.4, t_release + 2000.0 + 37.0):  # true scale, between pose samples
        scrub(v, t)
        for body in ("payload1", "payload2"):
            elements = [attrs[f"release_{body}_{key}"] for key in RELEASE_ELEMENT_KEYS]
            exact, _ = kepler_state_at(v.player.t - t_release, *elements, attrs["release_mu"])
            drawn = np.asarray(mmet.position) * SCENE_UNIT_M + drawn_offset(body)
            assert np.linalg.norm(drawn - exact[0]) < 20.0, (body, t)
    assert v.player.render_errors == 0


def test_camera_follow_keeps_the_centre_of_mass_after_the_cut(release_file):
    """After "Fly to system", follow stays on the CoM of all bodies (on the old orbit through the cut)."""
    from viewer_support import DrainingClient
    v = ResultsViewer(release_file, port=0, start=False)
    client = DrainingClient(v.port)
    try:
        deadline = time.time() + 5.0
        while not v.server.get_clients() and time.time() < deadline:
            time.sleep(0.02)
        assert v.server.get_clients()
        v.player.fly_to("system")                         # what the "Fly to system" button does
        time.sleep(1.1)                                   # FOLLOW_SETTLE_S after a (re)placement
        for t in (1000.0, 3000.0, 4200.0):
            scrub(v, t)
            com = v.timeline.pose_at(v.player.t).com_m / SCENE_UNIT_M
            for c in v.server.get_clients().values():
                assert np.asarray(c.camera.look_at) == pytest.approx(com, abs=1e-6)
                assert np.all(np.isfinite(c.camera.position))
        assert v.player.render_errors == 0
    finally:
        client.close()
        v.close()


def test_live_release_run_draws_the_new_orbits_after_the_cut(tmp_path):
    """Issue 17, "Live release: after the cut the payloads' new orbits appear". A rigid_mmet run cut at
    t = 300 s, streamed with simulate_with_release(..., on_chunk=live.push) as ``mmet-mb live
    --release-at-time 300`` does. Truths: the same run without a caller (streaming computes nothing:
    bit-identical), its merged results (the stream carries the same pose samples on the same time axis),
    the playback of that file (the same orbit nodes, "as playback does") and the release elements'
    perigee and apogee radii (float32 vertices: 1e-6 relative)."""
    mmet_mb = pytest.importorskip("mmet_mb")
    from mmet_mb.release import ReleaseAt, simulate_with_release
    from mmet_mb.results import static_dataset
    params = mmet_mb.Parameters()

    def release_run(on_chunk=None):
        return simulate_with_release("rigid_mmet", params, release=ReleaseAt(300.0), after_orbits=0.05,
                                     on_chunk=on_chunk)

    with LiveViewer(static_dataset(mmet_mb.build("rigid_mmet", params)), port=0) as live:
        results = release_run(live.push)
        assert live.chunks_pushed >= 2 and live.push_errors == 0
        ds = results.ds
        plain = release_run().ds
        for name in ("t", "t_pose", "body_position", "body_quaternion", "r_com", "eps_payload1"):
            np.testing.assert_array_equal(ds[name].values, plain[name].values, err_msg=name)
        assert ds.attrs["release_payload1_a_m"] == plain.attrs["release_payload1_a_m"]
        poses = live.timeline.poses.view()                    # what the viewer holds, across the cut
        np.testing.assert_array_equal(poses["t_pose"], ds["t_pose"].values)
        np.testing.assert_array_equal(poses["body_position"], ds["body_position"].transpose("t_pose", "body", "xyz").values)
        t_release, t_end = ds.attrs["release_time_s"], float(ds["t_pose"].values[-1])
        assert live.timeline.geometry.release.time_s == t_release == 300.0
        deadline = time.time() + 10.0
        while (live.player._rendered_t != t_end or live.player.scene.release is None) and time.time() < deadline:
            time.sleep(0.05)
        assert live.player._rendered_t == t_end > t_release and live.player.render_errors == 0
        assert not node(live, "/world/mmet/tether").visible                  # the tether is cut
        assert not node(live, "/world/orbit").visible                        # the CoM's orbit gives way
        playback = ResultsViewer(results.save(tmp_path / "release.nc"), port=0, start=False)
        try:
            for body in RELEASE_BODIES:
                orbit = node(live, f"/world/release/orbit_{body}")
                assert orbit.visible, body
                np.testing.assert_array_equal(orbit.points, node(playback, f"/world/release/orbit_{body}").points)
                radii = np.linalg.norm(np.asarray(orbit.points, float) * SCENE_UNIT_M, axis=1)
                assert radii.min() == pytest.approx(ds.attrs[f"release_{body}_r_per_m"], rel=1e-6)
                assert radii.max() == pytest.approx(ds.attrs[f"release_{body}_r_apo_m"], rel=1e-6)
        finally:
            playback.close()
        cut = f"released at t = {t_release:,.1f} s"      # the read-out refreshes at 10 Hz: wait for one
        while cut not in live.player.gui_readout.content.replace("**", "") and time.time() < deadline:
            time.sleep(0.05)
        assert cut in live.player.gui_readout.content.replace("**", ""), live.player.gui_readout.content


def test_live_release_on_a_condition_streams_the_search_up_to_the_cut():
    """A ψ-condition release: the search runs past its event and the approach re-runs are not streamed;
    the viewer still holds one time axis through the cut, every pose sample as the merged results store
    it (truth: the results of the same run without a caller, bit-identical)."""
    mmet_mb = pytest.importorskip("mmet_mb")
    from mmet_mb.release import ReleaseWhen, simulate_with_release
    from mmet_mb.results import static_dataset
    params, condition = mmet_mb.Parameters(), ReleaseWhen(psi=0.0, theta_window=(-math.pi, math.pi))

    def release_run(on_chunk=None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")       # payload 2's low perigee: not what is tested here
            return simulate_with_release("dumbbell_mmet", params, orbits=1.0, release=condition, after_orbits=0.1,
                                         on_chunk=on_chunk).ds

    with LiveViewer(static_dataset(mmet_mb.build("dumbbell_mmet", params)), port=0) as live:
        ds = release_run(live.push)
        plain = release_run()
        for name in ("t", "t_pose", "body_position"):
            np.testing.assert_array_equal(ds[name].values, plain[name].values, err_msg=name)
        poses = live.timeline.poses.view()
        np.testing.assert_array_equal(poses["t_pose"], ds["t_pose"].values)
        np.testing.assert_array_equal(poses["body_position"], ds["body_position"].transpose("t_pose", "body", "xyz").values)
        assert live.timeline.geometry.release.time_s == ds.attrs["release_time_s"] and live.push_errors == 0


def test_ring_buffer_drops_samples_past_the_cut_and_old_views_stay_valid():
    """A release search runs past its event: the live timeline forgets the tethered samples after it."""
    ring = RingBuffer(8, "t")
    ring.append({"t": np.arange(6.0), "x": np.arange(6.0) * 10})
    old = ring.view()
    ring.drop_after(3.5)
    assert list(ring.view()["t"]) == [0.0, 1.0, 2.0, 3.0]
    ring.append({"t": np.array([3.0, 4.25, 5.0]), "x": np.array([-1.0, -2.0, -3.0])})   # 3.0 repeats: dropped
    assert list(ring.view()["t"]) == [0.0, 1.0, 2.0, 3.0, 4.25, 5.0]
    assert list(ring.view()["x"]) == [0.0, 10.0, 20.0, 30.0, -2.0, -3.0]
    assert list(old["x"]) == [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]          # a view handed out before is intact


def test_escape_orbit_from_release_attributes_is_an_open_branch():
    """A hyperbolic payload (e = 1.2) gives an open conic through its perigee; a body with missing
    elements is left out."""
    from viewer.data import release_from_attrs
    r_p, e = 7.0e6, 1.2
    attrs = {"release_time_s": 10.0, "release_rows": "system,payload1,payload2",
             **{f"release_payload1_{k}": v for k, v in dict(a_m=-r_p / (e - 1.0), e=e, i_rad=0.3, raan_rad=0.2,
                                                             argp_rad=0.1, nu_rad=0.5, r_per_m=r_p).items()},
             "release_payload2_a_m": 8e6}
    release = release_from_attrs(attrs, MU)
    assert [o.body for o in release.orbits] == ["payload1"]
    orbit = release.orbits[0]
    radii = np.linalg.norm(orbit.points_m, axis=1)
    assert not orbit.closed and radii.min() == pytest.approx(r_p, rel=1e-4) and radii.min() >= r_p * (1 - 1e-12)


def test_cli_view_serves_a_release_run(release_file):
    """``mmet-mb view release.nc`` (viewer.app.main_view): prints its URL, serves the page, and
    Ctrl-C ends it with status 0."""
    import queue
    import signal
    import subprocess
    import sys
    import threading
    import urllib.request
    # A process started in the background by a non-interactive shell inherits SIGINT as *ignored*, and
    # Python then installs no KeyboardInterrupt handler; restore it so the test sees what a terminal does.
    program = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
               "from mmet_mb.cli import main; sys.exit(main())")
    proc = subprocess.Popen([sys.executable, "-c", program,
                             "view", str(release_file), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stdout], daemon=True).start()
    try:
        url, deadline = None, time.time() + 60.0
        while url is None and time.time() < deadline and proc.poll() is None:
            try:
                line = lines.get(timeout=0.5)
            except queue.Empty:
                continue
            if line.startswith("mmet-mb viewer: "):
                url = line.split()[2]
        assert url is not None and url.startswith("http://127.0.0.1:"), proc.stderr.read() if proc.poll() else url
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read(4096).lower()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0
        assert "Traceback" not in proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


# --- the Earth and the camera framing (issue 17) -------------------------------------------------

def test_textured_earth_maps_the_natural_earth_image_by_longitude_and_latitude():
    """The sphere has the Earth's radius; u runs with longitude from −180° and v with latitude
    from the south pole, so (u, v) = (0.5, 0.5) is Greenwich on the equator, on +X at t = 0; the
    Earth turns at 7.2921e-5 rad/s, once per sidereal day (86 164.1 s)."""
    from PIL import Image

    from viewer.earth import earth_image_path, earth_rotation_wxyz, textured_earth
    from viewer.timeline import quat_to_matrix
    radius = EARTH_RADIUS / SCENE_UNIT_M
    mesh = textured_earth(radius)
    assert mesh is not None, "cartopy's Natural Earth image is a declared dependency"
    assert np.linalg.norm(mesh.vertices, axis=1) == pytest.approx(radius, rel=1e-12)
    uv = mesh.visual.uv
    lon = np.arctan2(mesh.vertices[:, 1], mesh.vertices[:, 0])
    lat = np.arcsin(np.clip(mesh.vertices[:, 2] / radius, -1, 1))
    inner = (uv[:, 0] > 1e-9) & (uv[:, 0] < 1 - 1e-9)       # the doubled seam column is ±180°
    assert uv[inner, 0] == pytest.approx((lon[inner] + np.pi) / (2 * np.pi), abs=1e-9)
    assert uv[:, 1] == pytest.approx(lat / np.pi + 0.5, abs=1e-9)
    assert Image.open(earth_image_path()).size == (720, 360)   # equirectangular: 2:1
    sidereal_day_s = 86164.0905
    assert quat_to_matrix(earth_rotation_wxyz(sidereal_day_s / 4)) @ np.array([1.0, 0, 0]) == pytest.approx(
        [0.0, 1.0, 0.0], abs=1e-4)


def test_fit_view_keeps_every_point_inside_the_field_of_view():
    """Truth: the angle of each framed point from the camera axis, vertically and horizontally,
    against the half-angles of a 50° vertical field of view at aspect 0.84, with the margin."""
    from viewer.camera import FIT_MARGIN, FOV_RAD, fit_view
    rng = np.random.default_rng(1)
    points = rng.normal(size=(500, 3)) * [8.0, 5.0, 1.0] + [-1.7, 0.3, 0.0]
    direction = np.array([0.0, -0.57, 0.82])
    aspect = 0.84
    position, look_at = fit_view(points, direction, aspect)
    forward = (look_at - position) / np.linalg.norm(look_at - position)
    right = np.cross(forward, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = points - position
    depth = rel @ forward
    tan_x, tan_y = np.abs(rel @ right) / depth, np.abs(rel @ up) / depth
    assert np.all(depth > 0)
    assert tan_x.max() <= np.tan(FOV_RAD / 2) * aspect * FIT_MARGIN * (1 + 1e-9)
    assert tan_y.max() <= np.tan(FOV_RAD / 2) * FIT_MARGIN * (1 + 1e-9)
    # tight: some point touches one of the two margins
    assert max(tan_x.max() / (np.tan(FOV_RAD / 2) * aspect), tan_y.max() / np.tan(FOV_RAD / 2)) == pytest.approx(
        FIT_MARGIN, rel=1e-6)


def test_fly_to_system_and_back_move_the_camera_target(viewer):
    """The overview looks at the orbit's middle, well away from the system; "Fly to system" looks at
    the CoM from a few drawn tether spans; "Back to overview" returns to the overview target."""
    from viewer.camera import OVERVIEW, SYSTEM
    from viewer_support import DrainingClient
    client = DrainingClient(viewer.port)
    try:
        deadline = time.time() + 5.0
        while not viewer.server.get_clients() and time.time() < deadline:
            time.sleep(0.02)
        (c,) = viewer.server.get_clients().values()
        # the client is listed before its on_connect callback (which places the camera) has run
        while c.client_id not in viewer.player.cameras._placed_aspect and time.time() < deadline:
            time.sleep(0.02)
        com = viewer.timeline.pose_at(viewer.player.t).com_m / SCENE_UNIT_M
        overview = np.array(c.camera.look_at)
        a = R_PERIGEE / (1 - 0.2) / SCENE_UNIT_M
        assert np.linalg.norm(overview - com) > 0.5 * a          # framed on the whole orbit, not the system
        assert np.linalg.norm(np.array(c.camera.position) - overview) > 2 * a
        viewer.player.fly_to(SYSTEM)
        assert np.array(c.camera.look_at) == pytest.approx(com, abs=1e-9)
        half_span = viewer.player._drawn_half_span()
        assert 2 * half_span < np.linalg.norm(np.array(c.camera.position) - com) < 20 * half_span
        viewer.player.fly_to(OVERVIEW)
        assert np.array(c.camera.look_at) == pytest.approx(overview, abs=1e-6)
    finally:
        client.close()


def test_every_trace_is_named_with_its_unit(viewer):
    """Issue 17: legend names with the units of docs/model.md §4 (axial displacements in m, e in rad,
    ec and s in rad/s, V in rad²/s², dV/dt in rad²/s³); a panel shown in milli units says so per trace."""
    charts = {c.handle.title: [series["label"] for series in c.handle.series] for c in viewer.player.plots.charts}
    assert charts["Axial displacement [m]"] == (["t [s]", "P1 [m]", "P2 [m]"] + [f"m{i} [m]" for i in range(1, 11)]
                                                + ["now"])
    assert charts["Spin rate dψ/dt [mrad/s]"] == ["t [s]", "dψ/dt [mrad/s]", "now"]
    assert charts["Tether length [m]"] == ["t [s]", "L1 [m]", "L2 [m]", "L_cmd [m]", "now"]
    # e = 1e-3 sin(2πt/900 s) in the synthetic run: spread 2e-3 rad, shown in milli units
    (tracking,) = [labels for title, labels in charts.items() if title.startswith("Tracking error")]
    assert tracking == ["t [s]", "e [mrad]", "ec [mrad/s]", "s [mrad/s]", "now"]
    (lyapunov,) = [labels for title, labels in charts.items() if title.startswith("Lyapunov")]
    assert all(re.fullmatch(r"(V|dV/dt) \[(1e-\d+ )?rad²/s[²³]\]", label) for label in lyapunov[1:-1]), lyapunov


# --- deformation exaggeration and tension colours (issue 17) --------------------------------------

def _bent_chain(n: int = 5, span_m: float = 50_000.0, bend_m: float = 12.0):
    """A hub at the origin, a rim 2 m out on +x, n mass points on a sine bend of amplitude bend_m
    laterally (+y) and a stretch growing along the chain; the payload face at span_m."""
    from viewer.data import Geometry
    f = np.arange(1, n + 1) / (n + 1)
    s = 2.0 + f * (span_m - 2.0) + 3.0 * np.sin(np.pi * f)          # uneven stretch, metres
    chain = np.column_stack([s, bend_m * np.sin(np.pi * f), np.zeros(n)])
    tether = np.vstack([[2.0, 0, 0], chain, [span_m, 0, 0]])
    bodies = np.vstack([[0.0, 0, 0], chain, [span_m + 1.0, 0.2, 0]])  # hub, mass points, payload
    names = ("motor",) + tuple(f"m{i}" for i in range(1, n + 1)) + ("payload1",)
    geometry = Geometry(names, ("cylinder",) + ("point",) * n + ("cylinder",), np.zeros(n + 2), np.zeros(n + 2),
                        np.tile([0.0, 0, 1], (n + 2, 1)), np.ones(n + 2, int), MU, EARTH_RADIUS, PERIOD, "test", "")
    straight = np.column_stack([2.0 + f * (span_m - 2.0), np.zeros(n), np.zeros(n)])
    return geometry, bodies, tether, straight


def test_deformation_scales_bending_and_uneven_stretch_about_the_rigid_line():
    """Truth: the chain's own construction. Laid out at first on the straight, evenly spaced line,
    then bent by y = 12 m sin(πf) with 3 m sin(πf) of extra stretch; drawn ×D, the lateral offsets
    are D·12 m sin(πf) and the axial offsets from even spacing D·3 m sin(πf); the rim and the
    payload face (the chord's ends) stay where they are, and ×1 is the true pose."""
    from viewer.deformation import chain_layout, exaggerate_deformation
    geometry, bodies, tether, straight = _bent_chain()
    first_tether = np.vstack([[2.0, 0, 0], straight, [50_000.0, 0, 0]])
    first_bodies = np.vstack([[0.0, 0, 0], straight, [50_001.0, 0.0, 0]])
    layout = chain_layout(geometry, first_bodies, first_tether)
    assert layout is not None and layout.hub == 0
    same_bodies, same_tether = exaggerate_deformation(layout, bodies, tether, 1.0)
    assert np.array_equal(same_bodies, bodies) and np.array_equal(same_tether, tether)
    f = np.arange(1, 6) / 6
    for factor in (100.0, 1000.0):
        drawn_bodies, drawn_tether = exaggerate_deformation(layout, bodies, tether, factor)
        assert drawn_tether[[0, -1]] == pytest.approx(tether[[0, -1]], abs=1e-9)
        assert drawn_tether[1:-1, 1] == pytest.approx(factor * 12.0 * np.sin(np.pi * f), rel=1e-9)
        assert drawn_tether[1:-1, 0] - straight[:, 0] == pytest.approx(factor * 3.0 * np.sin(np.pi * f), rel=1e-9)
        assert drawn_bodies[1:-1] == pytest.approx(drawn_tether[1:-1], rel=1e-12)   # mass points ride along
        assert drawn_bodies[0] == pytest.approx(bodies[0])                          # the hub stays
        assert drawn_bodies[-1, 1] == pytest.approx(factor * 0.2, rel=1e-9)          # payload swing, ×D


def test_segment_tensions_of_a_uniformly_stretched_tether(viewer):
    """Truth: the synthetic tether is stretched uniformly by L1 − L0 over L0 = 50 km, so every
    segment of sub-span 1 carries E·A·(L1 − L0)/L0 with the default E = 113 GPa and
    A = π (0.005² − 0.0025²) m²; the strength marked is 3 GPa · A = 176.7 kN."""
    from viewer.tension import axial_name
    tension = viewer.player.tension
    assert tension is not None
    assert [axial_name(n) for n in ("1:rim", "1:m3", "2:payload")] == [None, "axial_m3", "axial_P2"]
    area = math.pi * (0.005**2 - 0.0025**2)
    assert tension.strength_N == pytest.approx(3e9 * area, rel=1e-12)
    t = 0.5 * sum(viewer.timeline.t_range())
    pose = viewer.timeline.pose_at(t)
    segments = tension.tensions(pose.tether_offset_m, lambda name: viewer.timeline.value_at(name, t))
    l1 = viewer.timeline.value_at("L1", t)
    expected = 113e9 * area * (l1 - 50_000.0) / 50_000.0
    assert len(segments) == 12
    # interpolated poses and series between samples: 1e-3 relative
    assert segments[:6] == pytest.approx(np.full(6, expected), rel=1e-3)
    assert "176.7 kN" in tension.colour_bar_html()
    viewer.player.render(t)
    colours = np.asarray(node(viewer, "/world/mmet/tether").colors)
    assert colours.shape == (12, 2, 3) and len({tuple(c) for c in colours.reshape(-1, 3)}) > 1


def test_record_options_are_checked_before_any_work():
    """``--record`` options out of range are one-line errors naming the option and its range."""
    from mmet_mb.errors import ParameterError
    from viewer.record import check_record_options
    assert check_record_options(30.0, 20.0, 1280, 720) == 600
    for args, name in (((0.0, 20.0, 1280, 720), "--fps"), ((30.0, -1.0, 1280, 720), "--duration"),
                       ((30.0, 20.0, 1000, 720), "width"), ((0.1, 1.0, 1280, 720), "frames")):
        with pytest.raises(ParameterError, match=name) as info:
            check_record_options(*args)
        assert "\n" not in str(info.value)


def test_two_runs_draw_a_ghost_and_plot_both(tmp_path):
    """``mmet-mb view a.nc b.nc``: b's bodies and tether are drawn under /world/ghost at b's own
    poses (truth: b's stored positions, exact at its pose samples), and every chart carries b's
    traces of the series both runs have, named "b: ..." and equal to b's values at a's times."""
    a = write_results_file(tmp_path / "a.nc", orbits=0.1)
    b = write_results_file(tmp_path / "b.nc", orbits=0.1, mass_points_per_subspan=3, spin_phase_rad=1.0)
    with ResultsViewer(a, port=0, start=False, ghost=b) as v:
        ds_b = make_results_dataset(orbits=0.1, mass_points_per_subspan=3, spin_phase_rad=1.0)
        k = 7                                                     # a pose sample of b
        t = float(ds_b["t_pose"].values[k])
        v.player.render(t)
        k_exaggeration = v.player.settings.exaggeration
        com = np.asarray(node(v, "/world/ghost").position) * SCENE_UNIT_M
        drawn = com + np.asarray(node(v, "/world/ghost/payload1").position) * SCENE_UNIT_M / k_exaggeration
        assert drawn == pytest.approx(ds_b["body_position"].values[k, 1], abs=1e-3)
        assert node(v, "/world/ghost/mass_points").batched_positions.shape == (6, 3)
        assert node(v, "/world/ghost/tether").visible and node(v, "/world/ghost").visible
        axial = next(c for c in v.player.plots.charts if c.handle.title.startswith("Axial displacement"))
        labels = [series["label"] for series in axial.handle.series]
        assert "b: P1 [m]" in labels and "b: m6 [m]" in labels and "b: m7 [m]" not in labels   # b has m1..m6
        column = labels.index("b: P1 [m]")
        x, y = np.asarray(axial.handle.data[0]), np.asarray(axial.handle.data[column])
        assert y == pytest.approx(np.interp(x, ds_b["t"].values, ds_b["axial_P1"].values), abs=1e-6)
