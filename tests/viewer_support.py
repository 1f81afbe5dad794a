"""Test support for the viewer: a synthetic results Dataset that follows docs/results_schema.md,
streaming chunks cut from it, and the Playwright helpers shared by the browser test and the
README screenshot.

The synthetic run: the centre of mass on the analytic Kepler orbit of the thesis' default orbit
(rp = 6.89e6 m, e = 0.2, μ = G·M_E = 6.6742e-11 · 5.975e24; mmet_mb.parameters.OrbitParams), a tether of two 50 km sub-spans spinning at
ψ̇ = 5·n relative to the local vertical, five mass points per sub-span, and a small axial
breathing (±15 m, period 300 s) so consecutive frames differ in more than the spin angle.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import xarray as xr

from mmet_mb.parameters import Parameters
from viewer.browser import launch

MU = 6.6742e-11 * 5.975e24          # m^3/s^2, G·M_E with the thesis' constants
EARTH_RADIUS = 6.371e6              # m
R_PERIGEE = 6.89e6                  # m
ECCENTRICITY = 0.2
SEMI_MAJOR = R_PERIGEE / (1.0 - ECCENTRICITY)
PERIOD = 2.0 * math.pi * math.sqrt(SEMI_MAJOR**3 / MU)   # ≈ 7952.5 s
L0 = 50_000.0                       # m, unstretched sub-span
R_MOTOR, H_MOTOR, M_MOTOR = 2.0, 4.0, 5000.0
R_PAYLOAD, H_PAYLOAD, M_PAYLOAD = 1.0, 2.0, 1000.0

# The synthetic tether is the default one (E = 113 GPa, radii 5 and 2.5 mm, strength 3 GPa).
DEFAULT_PARAMETERS_TOML = Parameters().to_toml()

EARTH_BLUE = (40, 90, 200)          # must match viewer.scene colours the pixel test looks for
ORBIT_YELLOW = (255, 200, 0)


def kepler_state(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Analytic Kepler orbit (perigee on +X at t = 0): r (n, 3), v (n, 3), true anomaly (n,)."""
    n_mean = 2.0 * math.pi / PERIOD
    M = n_mean * t
    E = M.copy()
    for _ in range(30):  # Newton on Kepler's equation; e = 0.2 converges in a handful
        E -= (E - ECCENTRICITY * np.sin(E) - M) / (1.0 - ECCENTRICITY * np.cos(E))
    nu = 2.0 * np.arctan2(np.sqrt(1 + ECCENTRICITY) * np.sin(E / 2), np.sqrt(1 - ECCENTRICITY) * np.cos(E / 2))
    p = SEMI_MAJOR * (1 - ECCENTRICITY**2)
    radius = p / (1 + ECCENTRICITY * np.cos(nu))
    zeros = np.zeros_like(t)
    r = np.stack([radius * np.cos(nu), radius * np.sin(nu), zeros], -1)
    v = math.sqrt(MU / p) * np.stack([-np.sin(nu), ECCENTRICITY + np.cos(nu), zeros], -1)
    return r, v, np.unwrap(nu)


