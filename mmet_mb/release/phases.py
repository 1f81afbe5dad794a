"""The release run: search (phase A), approach (B) and free flight (C); see :mod:`mmet_mb.release`."""

from __future__ import annotations

import math
import os
import tempfile
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..builders.free_flight import free_flight
from ..environment import install_environment
from ..errors import MmetError, ParameterError
from ..observables import scalar_observables
from ..orbit import perifocal_to_eci, spin_angle
from ..parameters import Parameters, validate
from ..results import Results
from ..scene import Scene
from ..simulation import Checkpoint, current_states, initial_results, simulate
from .condition import TWO_PI, ReleaseAt, ReleaseNotFound, ReleaseWhen, check_condition, in_window
from .cut import release_bodies
from .merge import merge
from .search import CrossingSearch
from .stream import FreeFlightChunks, Tee
from .summary import ReentryWarning, body_groups, prepare, summarise_release, two_body_observables

MAX_AFTER_ORBITS = 100.0          # cap of after_orbits="longest"


SceneFactory = Callable[[Parameters], Scene]


def simulate_with_release(model_or_scene_factory: str | SceneFactory, params: Parameters | None = None,
                          orbits: float | None = None, release: ReleaseAt | ReleaseWhen | None = None,
                          after_orbits: float | str = 1.0, *, build_options: dict | None = None,
                          max_step_s: float | None = None, after_max_step_s: float | None = None,
                          progress: bool | None = None, restart_every_orbits: float | str | None = "auto",
                          psi_tolerance_rad: float = 1e-9, warn: bool = True, on_chunk=None) -> Results:
    """Simulate a model, cut the tether at the release and follow the free bodies (see the package doc).

    ``model_or_scene_factory``: a model name (built with ``build(name, params, **build_options)``) or a
    function ``params -> Scene`` (called once per phase, so it must build the same scene each time).
    ``orbits``: for :class:`ReleaseWhen`, the longest pre-release span searched (Tn); for
    :class:`ReleaseAt`, optional (if given, the release time must not exceed it).
    ``after_orbits``: free-flight span in orbital periods T of the parameters' orbit (the Tn axis runs
    on), or ``"longest"``: one period of the longest bound new orbit among the payloads and the
    facility (capped at 100 T, with a warning). ``after_max_step_s``: free-flight step bound (default
    5 s). ``restart_every_orbits``: checkpoint spacing in phase A ("auto": max(1, orbits/20); None:
    phase B starts again from t = 0). ``psi_tolerance_rad``: residual in ψ at t* above which one
    refinement step is taken. ``warn``: issue :class:`ReentryWarning` for low perigees.
    ``on_chunk(chunk)``: called with every chunk of the run before the cut (for :class:`ReleaseWhen`, the
    search's: it runs past the event by up to one chunk; the approach re-runs are not streamed) and of the
    free flight, whose times continue from the cut and whose chunks carry ``release``, the release attributes
    (see :mod:`mmet_mb.release.stream`); returning False stops the run (before the cut: a :class:`MmetError`).
    """
    params = validate(params if params is not None else Parameters())
    phases = _Phases(_factory(model_or_scene_factory, build_options), params, max_step_s, progress)
    if not (isinstance(psi_tolerance_rad, (int, float)) and psi_tolerance_rad > 0):
        raise ParameterError(f"psi_tolerance_rad = {psi_tolerance_rad!r} must be > 0")
    if after_orbits != "longest":
        _after_span(after_orbits, {}, params.orbit.period_s)     # a bad span fails before any simulation
    if isinstance(release, ReleaseAt):
        t_release = _release_time(release, orbits, params.orbit.period_s)
        pre, scene = phases.approach(t_release, on_chunk=on_chunk)
        info = dict(release_kind="time", release_condition=f"t = {t_release:.12g} s")
    elif isinstance(release, ReleaseWhen):
        check_condition(release)
        if orbits is None:
            raise ParameterError("a release condition needs orbits: the longest pre-release span to search (Tn)")
        every = _restart_every(restart_every_orbits, orbits)
        pre, scene, info = _search_and_approach(phases, orbits, release, every, psi_tolerance_rad, on_chunk)
    else:
        raise ParameterError("release must be given: ReleaseAt(time_s=...) or ReleaseWhen(psi=..., theta_window=...)")
    return _free_flight(params, pre, scene, info, after_orbits, after_max_step_s=after_max_step_s,
                        progress=progress, warn=warn, on_chunk=on_chunk)


