"""Viewer throughput: frames per second the server sustains, the cost of a live ``push``, and the
live-mode overhead on a running simulation. Prints markdown tables for BENCHMARKS.md.

    python bench/bench_viewer.py [--seconds 5] [--no-browser] [--model rigid_mmet] [--orbits 40]

The scene is the default ``discrete_flexible`` layout: motor, 2 payloads, 10 mass points and two
7-point tether polylines (14 points), from ``tests/viewer_support.py`` (the synthetic run follows
the results schema exactly). With a browser, a headless Debian chromium (SwiftShader, no GPU) is
connected, which on a 2-core machine also competes with the server for CPU: a floor, not a
desktop figure.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from viewer.app import ResultsViewer  # noqa: E402
from viewer.data import geometry_from_dataset  # noqa: E402
from viewer.live import LiveViewer  # noqa: E402
from viewer.ring import LiveTimeline  # noqa: E402
from viewer_support import (BrowserSession, DrainingClient, chunks_from_dataset, make_results_dataset,  # noqa: E402
                            static_part)


def render_cost(viewer: ResultsViewer, frames: int = 300) -> tuple[float, float]:
    """Median wall time and median CPU time of the rendering thread (s) of one frame (scene, tension
    colours, orbit, trail, follow, and the read-out and plots when due). On a loaded shared machine
    the wall time counts other processes' turns; the thread's CPU time is the cost itself."""
    p = viewer.player
    lo, hi = viewer.timeline.t_range()
    wall, cpu = [], []
    for i in range(frames):
        t = lo + (hi - lo) * i / frames
        t0, c0 = time.perf_counter(), time.thread_time()
        p.render(t, force=False)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def sustained_fps(viewer: ResultsViewer, seconds: float, fps: float) -> float:
    """Frames the render loop actually drew per second while playing at a target rate."""
    p = viewer.player
    p.stop()
    p.fps = fps
    p.gui_playing.value = True
    p.gui_loop.value = True
    n0 = p.frames_rendered
    p.start()
    time.sleep(seconds)
    p.stop()
    p.gui_playing.value = False
    return (p.frames_rendered - n0) / seconds


def browser_frames(page, seconds: float) -> float:
    """requestAnimationFrame callbacks per second in the page (an upper bound on frames drawn)."""
    return page.evaluate("""(ms) => new Promise(done => { let n = 0; const t0 = performance.now();
        function tick() { n++; if (performance.now() - t0 < ms) requestAnimationFrame(tick);
                          else done(n * 1000 / (performance.now() - t0)); }
        requestAnimationFrame(tick); })""", seconds * 1000.0)


def push_costs(chunks, max_frames: int, with_renderer: bool) -> list[float]:
    ds_static = static_part(make_results_dataset(orbits=0.01))
    if with_renderer:
        live = LiveViewer(ds_static, port=0, max_frames=max_frames)
        push = live.push
    else:
        live = None
        push = LiveTimeline(geometry_from_dataset(ds_static), max_frames).append_chunk
    costs = []
    try:
        for chunk in chunks:
            t0 = time.perf_counter()
            push(chunk)
            costs.append(time.perf_counter() - t0)
            time.sleep(0.002)
    finally:
        if live is not None:
            live.close()
    return costs


def live_overhead(model: str, orbits: float, browser: bool, tmp: Path,
                  repeats: int = 5) -> list[tuple[str, float, float, float, float]]:
    """Wall and process CPU time (all threads: simulation, render loop, viser's event loop) of simulate()
    alone and with a LiveViewer callback (no client, a websocket client that receives everything, a
    headless chromium, whose own processes are not counted): medians of interleaved repeats, and the
    overheads against simulate() alone."""
    try:
        import mmet_mb
        from mmet_mb.results import static_dataset
    except ImportError:
        return []

    def run(client: str | None) -> tuple[float, float]:
        scene = mmet_mb.build(model, mmet_mb.Parameters())
        live = LiveViewer(static_dataset(scene), port=0) if client is not None else None
        watcher = None
        try:
            if client == "ws":
                watcher = DrainingClient(live.port)
                time.sleep(0.5)
            elif client == "browser":
                watcher = BrowserSession(tmp / f"profile_{time.monotonic_ns()}")
                watcher.page.goto(f"http://127.0.0.1:{live.port}/?fixedDpr=1")
                watcher.page.locator("label", has_text="Playing").first.wait_for()
                time.sleep(1.0)
            t0, c0 = time.perf_counter(), time.process_time()
            mmet_mb.simulate(scene, orbits, progress=False, on_chunk=live.push if live else None)
            return time.perf_counter() - t0, time.process_time() - c0
        finally:
            if watcher is not None:
                watcher.close()
            if live is not None:
                live.close()

    cases = [("simulate alone", None), ("with LiveViewer.push, no client", ""),
             ("with LiveViewer.push, websocket client receiving every frame", "ws")]
    if browser:
        cases.append(("with LiveViewer.push, headless chromium (software WebGL on the same 2 cores)", "browser"))
    # Interleaved repeats: the machine is shared, so slow drifts hit every case alike.
    times: dict[str, list[tuple[float, float]]] = {name: [] for name, _ in cases}
    for _ in range(repeats):
        for name, client in cases:
            times[name].append(run(client))
    wall = {name: statistics.median(w for w, _ in v) for name, v in times.items()}
    cpu = {name: statistics.median(c for _, c in v) for name, v in times.items()}
    base = cases[0][0]
    return [(f"{model}, Tn = {orbits:g}, {name}", wall[name], (wall[name] / wall[base] - 1.0) * 100.0,
             cpu[name], (cpu[name] / cpu[base] - 1.0) * 100.0) for name in times]


def main(seconds: float = 5.0, browser: bool = True, model: str = "rigid_mmet", orbits: float = 40.0) -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench_viewer_"))
    ds = make_results_dataset(orbits=1.0, controller=True)
    path = tmp / "run.nc"
    ds.to_netcdf(path)

    print("### Server frame rate (discrete_flexible layout: 13 bodies, 14 tether points)\n")
    print("| measurement | result |\n|---|---|")
    with ResultsViewer(path, port=0, start=False) as viewer:
        wall, cpu = render_cost(viewer)
        print(f"| server cost of one frame, no client: CPU / wall (load average {os.getloadavg()[0]:.1f}) | "
              f"{cpu * 1e3:.2f} ms / {wall * 1e3:.2f} ms |")
        print(f"| sustained, no client, target 30 fps | {sustained_fps(viewer, seconds, 30.0):.1f} fps |")
        print(f"| sustained, no client, unthrottled | {sustained_fps(viewer, seconds, 1000.0):.0f} fps |")
        client = DrainingClient(viewer.port)
        try:
            time.sleep(0.5)
            frames0, bytes0 = client.frames, client.bytes
            fps = sustained_fps(viewer, seconds, 30.0)
            print(f"| sustained, websocket client, target 30 fps | {fps:.1f} fps "
                  f"(client got {(client.frames - frames0) / seconds:.0f} ws frames/s, "
                  f"{(client.bytes - bytes0) / seconds / 1e3:.0f} kB/s) |")
        finally:
            client.close()
        if browser:
            session = BrowserSession(tmp / "profile")
            try:
                session.open_viewer(viewer.port)
                for target_fps, label, digits in ((30.0, "target 30 fps", 1), (1000.0, "unthrottled", 0)):
                    result = {}
                    thread = threading.Thread(
                        target=lambda: result.update(fps=sustained_fps(viewer, seconds, target_fps)))
                    thread.start()
                    time.sleep(0.5)
                    drawn = browser_frames(session.page, seconds - 1.0)
                    thread.join()   # before the next target: the thread reads target_fps
                    print(f"| sustained with headless chromium, {label} | {result['fps']:.{digits}f} fps "
                          f"(browser drew {drawn:.1f} frames/s) |")
            finally:
                session.close()

    # Chunks as simulate() sends them: 5 per orbit, i.e. 80 scalar samples and 20 pose frames each.
    chunks = chunks_from_dataset(make_results_dataset(orbits=20.0), 100)
    print("\n### Live mode\n")
    print("| measurement | median | 95th percentile |\n|---|---|---|")
    for label, with_renderer in (("push, ring buffer only", False), ("push, viewer rendering at 30 fps", True)):
        costs = np.array(push_costs(chunks, 2000, with_renderer)) * 1e6
        print(f"| {label} (80 samples + 20 frames per chunk) | {np.median(costs):.0f} µs | "
              f"{np.percentile(costs, 95):.0f} µs |")
    rows = live_overhead(model, orbits, browser, tmp)
    if rows:
        print(f"\n| run (load average {os.getloadavg()[0]:.1f}) | wall [s] | overhead | CPU [s] | CPU overhead |\n|---|---|---|---|---|")
        for name, wall, overhead, cpu, cpu_overhead in rows:
            print(f"| {name} | {wall:.2f} | {overhead:+.1f} % | {cpu:.2f} | {cpu_overhead:+.1f} % |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--no-browser", action="store_true")
    parser.add_argument("--model", default="rigid_mmet")
    parser.add_argument("--orbits", type=float, default=40.0)
    args = parser.parse_args()
    main(args.seconds, not args.no_browser, args.model, args.orbits)