def make_results_dataset(orbits: float = 0.05, samples_per_orbit: int = 400, poses_per_orbit: int = 100,
                         mass_points_per_subspan: int = 5, controller: bool = False,
                         spin_phase_rad: float = 0.0) -> xr.Dataset:
    """A results Dataset with every schema variable a discrete model has (see module doc);
    ``spin_phase_rad`` turns the tether ahead by that angle (a second run to compare)."""
    n_t = max(2, int(round(orbits * samples_per_orbit)) + 1)
    t = np.linspace(0.0, orbits * PERIOD, n_t)
    stride = max(1, samples_per_orbit // poses_per_orbit)
    pose_index = np.arange(0, n_t, stride)
    N = mass_points_per_subspan
    n_mean = 2.0 * math.pi / PERIOD

    r_com, v_com, theta = kepler_state(t)
    psi = 5.0 * n_mean * t + spin_phase_rad
    phi = theta + psi                                           # inertial spin angle
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(t)], -1)
    L1 = L0 + 20.0 + 15.0 * np.sin(2 * math.pi * t / 300.0)
    L2 = L0 + 20.0 + 15.0 * np.sin(2 * math.pi * t / 300.0 + 1.0)

    # Bodies along the tether axis: distance from the hub (m), sign of the sub-span.
    names = ["motor", "payload1", "payload2"] + [f"m{i}" for i in range(1, 2 * N + 1)]
    line_mass = 970.0 * math.pi * (0.005**2 - 0.0025**2)
    piece = line_mass * L0 / (N + 1)
    masses = np.array([M_MOTOR + piece, M_PAYLOAD + piece / 2, M_PAYLOAD + piece / 2] + [piece] * (2 * N))
    frac = np.arange(1, N + 1) / (N + 1)
    dist = np.column_stack(
        [np.zeros_like(t), R_MOTOR + L1 + H_PAYLOAD / 2, -(R_MOTOR + L2 + H_PAYLOAD / 2)]
        + [R_MOTOR + f * L1 for f in frac] + [-(R_MOTOR + f * L2) for f in frac])       # (n_t, B)
    offset_hub = dist[:, :, None] * u[:, None, :]
    hub = r_com - np.einsum("b,tbx->tx", masses, offset_hub) / masses.sum()   # CoM exactly at r_com
    body_position = hub[:, None, :] + offset_hub

    half = phi / 2
    q_spin = np.stack([np.cos(half), 0 * half, 0 * half, np.sin(half)], -1)   # about +Z by phi
    body_quaternion = np.repeat(q_spin[:, None, :], len(names), axis=1)

    tdist = np.column_stack([np.full_like(t, R_MOTOR)] + [R_MOTOR + f * L1 for f in frac] + [R_MOTOR + L1]
                            + [-np.full_like(t, R_MOTOR)] + [-(R_MOTOR + f * L2) for f in frac] + [-(R_MOTOR + L2)])
    tether_position = hub[:, None, :] + tdist[:, :, None] * u[:, None, :]
    tether_names = (["1:rim"] + [f"1:m{i}" for i in range(1, N + 1)] + ["1:payload"]
                    + ["2:rim"] + [f"2:m{i}" for i in range(N + 1, 2 * N + 1)] + ["2:payload"])
    subspan = np.array([1] * (N + 2) + [2] * (N + 2))

    tether = Parameters().tether                       # E·A from the one home of the defaults
    k_axial = tether.youngs_modulus_Pa * tether.area_m2 / L0
    tension = k_axial * np.maximum(L1 - L0, L2 - L0)
    data = {
        "R": (("t",), np.linalg.norm(r_com, axis=1)),
        "theta": (("t",), theta),
        "psi": (("t",), psi),
        "psi_dot": (("t",), np.full_like(t, 5.0 * n_mean)),
        "psi_inertial": (("t",), phi),
        "alpha": (("t",), np.zeros_like(t)),
        "gamma": (("t",), np.zeros_like(t)),
        "L1": (("t",), L1),
        "L2": (("t",), L2),
        "L_cmd": (("t",), np.full_like(t, L0)),
        "axial_P1": (("t",), L1 - L0),
        "axial_P2": (("t",), L2 - L0),
        "tension_max": (("t",), tension),
        "stress_max": (("t",), tension / (math.pi * (0.005**2 - 0.0025**2))),
        "r_com": (("t", "xyz"), r_com),
        "v_com": (("t", "xyz"), v_com),
        "H": (("t", "xyz"), np.cross(r_com, v_com) * masses.sum()),
        "body_position": (("t_pose", "body", "xyz"), body_position[pose_index]),
        "body_quaternion": (("t_pose", "body", "wxyz"), body_quaternion[pose_index]),
        "tether_position": (("t_pose", "tether_point", "xyz"), tether_position[pose_index]),
        "tether_subspan": (("tether_point",), subspan),
        "body_mass": (("body",), masses),
        "body_shape": (("body",), np.array(["cylinder", "cylinder", "cylinder"] + ["point"] * (2 * N))),
        "body_radius": (("body",), np.array([R_MOTOR, R_PAYLOAD, R_PAYLOAD] + [0.0] * (2 * N))),
        "body_length": (("body",), np.array([H_MOTOR, H_PAYLOAD, H_PAYLOAD] + [0.0] * (2 * N))),
        "body_axis": (("body", "xyz"), np.array([[0, 0, 1], [1, 0, 0], [1, 0, 0]] + [[0, 0, 1]] * (2 * N), float)),
    }
    for i, f in enumerate(frac, start=1):
        data[f"axial_m{i}"] = (("t",), f * (L1 - L0))
        data[f"axial_m{N + i}"] = (("t",), f * (L2 - L0))
    if controller:
        e = 1e-3 * np.sin(2 * math.pi * t / 900.0)
        data.update({
            "u_ctrl": (("t",), -50.0 * np.tanh(e / 5e-4)),
            "e": (("t",), e),
            "ec": (("t",), np.gradient(e, t)),
            "s": (("t",), np.gradient(e, t) + 0.01 * e),
            "V": (("t",), 0.5 * (np.gradient(e, t) + 0.01 * e) ** 2),
            "V_dot": (("t",), np.zeros_like(t)),
        })
    coords = {"t": t, "t_pose": t[pose_index], "body": names, "tether_point": tether_names,
              "xyz": ["x", "y", "z"], "wxyz": ["w", "x", "y", "z"]}
    attrs = {"model": "discrete_flexible", "description": "synthetic viewer test run", "mu": MU,
             "earth_radius_m": EARTH_RADIUS, "orbital_period_s": PERIOD, "parameters_toml": DEFAULT_PARAMETERS_TOML,
             "mmet_mb_version": "test", "exudyn_version": "none", "solver": "analytic", "step_s": 0.0,
             "created_utc": "2000-01-01T00:00:00Z"}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_results_file(path: str | Path, **kwargs) -> Path:
    path = Path(path)
    make_results_dataset(**kwargs).to_netcdf(path)
    return path