@dataclass(frozen=True)
class _Phases:
    """What every phase shares: the scene factory, the parameters and the solver options."""

    factory: SceneFactory
    params: Parameters
    max_step_s: float | None
    progress: bool | None

    def scene(self) -> Scene:
        """A fresh scene with the two-body observables. Each phase builds its own: Exudyn's solver
        overwrites a scene's initial values, so a fresh build (or a checkpoint) is the way back to t = 0."""
        return prepare(self.factory(self.params))

    def approach(self, t_end: float, resume: str | None = None, on_chunk=None) -> tuple[Results, Scene]:
        """Phase B: a fresh scene simulated to exactly ``t_end`` (the last interval is a partial one ending
        there), from the start or from the checkpoint ``resume``; t_end = 0 is the initial state."""
        scene = self.scene()
        if t_end == 0.0:
            return initial_results(scene), scene
        results = simulate(scene, t_end / self.params.orbit.period_s, max_step_s=self.max_step_s,
                           progress=self.progress, resume=resume, on_chunk=on_chunk)
        if results.ds.attrs.get("status") != "complete":
            raise MmetError(f"the pre-release run stopped early: {results.ds.attrs.get('status_reason', '')}")
        return results, scene


def _factory(model_or_scene_factory, build_options: dict | None) -> SceneFactory:
    if isinstance(model_or_scene_factory, str):
        from ..models import build
        name, options = model_or_scene_factory, dict(build_options or {})
        return lambda p: build(name, p, **options)
    if callable(model_or_scene_factory):
        return model_or_scene_factory
    raise ParameterError("simulate_with_release needs a model name or a scene factory params -> Scene")


def _release_time(release: ReleaseAt, orbits: float | None, period_s: float) -> float:
    t_release = float(release.time_s)
    limit = (orbits if orbits is not None else 1e5) * period_s
    if not (math.isfinite(t_release) and 0.0 <= t_release <= limit):
        raise ParameterError(f"release time {release.time_s!r} s is outside the allowed range [0, {limit:.6g}] s")
    return t_release


def _restart_every(restart_every_orbits, orbits: float) -> float | None:
    """Checkpoint spacing of phase A, orbits ("auto": about 20 per run, at most one per orbit; None: none)."""
    every = max(1.0, orbits / 20.0) if restart_every_orbits == "auto" else restart_every_orbits
    if every is not None and not (isinstance(every, (int, float)) and not isinstance(every, bool) and every > 0):
        raise ParameterError(f"restart_every_orbits = {restart_every_orbits!r} must be > 0, \"auto\" or None")
    return every


def _search_and_approach(phases: _Phases, orbits: float, condition: ReleaseWhen, every: float | None,
                         tolerance: float, on_chunk=None) -> tuple[Results, Scene, dict]:
    """Phase A (search up to ``orbits``), then B to the event, refined once if ψ misses by > ``tolerance``."""
    scene_a = phases.scene()
    if not scene_a.payloads:
        raise ParameterError(f"model {scene_a.model} has no tether: a ψ release condition needs payloads")
    o = phases.params.orbit
    normal = perifocal_to_eci(o.inclination_rad, o.raan_rad, o.arg_perigee_rad)[:, 2]
    with tempfile.TemporaryDirectory(prefix="mmet_release_") as tmp:
        ckpt = os.path.join(tmp, "phase_a.checkpoint") if every else None
        safe = os.path.join(tmp, "before_event.checkpoint") if every else None
        search = CrossingSearch(condition, normal, ckpt, safe)
        tee = Tee(search, on_chunk)
        searched = simulate(scene_a, orbits, max_step_s=phases.max_step_s, progress=phases.progress, on_chunk=tee,
                            checkpoint=Checkpoint(ckpt, every) if every else None)
        if searched.ds.attrs.get("status") == "interrupted":
            raise KeyboardInterrupt
        if tee.caller_stopped:
            raise MmetError(f"the release search was stopped by on_chunk at t = {float(searched.t[-1]):.6g} s, "
                            "before the cut")
        search.finish()
        if search.event is None:
            raise ReleaseNotFound(f"release condition ({condition.describe()}) not met within Tn = {orbits:g} "
                                  f"(t = {orbits * o.period_s:.6g} s)")
        event = search.event
        resume = safe if search.safe_time_s is not None else None
        pre, scene = phases.approach(event.t, resume)
        residual, psi_dot, theta = _psi_residual(scene, float(pre.t[-1]), search.target)
        hermite_residual, refined = residual, False
        if abs(residual) > tolerance and psi_dot != 0.0:
            t_new = float(pre.t[-1]) - residual / psi_dot        # one Newton (secant-slope) step
            if search.safe_time_s is not None and t_new <= search.safe_time_s:
                resume = None
            pre, scene = phases.approach(t_new, resume)
            residual, psi_dot, theta = _psi_residual(scene, float(pre.t[-1]), search.target)
            refined = True
    info = dict(release_kind="condition", release_condition=condition.describe(),
                release_psi_target_rad=search.target, release_psi_residual_rad=residual,
                release_hermite_estimate_s=event.t, release_hermite_residual_rad=hermite_residual,
                release_refined=int(refined), release_sample_interval_start_s=event.t0,
                release_sample_interval_end_s=event.t1, release_theta_in_window=int(in_window(theta, condition.theta_window)),
                release_resumed_from_s=search.safe_time_s if search.safe_time_s is not None else 0.0)
    return pre, scene, info


