"""Viewer, Python level: the viser server started on a free port with a small results file,
its scene nodes and GUI elements, playback stepping, live streaming and the error messages.

Truths used: the synthetic run of tests/viewer_support.py (analytic Kepler orbit of SPEC §1,
rigidly spinning tether, exact body positions on a 4x finer pose grid) and SPEC §1's orbit
numbers (r_apo = 1.0335e7 m for rp = 6.89e6 m, e = 0.2).
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pytest

from viewer.app import NonLoopbackHostWarning, ResultsViewer, is_loopback, make_server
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
    earth = node(viewer, "/world/earth")
    assert earth.radius == pytest.approx(EARTH_RADIUS / SCENE_UNIT_M)
    for name in ("/world", "/world/orbit", "/world/trail", "/world/eci_axes", "/world/mmet",
                 "/world/mmet/motor", "/world/mmet/payload1", "/world/mmet/payload2"):
        node(viewer, name)
    assert node(viewer, "/world/mmet/mass_points").batched_positions.shape == (10, 3)
    # Two sub-spans of 7 points (rim, 5 mass points, payload face): 6 segments each, none between them.
    assert node(viewer, "/world/mmet/tether").points.shape == (12, 2, 3)
    # The orbit is the osculating ellipse: its points lie between perigee and apogee (SPEC §1).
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