def static_part(ds: xr.Dataset) -> xr.Dataset:
    """What ``mmet_mb.results.static_dataset(scene)`` gives: coords, geometry, attributes."""
    return ds.drop_dims(["t", "t_pose"])


def chunks_from_dataset(ds: xr.Dataset, n_chunks: int) -> list[dict[str, np.ndarray]]:
    """Cut a run into ``on_chunk`` dicts (numpy arrays holding only the new samples)."""
    t, tp = ds["t"].values, ds["t_pose"].values
    edges = np.linspace(t[0], t[-1], n_chunks + 1)
    edges[-1] = np.inf
    chunks = []
    series = [n for n, v in ds.data_vars.items() if v.dims and v.dims[0] == "t"]
    for a, b in zip(edges[:-1], edges[1:]):
        it = (t >= a) & (t < b)
        ip = (tp >= a) & (tp < b)
        chunk = {"t": t[it], "t_pose": tp[ip]}
        for name in series:
            chunk[name] = ds[name].values[it]
        for name in ("body_position", "body_quaternion", "tether_position"):
            chunk[name] = ds[name].values[ip]
        chunks.append(chunk)
    return chunks


# --- a bare websocket client: receives everything a browser would, draws nothing -----------------

class DrainingClient:
    """Speaks just enough of viser's protocol to be a client (the server registers a client after
    its first camera message) and counts the frames and bytes it receives on a thread."""

    def __init__(self, port: int):
        import threading

        import msgspec.msgpack
        import viser
        from viser import _messages
        from websockets.sync.client import connect

        self.frames = 0
        self.bytes = 0
        self._ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None)
        camera = _messages.ViewerCameraMessage(wxyz=(1.0, 0.0, 0.0, 0.0), position=(0.0, -30.0, 15.0), fov=0.87,
                                               near=1e-5, far=500.0, image_height=800, image_width=600,
                                               look_at=(0.0, 0.0, 0.0), up_direction=(0.0, 0.0, 1.0))
        self._ws.send(msgspec.msgpack.encode(camera.as_serializable_dict()))
        self._thread = threading.Thread(target=self._drain, daemon=True)
        self._thread.start()

    def _drain(self) -> None:
        try:
            while True:
                data = self._ws.recv()
                self.frames += 1
                self.bytes += len(data)
        except Exception:  # closed
            pass

    def close(self) -> None:
        self._ws.close()
        self._thread.join(2.0)