def _psi_residual(scene: Scene, t: float, target: float) -> tuple[float, float, float]:
    """(ψ₁ − target wrapped to (−π, π], ψ̇, θ) of the scene's current (exact) state."""
    obs = scalar_observables(current_states(scene, t))
    psi = float(spin_angle(obs["psi_inertial"][0], obs["theta"][0]))
    return math.remainder(psi - target, TWO_PI), float(obs["psi_dot"][0]), float(obs["theta"][0])


def _free_flight(params: Parameters, pre: Results, scene: Scene, info: dict, after_orbits, *, after_max_step_s,
                 progress, warn: bool, on_chunk=None) -> Results:
    """Phase C: the summary at the cut, every body flying free for the span, one merged Results."""
    t_release = float(pre.t[-1])
    states = current_states(scene, t_release)
    summary = summarise_release(scene, states, warn=warn)
    summary.update(info)
    after = _after_span(after_orbits, summary, params.orbit.period_s)
    flight = free_flight(params, release_bodies(scene, states))
    install_environment(flight)          # the same J2 and drag as before the cut (nothing when off)
    flight.extra_observables.append(two_body_observables(*body_groups(scene), params.orbit.mu))
    watch = _SurfaceWatch([b.name for b in flight.bodies], params.orbit.earth_radius_m, t_release)
    stream = None if on_chunk is None else FreeFlightChunks(on_chunk, t_release, pre.ds, [b.name for b in flight.bodies],
                                                            [b.mass_kg for b in flight.bodies], dict(summary))
    post = simulate(flight, after, max_step_s=after_max_step_s, progress=progress, on_chunk=Tee(watch, stream))
    summary["after_surface_crossings"] = watch.text()
    if watch.first and warn:
        warnings.warn(f"released bodies passed below the Earth's surface (first pose sample below): {watch.text()}",
                      ReentryWarning, stacklevel=3)
    return merge(pre, post, t_release, scene, summary, after)


def _after_span(after_orbits, summary: dict, T: float) -> float:
    """The free flight's span in orbits; "longest": one period of the longest bound new orbit (capped)."""
    if after_orbits == "longest":
        periods = [summary.get(f"release_{k}_period_s", math.inf) for k in ("payload1", "payload2", "facility")]
        bound = [p for p in periods if math.isfinite(p)]
        after = max(bound) / T if bound else 1.0
        if after > MAX_AFTER_ORBITS:
            warnings.warn(f"the longest new orbit is {after:.3g} T; following only {MAX_AFTER_ORBITS:g} T", stacklevel=4)
            after = MAX_AFTER_ORBITS
        return after
    if not (isinstance(after_orbits, (int, float)) and not isinstance(after_orbits, bool)
            and math.isfinite(after_orbits) and 0 < after_orbits <= 1e5):
        raise ParameterError(f"after_orbits = {after_orbits!r} must be a number in (0, 1e5] or \"longest\"")
    return float(after_orbits)


class _SurfaceWatch:
    """``on_chunk`` of the free flight: the first pose sample at which each body is below the surface."""

    def __init__(self, names: list[str], earth_radius_m: float, t_offset: float):
        self.names, self.radius, self.t_offset = names, earth_radius_m, t_offset
        self.first: dict[str, float] = {}

    def __call__(self, chunk) -> bool:
        t_pose = chunk.get("t_pose")
        if t_pose is not None and len(t_pose):
            below = np.linalg.norm(chunk["body_position"], axis=2) < self.radius
            for j, name in enumerate(self.names):
                if name not in self.first and below[:, j].any():
                    self.first[name] = self.t_offset + float(t_pose[np.argmax(below[:, j])])
        return True

    def text(self) -> str:
        return ",".join(f"{name}@{t:.1f}s" for name, t in self.first.items())