# --- browser helpers (Playwright driving Debian's /usr/bin/chromium with software WebGL) -------------

VIEWPORT = {"width": 1400, "height": 850}   # the window size of issue 17


def is_loopback_url(url: str) -> bool:
    from urllib.parse import urlparse
    parsed = urlparse(url)
    if parsed.scheme in ("data", "blob", "about"):
        return True
    return parsed.hostname in ("127.0.0.1", "localhost", "::1")


_playwright = None      # one sync Playwright per process: a second one in the same thread refuses to start
_playwright_users = 0


def _acquire_playwright():
    global _playwright, _playwright_users
    if _playwright is None:
        from playwright.sync_api import sync_playwright
        _playwright = sync_playwright().start()
    _playwright_users += 1
    return _playwright


def _release_playwright() -> None:
    global _playwright, _playwright_users
    _playwright_users -= 1
    if _playwright_users == 0 and _playwright is not None:
        _playwright.stop()
        _playwright = None


class BrowserSession:
    """A fresh-profile headless chromium page that aborts and logs every non-loopback request."""

    def __init__(self, profile_dir: str | Path, viewport: dict | None = None):
        self.blocked: list[str] = []
        self.requests: list[str] = []
        self.page_errors: list[str] = []
        self._pw = _acquire_playwright()
        try:
            self.context = launch(self._pw, profile_dir, viewport or VIEWPORT)
        except BaseException:
            _release_playwright()
            raise
        self.context.route("**/*", self._route)
        self.page = self.context.pages[0] if self.context.pages else self.context.new_page()
        self.page.on("pageerror", lambda exc: self.page_errors.append(str(exc)))
        self.page.on("websocket", lambda ws: self.requests.append(ws.url))

    def _route(self, route) -> None:
        url = route.request.url
        self.requests.append(url)
        if is_loopback_url(url):
            route.continue_()
        else:
            self.blocked.append(url)
            route.abort()

    def open_viewer(self, port: int, timeout_ms: float = 30_000) -> None:
        page = self.page
        page.goto(f"http://127.0.0.1:{port}/?fixedDpr=1", timeout=timeout_ms)
        page.wait_for_selector("canvas", timeout=timeout_ms)
        # The connection badge shows the panel label once set, so wait for the GUI itself.
        page.locator("label", has_text="Playing").first.wait_for(timeout=timeout_ms)
        page.locator(".uplot canvas").first.wait_for(timeout=timeout_ms)
        dismiss_notifications(page)

    def close(self) -> None:
        try:
            self.context.close()
        finally:
            _release_playwright()


def dismiss_notifications(page) -> None:
    """Close viser's "Software WebGL rendering detected" toast (SwiftShader) so it hides nothing."""
    for button in page.locator("button.mantine-Notification-closeButton").all():
        try:
            button.click(timeout=1000)
        except Exception:
            pass


# The 3D canvas is the largest <canvas> (uPlot adds its own); viser keeps its drawing buffer, so
# it can be copied to a 2D canvas and read: every pixel script starts with these lines (gl, c2, w, h, d).
_READ_CANVAS = """const canvases = Array.from(document.querySelectorAll('canvas'));
  const gl = canvases.reduce((a, b) => (a.width * a.height >= b.width * b.height ? a : b));
  const c2 = document.createElement('canvas');
  c2.width = gl.width; c2.height = gl.height;
  const ctx = c2.getContext('2d');
  ctx.drawImage(gl, 0, 0);
  const w = c2.width, h = c2.height, d = ctx.getImageData(0, 0, w, h).data;"""


def _pixel_script(body: str) -> str:
    return body.replace("__READ_CANVAS__", _READ_CANVAS)


_CANVAS_STATS_JS = _pixel_script("""
() => {
  __READ_CANVAS__
  let blue = 0, yellow = 0, nonBlack = 0, hash = 0;
  const colours = new Set();
  for (let i = 0; i < d.length; i += 4) {
    const r = d[i], g = d[i + 1], b = d[i + 2];
    if (r + g + b > 30) nonBlack++;
    if (b > 90 && b > r + 50 && b > g + 25) blue++;
    if (r > 170 && g > 120 && b < 90 && r > b + 100) yellow++;
    if (i % 64 === 0) colours.add((r >> 4) * 256 + (g >> 4) * 16 + (b >> 4));
    hash = (hash * 31 + r * 7 + g * 3 + b) | 0;
  }
  const glctx = gl.getContext('webgl2') || gl.getContext('webgl');
  let renderer = '';
  if (glctx) {
    const ext = glctx.getExtension('WEBGL_debug_renderer_info');
    renderer = ext ? glctx.getParameter(ext.UNMASKED_RENDERER_WEBGL) : glctx.getParameter(glctx.RENDERER);
  }
  const n = c2.width * c2.height;
  return {width: c2.width, height: c2.height, blue: blue / n, yellow: yellow / n,
          nonBlack: nonBlack / n, colours: colours.size, hash: hash, renderer: renderer};
}
""")


def canvas_stats(page) -> dict:
    """Pixel statistics of the 3D canvas (viser keeps the drawing buffer, so it can be read back)."""
    return page.evaluate(_CANVAS_STATS_JS)


_COLOUR_FRACTIONS_JS = _pixel_script("""
([colours, tol]) => {
  __READ_CANVAS__
  const counts = colours.map(() => 0);
  for (let i = 0; i < d.length; i += 4) {
    for (let k = 0; k < colours.length; k++) {
      const c = colours[k];
      const near = Math.abs(d[i] - c[0]) <= tol && Math.abs(d[i + 1] - c[1]) <= tol && Math.abs(d[i + 2] - c[2]) <= tol;
      if (near) counts[k]++;
    }
  }
  return counts.map((n) => n / (c2.width * c2.height));
}
""")


def colour_fractions(page, colours, tol: int = 40) -> list[float]:
    """Fraction of the 3D canvas's pixels within ``tol`` (per channel) of each RGB colour."""
    return page.evaluate(_COLOUR_FRACTIONS_JS, [[list(c) for c in colours], tol])


_COLOUR_BOX_JS = _pixel_script("""
([colour, tol]) => {
  __READ_CANVAS__
  let n = 0, sx = 0, sy = 0, x0 = w, x1 = -1, y0 = h, y1 = -1;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - colour[0]) <= tol && Math.abs(d[i + 1] - colour[1]) <= tol && Math.abs(d[i + 2] - colour[2]) <= tol) {
      const p = i / 4, x = p % w, y = Math.floor(p / w);
      n++; sx += x; sy += y;
      if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
    }
  }
  return {count: n, width: w, height: h, x0: x0, x1: x1, y0: y0, y1: y1,
          cx: n ? sx / n : null, cy: n ? sy / n : null};
}
""")


def colour_box(page, colour, tol: int = 40) -> dict:
    """Count, bounding box (x0, x1, y0, y1) and centroid (cx, cy) of the 3D canvas's pixels within
    ``tol`` (per channel) of an RGB colour, with the canvas size."""
    return page.evaluate(_COLOUR_BOX_JS, [list(colour), tol])


_EARTH_HUES_JS = _pixel_script("""
() => {
  __READ_CANVAS__
  let sea = 0, land = 0;
  const hues = new Array(12).fill(0);
  for (let i = 0; i < d.length; i += 4) {
    const r = d[i], g = d[i + 1], b = d[i + 2];
    const max = Math.max(r, g, b), min = Math.min(r, g, b);
    if (max < 40 || max - min < 12) continue;          // sky, shadow and grey: no hue
    if (b > r + 15 && b >= g) sea++;
    else if (g >= b || r >= b) land++;                 // greens, browns, ochres
    let hue;
    if (max === r) hue = ((g - b) / (max - min) + 6) % 6;
    else if (max === g) hue = (b - r) / (max - min) + 2;
    else hue = (r - g) / (max - min) + 4;
    hues[Math.floor(hue * 2) % 12]++;
  }
  const n = c2.width * c2.height;
  return {sea: sea / n, land: land / n, hues: hues.map((k) => k / n)};
}
""")


def earth_hues(page) -> dict:
    """Fractions of the 3D canvas that are sea-blue and land-coloured (green, brown, ochre), and of
    each 30° hue band (pixels darker than 40 or nearly grey have no hue and are left out)."""
    return page.evaluate(_EARTH_HUES_JS)


_CANVAS_DIFF_JS = _pixel_script("""
(store) => {
  __READ_CANVAS__
  if (store) { window.__mmetSnapshot = d; return null; }
  const old = window.__mmetSnapshot;
  let n = 0, x0 = w, x1 = -1, y0 = h, y1 = -1;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - old[i]) + Math.abs(d[i + 1] - old[i + 1]) + Math.abs(d[i + 2] - old[i + 2]) > 30) {
      const p = i / 4, x = p % w, y = Math.floor(p / w);
      n++;
      if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
    }
  }
  return {count: n, width: w, height: h, x0: x0, x1: x1, y0: y0, y1: y1};
}
""")


_CHORD_OFFSET_JS = _pixel_script("""
([hubColour, endColour, lineColour, tol]) => {
  __READ_CANVAS__
  const near = (i, c) => Math.abs(d[i] - c[0]) <= tol && Math.abs(d[i + 1] - c[1]) <= tol && Math.abs(d[i + 2] - c[2]) <= tol;
  const hub = [], ends = [], line = [];
  for (let i = 0; i < d.length; i += 4) {
    const p = [(i / 4) % w, Math.floor(i / 4 / w)];
    if (near(i, hubColour)) hub.push(p); else if (near(i, endColour)) ends.push(p); else if (near(i, lineColour)) line.push(p);
  }
  if (!hub.length || !ends.length) return null;
  const mean = (ps) => [ps.reduce((a, p) => a + p[0], 0) / ps.length, ps.reduce((a, p) => a + p[1], 0) / ps.length];
  const hub0 = mean(hub);
  const far = ends.reduce((a, p) => ((p[0] - hub0[0]) ** 2 + (p[1] - hub0[1]) ** 2 > (a[0] - hub0[0]) ** 2 + (a[1] - hub0[1]) ** 2 ? p : a));
  const e = mean(ends.filter((p) => (p[0] - far[0]) ** 2 + (p[1] - far[1]) ** 2 < 40 * 40));
  const ux = e[0] - hub0[0], uy = e[1] - hub0[1], len = Math.hypot(ux, uy);
  let offset = 0, n = 0;
  for (const p of line) {
    const along = ((p[0] - hub0[0]) * ux + (p[1] - hub0[1]) * uy) / (len * len);
    if (along < 0.15 || along > 0.85) continue;
    n++;
    offset = Math.max(offset, Math.abs((p[0] - hub0[0]) * uy - (p[1] - hub0[1]) * ux) / len);
  }
  return {offset: offset, chord: len, count: n};
}
""")


def chord_offset(page, hub_colour, end_colour, line_colour, tol: int = 25) -> dict | None:
    """Largest pixel distance of ``line_colour`` pixels from the screen line through the centroid of
    the ``hub_colour`` pixels and that of the ``end_colour`` blob farthest from it, over the middle
    70 % of that chord; with the chord's length in pixels and the pixels counted."""
    return page.evaluate(_CHORD_OFFSET_JS, [list(hub_colour), list(end_colour), list(line_colour), tol])


def snapshot_canvas(page) -> None:
    """Keep the 3D canvas's current pixels in the page for :func:`changed_box`."""
    page.evaluate(_CANVAS_DIFF_JS, True)


def changed_box(page) -> dict:
    """Count and bounding box of the pixels that changed since :func:`snapshot_canvas`."""
    return page.evaluate(_CANVAS_DIFF_JS, False)


def capture_viewer_screenshot(page, path: str | Path) -> Path:
    """The README screenshot: the whole page (3D view, control panel, plots) as the test sees it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dismiss_notifications(page)
    page.wait_for_timeout(500)
    page.screenshot(path=str(path))
    return path


def file_digest(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]
