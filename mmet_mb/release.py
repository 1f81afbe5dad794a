"""Payload release: cut both tether sub-spans at a chosen moment and follow every body onto its new orbit.

``simulate_with_release(model, params, orbits, release=..., after_orbits=...)`` runs in three phases:

A. *Search* (only for a :class:`ReleaseWhen` condition). The model is simulated with an ``on_chunk``
   watcher. The first sample interval in which ψ of the chosen payload crosses its target (mod 2π,
   either direction) with the true anomaly θ (mod 2π) inside the window is located, and the event time
   t* is estimated by cubic Hermite interpolation of ψ with ψ and ψ̇ at both samples (and θ likewise
   from θ̇ = (r × v)·n/r²). The run then stops (with ``pick="nearest"``: once θ has left the window
   again, taking the crossing of that pass nearest the window's centre).
B. *Approach.* The same scene is rebuilt and simulated to exactly t* (the sample grid is the same, so
   the trajectory is identical up to the last whole sample; the last interval is a partial one ending
   at t*). For long runs phase A leaves restart checkpoints behind (the last one before the event
   interval) and phase B resumes from it, bit-identically (RK44), instead of starting again at t = 0.
   The condition is re-checked on the exact state read from the Exudyn system; if the residual in ψ
   exceeds ``psi_tolerance_rad`` one Newton (secant-slope) step t** = t* − Δψ/ψ̇ is taken and phase B
   repeated once to t**.
C. *Free flight.* Every body becomes its own free body under central gravity
   (:mod:`mmet_mb.builders.free_flight`), started with its position, velocity, orientation and angular
   velocity at the release, and is simulated for ``after_orbits``.

``ReleaseAt(time_s=T)`` skips phase A (T = 0 releases the initial state).

**The returned Results** cover pre- and post-release on one time axis: ``t`` and ``t_pose`` run
continuously through the release (the release instant is the last pre-release sample; the free
flight's own first sample there, the same state, is dropped so the coordinates stay strictly
increasing). After the release:

* ``R``, ``theta``, ``r_com``, ``v_com``, ``E_kin``, ``E_grav``, ``H`` continue (CoM and totals of all
  bodies); accumulated ``W_*`` (motor, reel work) and ``E_dissipated`` stay at their release values,
  powers ``P_*`` and ``E_elastic`` are 0 (no motor, no tether: the strain energy at the cut leaves the
  model, so the energy audit steps by E_elastic there);
* observables that need the tether (``psi``, ``psi_dot``, ``alpha``, ``gamma``, ``L1``, tensions, …)
  are NaN, and so is ``tether_position``;
* ``body_position``/``body_quaternion`` keep every body; a massless body (the dumbbell hub marker)
  follows the CoM of the flying bodies with its release orientation;
* ``eps_payload1``, ``h_payload1``, ``eps_payload2``, ``h_payload2``, ``eps_facility``, ``h_facility``
  (on ``t``, whole run): the two-body specific energy ½v² − μ/r (J/kg) and the magnitude of the
  specific angular momentum |r × v| (m²/s) of each payload's CoM and of the facility's CoM (every
  non-payload body). Osculating before the release, constant after it for a payload (to 1e-9 over an
  orbit: tests/test_release.py).

The release summary is in flat attributes (they survive NetCDF), see :func:`release_summary` and
:func:`release_table`: ``release_time_s``, ``release_orbits``, ``release_kind``, ``release_condition``,
``release_psi_rad``, ``release_psi_residual_rad``, ``release_theta_rad``, …, and per body
``X`` ∈ {``system``, ``payload1``, ``payload2``, ``facility``}: ``release_X_a_m``, ``_e``, ``_r_per_m``,
``_r_apo_m``, ``_i_rad``, ``_raan_rad``, ``_argp_rad``, ``_nu_rad``, ``_period_s``, ``_eps_J_kg``,
``_h_m2_s``, ``_mass_kg``, ``_speed_m_s``; for payloads and facility also ``_dv_m_s`` and its components
``_dv_radial_m_s``, ``_dv_along_m_s``, ``_dv_normal_m_s``. ``system`` is the whole system's CoM just
before the cut: the pre-release orbit, against whose velocity Δv is measured (local frame at the
system CoM: radial out, along-track = normal × radial, normal = orbit normal). Re-entry:
``release_perigee_floor_m`` (Earth radius + 100 km), ``release_lowest_perigee_m``,
``release_lowest_perigee_body`` and ``release_reentry_bodies`` (comma-separated, "" when none; a
:class:`ReentryWarning` is issued otherwise; every flying body is checked, tether mass points too).
The event search: ``release_hermite_estimate_s``, ``release_hermite_residual_rad`` (ψ residual of the
Hermite estimate), ``release_refined``, ``release_sample_interval_start_s``/``_end_s``,
``release_resumed_from_s`` (phase B's checkpoint time, 0: from the start). The free flight:
``after_orbits``, ``after_step_s``, ``after_sample_interval_s``, ``after_status``,
``after_surface_crossings`` (``"payload2@12345.6s"``: bodies whose pose samples went below the Earth's
surface, "" when none; they fly on as points through the Earth, nothing models an impact).
``release_rows`` lists the table's rows.

Condition syntax for the CLI (``mmet-mb run --release-when``), see :func:`parse_release_when`:
``"psi=0,theta=-0.2:0.2"`` with optional ``payload=2``, ``not_before=SECONDS`` and
``pick=first|nearest``; values in rad and s, ``pi`` allowed (``theta=-pi/4:pi/4``).
"""

from __future__ import annotations

import ast
import math
import operator
import os
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from . import orbit as kepler
from .builders.free_flight import FreeBody, cylinder_inertia_about, free_flight
from .errors import MmetError, ParameterError
from .gravity import gravity_points
from .observables import States, scalar_observables
from .orbit import perifocal_to_eci
from .parameters import Parameters, validate
from .results import Results
from .scene import Scene
from .simulation import Checkpoint, current_states, initial_results, simulate

TWO_PI = 2.0 * math.pi
MAX_AFTER_ORBITS = 100.0          # cap of after_orbits="longest"


# -- what and when ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReleaseAt:
    """Cut the tether at a given time, s (0: the initial state)."""

    time_s: float


@dataclass(frozen=True)
class ReleaseWhen:
    """Cut at the first moment ψ of ``payload`` crosses ``psi`` (mod 2π) with θ mod 2π in ``theta_window``.

    ψ of payload 1 is the in-plane angle of the tether (hub → payload 1) from the local outward
    vertical, so ``psi=0`` puts payload 1 at the top; ``payload=2`` measures the same for payload 2
    (ψ₁ = psi + π). ``theta_window=(θ0, θ1)`` in rad, taken mod 2π (``(-0.2, 0.2)``: perigee ± 0.2 rad;
    None: any θ). ``not_before_s``: ignore crossings before this time. Crossings in either spin
    direction count. ``pick``: ``"first"`` takes the first crossing that meets the condition;
    ``"nearest"`` waits until θ leaves the window again and takes the crossing of that pass whose θ
    is nearest the window's centre (e.g. the ψ = 0 crossing closest to perigee).
    """

    psi: float = 0.0
    theta_window: tuple[float, float] | None = None
    payload: int = 1
    not_before_s: float = 0.0
    pick: str = "first"

    def describe(self) -> str:
        window = "any" if self.theta_window is None else f"[{self.theta_window[0]:.6g}, {self.theta_window[1]:.6g}]"
        text = f"psi={self.psi:.6g} rad (payload {self.payload}), theta in {window} rad"
        text += f", not before {self.not_before_s:.6g} s" if self.not_before_s else ""
        return text + (", nearest the window centre" if self.pick == "nearest" else "")


class ReleaseNotFound(MmetError, RuntimeError):
    """The release condition was not met within the searched time."""


class ReentryWarning(UserWarning):
    """A released body's perigee is below the Earth's surface plus 100 km."""


# -- the condition: parsing and the crossing search ---------------------------------------------------
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}


def _number(text: str, what: str) -> float:
    """A float, ``pi`` or a small arithmetic expression of them (``-pi/4``, ``2*pi/3``)."""
    def value(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = value(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](value(node.left), value(node.right))
        raise ValueError
    try:
        result = value(ast.parse(text.strip(), mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError):
        raise ParameterError(f"--release-when: {what} = {text.strip()!r} is not a number") from None
    if not math.isfinite(result):
        raise ParameterError(f"--release-when: {what} = {text.strip()!r} is not finite")
    return result


def parse_release_when(text: str) -> ReleaseWhen:
    """Parse ``"psi=0,theta=-0.2:0.2[,payload=2][,not_before=31890][,pick=nearest]"`` (rad, s; ``pi`` allowed).

    ``psi``: target spin angle of the payload (default 0: at the top); ``theta``: true-anomaly window
    ``lo:hi`` (mod 2π; omit for any θ); ``payload``: 1 or 2; ``not_before``: earliest time, s;
    ``pick``: ``first`` (default) or ``nearest`` (the crossing of the window pass nearest its centre).
    """
    fields: dict[str, str] = {}
    for item in text.split(","):
        if not item.strip():
            continue
        key, sep, val = item.partition("=")
        key = key.strip()
        if not sep or not val.strip():
            raise ParameterError(f"--release-when: {item.strip()!r} must look like key=value "
                                 "(e.g. \"psi=0,theta=-0.2:0.2\")")
        if key not in ("psi", "theta", "payload", "not_before", "pick"):
            raise ParameterError(f"--release-when: unknown key {key!r}; allowed: psi, theta, payload, not_before, pick")
        if key in fields:
            raise ParameterError(f"--release-when: {key} is given twice")
        fields[key] = val.strip()
    psi = _number(fields["psi"], "psi") if "psi" in fields else 0.0
    window = None
    if "theta" in fields:
        lo, sep, hi = fields["theta"].partition(":")
        if not sep:
            raise ParameterError("--release-when: theta needs a window lo:hi in rad (e.g. theta=-0.2:0.2); "
                                 "a single true anomaly is almost never met at the same instant as psi")
        window = (_number(lo, "theta (low)"), _number(hi, "theta (high)"))
    payload = 1
    if "payload" in fields:
        if fields["payload"] not in ("1", "2"):
            raise ParameterError(f"--release-when: payload = {fields['payload']!r} must be 1 or 2")
        payload = int(fields["payload"])
    not_before = _number(fields["not_before"], "not_before") if "not_before" in fields else 0.0
    condition = ReleaseWhen(psi, window, payload, not_before, fields.get("pick", "first"))
    _check_condition(condition)
    return condition


def _check_condition(c: ReleaseWhen) -> None:
    if c.payload not in (1, 2):
        raise ParameterError(f"release payload = {c.payload!r} must be 1 or 2")
    if c.theta_window is not None:
        lo, hi = c.theta_window
        if not (math.isfinite(lo) and math.isfinite(hi)) or not 0.0 < hi - lo <= TWO_PI:
            raise ParameterError(f"release theta window ({lo:g}, {hi:g}) rad must have 0 < high − low ≤ 2π")
    if not (math.isfinite(c.not_before_s) and c.not_before_s >= 0.0):
        raise ParameterError(f"release not_before = {c.not_before_s!r} s must be ≥ 0")
    if c.pick not in ("first", "nearest"):
        raise ParameterError(f"release pick = {c.pick!r} must be first or nearest")
    if c.pick == "nearest" and c.theta_window is None:
        raise ParameterError("release pick = nearest needs a theta window (nearest to its centre)")


def in_window(theta: float, window: tuple[float, float] | None) -> bool:
    """θ (rad, any branch) lies in the window [θ0, θ1] taken mod 2π."""
    if window is None:
        return True
    lo, hi = window
    return (theta - lo) % TWO_PI <= hi - lo


def hermite_crossing(phi0: float, phi1: float, dphi0: float, dphi1: float, dt: float, level: float) -> float:
    """First s ∈ (0, 1] where the cubic Hermite interpolant of φ reaches ``level``.

    φ(0) = phi0, φ(1) = phi1 with rates dphi0, dphi1 (per unit time; the interval is dt long). Falls
    back to linear interpolation if rounding leaves the cubic without a root in the interval.
    """
    d, c = phi0 - level, dt * dphi0
    b = 3.0 * (phi1 - phi0) - dt * (2.0 * dphi0 + dphi1)
    a = 2.0 * (phi0 - phi1) + dt * (dphi0 + dphi1)
    roots = np.roots([a, b, c, d]) if abs(a) + abs(b) + abs(c) > 0 else np.array([])
    real = [r.real for r in roots if abs(r.imag) <= 1e-9 and -1e-12 < r.real <= 1.0 + 1e-12]
    if real:
        return float(min(max(min(real), 0.0), 1.0))
    return float((level - phi0) / (phi1 - phi0))


@dataclass
class _Event:
    t: float                    # Hermite estimate of the event time, s
    t0: float                   # the sample interval [t0, t1] that contains it
    t1: float
    level: float                # the crossed value of the (unwrapped) ψ₁, rad
    theta: float                # Hermite estimate of θ at t, rad


class _CrossingSearch:
    """``on_chunk`` watcher of phase A. Also keeps the last restart checkpoint that precedes the event."""

    def __init__(self, condition: ReleaseWhen, normal: np.ndarray, checkpoint_path: str | None, safe_path: str | None):
        self.c = condition
        self.target = condition.psi + (math.pi if condition.payload == 2 else 0.0)
        self.normal = normal
        self.prev = None            # (t, ψ₁ unwrapped, ψ̇, θ unwrapped, θ̇) of the last sample seen
        self.event: _Event | None = None
        self.candidates: list[_Event] = []     # pick = "nearest": crossings of the current window pass
        self.checkpoint_path, self.safe_path = checkpoint_path, safe_path
        self.safe_time_s: float | None = None

    def __call__(self, chunk) -> bool:
        t = np.asarray(chunk["t"], float)
        psi = np.asarray(chunk["psi_inertial"]) - np.asarray(chunk["theta"])
        theta = np.asarray(chunk["theta"], float)
        r, v = np.asarray(chunk["r_com"]), np.asarray(chunk["v_com"])
        theta_dot = np.einsum("ni,i->n", np.cross(r, v), self.normal) / np.einsum("ni,ni->n", r, r)
        psi_dot = np.asarray(chunk["psi_dot"], float)
        if self.prev is not None:
            t = np.append(self.prev[0], t)
            psi, theta = np.append(self.prev[1], psi), np.append(self.prev[3], theta)
            psi_dot, theta_dot = np.append(self.prev[2], psi_dot), np.append(self.prev[4], theta_dot)
        psi, theta = np.unwrap(psi), np.unwrap(theta)
        if self.prev is not None:   # keep the branch of the previous chunk (np.unwrap starts from it)
            psi += self.prev[1] - psi[0]
            theta += self.prev[3] - theta[0]
        step = np.abs(np.diff(psi))
        if step.size and step.max() > 0.5 * math.pi:
            raise ParameterError(f"the spin turns {step.max():.3g} rad between samples: too coarse to find a "
                                 "ψ crossing; raise solver.samples_per_orbit")
        for k in range(len(t) - 1):
            found = self._interval(t[k], t[k + 1], psi[k], psi[k + 1], psi_dot[k], psi_dot[k + 1],
                                   theta[k], theta[k + 1], theta_dot[k], theta_dot[k + 1])
            if found is not None and self.c.pick == "first":
                self.event = found
                return False
            if found is not None:
                self.candidates.append(found)
            if self.candidates and not in_window(theta[k + 1], self.c.theta_window):
                self.finish()
                return False
        self.prev = (t[-1], psi[-1], psi_dot[-1], theta[-1], theta_dot[-1])
        # No event and no candidate up to here: a checkpoint written at the end of this chunk precedes them.
        if not self.candidates and self.checkpoint_path and os.path.exists(self.checkpoint_path):
            os.replace(self.checkpoint_path, self.safe_path)
            self.safe_time_s = float(t[-1])
        return True

    def finish(self) -> None:
        """Choose among the pending candidates (pick = "nearest"): θ nearest the window's centre."""
        if self.event is None and self.candidates:
            centre = 0.5 * sum(self.c.theta_window)
            self.event = min(self.candidates, key=lambda e: abs(math.remainder(e.theta - centre, TWO_PI)))

    def _interval(self, t0, t1, p0, p1, dp0, dp1, th0, th1, dth0, dth1) -> _Event | None:
        if t1 < self.c.not_before_s:
            return None
        f0, f1 = p0 - self.target, p1 - self.target
        if f1 > f0:
            m = math.floor(f1 / TWO_PI)
            if not TWO_PI * m > f0:
                return None
        elif f1 < f0:
            m = math.ceil(f1 / TWO_PI)
            if not TWO_PI * m < f0:
                return None
        else:
            return None
        level = self.target + TWO_PI * m
        dt = t1 - t0
        s = hermite_crossing(p0, p1, dp0, dp1, dt, level)
        t_event = t0 + s * dt
        if t_event < self.c.not_before_s:
            return None
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        theta = h00 * th0 + h10 * dt * dth0 + h01 * th1 + h11 * dt * dth1
        if not in_window(theta, self.c.theta_window):
            return None
        return _Event(float(t_event), float(t0), float(t1), float(level), float(theta))


# -- the simulation phases -------------------------------------------------------------------------------
SceneFactory = Callable[[Parameters], Scene]


def _factory(model_or_scene_factory, build_options: dict | None) -> SceneFactory:
    if isinstance(model_or_scene_factory, str):
        from .builders import build
        name, options = model_or_scene_factory, dict(build_options or {})
        return lambda p: build(name, p, **options)
    if callable(model_or_scene_factory):
        return model_or_scene_factory
    raise ParameterError("simulate_with_release needs a model name or a scene factory params -> Scene")


def _body_groups(scene: Scene) -> tuple[list[str], list[str]]:
    """(payload body names, facility body names with mass): the facility is every non-payload body."""
    payloads = [name for name in scene.payloads]
    facility = [b.name for b in scene.bodies if b.name not in payloads and b.mass_kg > 0.0]
    return payloads, facility


def _two_body(r: np.ndarray, v: np.ndarray, mu: float) -> tuple[np.ndarray, np.ndarray]:
    return 0.5 * np.einsum("ni,ni->n", v, v) - mu / np.linalg.norm(r, axis=1), np.linalg.norm(np.cross(r, v), axis=1)


def _centre_of_mass(states: States, names: list[str]) -> tuple[np.ndarray, np.ndarray, float]:
    masses = [states.scene.body(n).mass_kg for n in names]
    total = float(sum(masses))
    r = sum(m * states.body_position(n) for m, n in zip(masses, names)) / total
    v = sum(m * states.body_velocity(n) for m, n in zip(masses, names)) / total
    return r, v, total


def _two_body_observables(payloads: list[str], facility: list[str], mu: float):
    """scene.extra_observables entry: eps_* (J/kg) and h_* (m²/s) of the payloads and the facility's CoM."""
    def observe(states: States) -> dict:
        out = {}
        for name in payloads:
            out[f"eps_{name}"], out[f"h_{name}"] = _two_body(states.body_position(name), states.body_velocity(name), mu)
        if facility:
            r, v, _ = _centre_of_mass(states, facility)
            out["eps_facility"], out["h_facility"] = _two_body(r, v, mu)
        return out
    return observe


def _prepare(scene: Scene) -> Scene:
    """Add the two-body observables of the payloads and the facility (the same set in every phase)."""
    payloads, facility = _body_groups(scene)
    scene.extra_observables.append(_two_body_observables(payloads, facility, scene.params.orbit.mu))
    return scene


def _run_to(factory: SceneFactory, params: Parameters, t_end: float, *, resume: str | None, max_step_s,
            progress) -> tuple[Results, Scene]:
    scene = _prepare(factory(params))
    if t_end == 0.0:
        return initial_results(scene), scene
    results = simulate(scene, t_end / params.orbit.period_s, max_step_s=max_step_s, progress=progress, resume=resume)
    if results.ds.attrs.get("status") != "complete":
        raise MmetError(f"the pre-release run stopped early: {results.ds.attrs.get('status_reason', '')}")
    return results, scene


def _psi_theta(states: States, target: float) -> tuple[float, float, float]:
    """(ψ₁ − target wrapped to (−π, π], ψ̇, θ) from exact states."""
    obs = scalar_observables(states)
    psi = float(obs["psi_inertial"][0] - obs["theta"][0])
    return math.remainder(psi - target, TWO_PI), float(obs["psi_dot"][0]), float(obs["theta"][0])


def _default_restart_every(orbits: float) -> float:
    """Checkpoints in phase A: about 20 per run, at most one per orbit."""
    return max(1.0, orbits / 20.0)


def simulate_with_release(model_or_scene_factory: str | SceneFactory, params: Parameters | None = None,
                          orbits: float | None = None, release: ReleaseAt | ReleaseWhen | None = None,
                          after_orbits: float | str = 1.0, *, build_options: dict | None = None,
                          max_step_s: float | None = None, after_max_step_s: float | None = None,
                          progress: bool | None = None, restart_every_orbits: float | str | None = "auto",
                          psi_tolerance_rad: float = 1e-9, warn: bool = True) -> Results:
    """Simulate a model, cut the tether at the release and follow the free bodies (see the module doc).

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
    """
    params = validate(params if params is not None else Parameters())
    factory = _factory(model_or_scene_factory, build_options)
    T = params.orbit.period_s
    if not (isinstance(psi_tolerance_rad, (int, float)) and psi_tolerance_rad > 0):
        raise ParameterError(f"psi_tolerance_rad = {psi_tolerance_rad!r} must be > 0")
    info: dict = {}
    if isinstance(release, ReleaseAt):
        t_rel = float(release.time_s)
        limit = (orbits if orbits is not None else 1e5) * T
        if not (math.isfinite(t_rel) and 0.0 <= t_rel <= limit):
            raise ParameterError(f"release time {release.time_s!r} s is outside the allowed range [0, {limit:.6g}] s")
        pre, scene = _run_to(factory, params, t_rel, resume=None, max_step_s=max_step_s, progress=progress)
        info.update(release_kind="time", release_condition=f"t = {t_rel:.12g} s")
    elif isinstance(release, ReleaseWhen):
        _check_condition(release)
        if orbits is None:
            raise ParameterError("a release condition needs orbits: the longest pre-release span to search (Tn)")
        pre, scene, info = _search_and_approach(factory, params, orbits, release, max_step_s=max_step_s,
                                                progress=progress, restart_every_orbits=restart_every_orbits,
                                                tolerance=psi_tolerance_rad)
    else:
        raise ParameterError("release must be given: ReleaseAt(time_s=...) or ReleaseWhen(psi=..., theta_window=...)")
    t_release = float(pre.t[-1])
    states = current_states(scene, t_release)
    summary = summarise_release(scene, states, warn=warn)
    summary.update(info)
    bodies = release_bodies(scene, states)
    after = _after_orbits(after_orbits, summary, T)
    ff = free_flight(params, bodies)
    ff.extra_observables.append(_two_body_observables(*_body_groups(scene), params.orbit.mu))
    watch = _SurfaceWatch([b.name for b in ff.bodies], params.orbit.earth_radius_m, t_release)
    post = simulate(ff, after, max_step_s=after_max_step_s, progress=progress, on_chunk=watch)
    summary["after_surface_crossings"] = watch.text()
    if watch.first and warn:
        warnings.warn(f"released bodies passed below the Earth's surface (first pose sample below): {watch.text()}",
                      ReentryWarning, stacklevel=2)
    return _merge(pre, post, t_release, scene, summary, after)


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


def _search_and_approach(factory, params, orbits, condition: ReleaseWhen, *, max_step_s, progress,
                         restart_every_orbits, tolerance) -> tuple[Results, Scene, dict]:
    scene_a = _prepare(factory(params))
    if not scene_a.payloads:
        raise ParameterError(f"model {scene_a.model} has no tether: a ψ release condition needs payloads")
    o = params.orbit
    normal = perifocal_to_eci(o.inclination_rad, o.raan_rad, o.arg_perigee_rad)[:, 2]
    every = _default_restart_every(orbits) if restart_every_orbits == "auto" else restart_every_orbits
    if every is not None and not (isinstance(every, (int, float)) and not isinstance(every, bool) and every > 0):
        raise ParameterError(f"restart_every_orbits = {restart_every_orbits!r} must be > 0, \"auto\" or None")
    with tempfile.TemporaryDirectory(prefix="mmet_release_") as tmp:
        ckpt = os.path.join(tmp, "phase_a.checkpoint") if every else None
        safe = os.path.join(tmp, "before_event.checkpoint") if every else None
        search = _CrossingSearch(condition, normal, ckpt, safe)
        searched = simulate(scene_a, orbits, max_step_s=max_step_s, progress=progress, on_chunk=search,
                            checkpoint=Checkpoint(ckpt, every) if every else None)
        if searched.ds.attrs.get("status") == "interrupted":
            raise KeyboardInterrupt
        search.finish()
        if search.event is None:
            raise ReleaseNotFound(f"release condition ({condition.describe()}) not met within Tn = {orbits:g} "
                                  f"(t = {orbits * o.period_s:.6g} s)")
        event = search.event
        resume = safe if search.safe_time_s is not None else None
        pre, scene = _run_to(factory, params, event.t, resume=resume, max_step_s=max_step_s, progress=progress)
        t_star = float(pre.t[-1])
        residual, psi_dot, theta = _psi_theta(current_states(scene, t_star), search.target)
        hermite_residual, refined = residual, False
        if abs(residual) > tolerance and psi_dot != 0.0:
            t_new = t_star - residual / psi_dot
            if search.safe_time_s is not None and t_new <= search.safe_time_s:
                resume = None
            pre, scene = _run_to(factory, params, t_new, resume=resume, max_step_s=max_step_s, progress=progress)
            t_star = float(pre.t[-1])
            residual, psi_dot, theta = _psi_theta(current_states(scene, t_star), search.target)
            refined = True
    info = dict(release_kind="condition", release_condition=condition.describe(),
                release_psi_target_rad=search.target, release_psi_residual_rad=residual,
                release_hermite_estimate_s=event.t, release_hermite_residual_rad=hermite_residual,
                release_refined=int(refined), release_sample_interval_start_s=event.t0,
                release_sample_interval_end_s=event.t1, release_theta_in_window=int(in_window(theta, condition.theta_window)),
                release_resumed_from_s=search.safe_time_s if search.safe_time_s is not None else 0.0)
    return pre, scene, info


def _after_orbits(after_orbits, summary: dict, T: float) -> float:
    if after_orbits == "longest":
        periods = [summary.get(f"release_{k}_period_s", math.inf) for k in ("payload1", "payload2", "facility")]
        bound = [p for p in periods if math.isfinite(p)]
        after = max(bound) / T if bound else 1.0
        if after > MAX_AFTER_ORBITS:
            warnings.warn(f"the longest new orbit is {after:.3g} T; following only {MAX_AFTER_ORBITS:g} T", stacklevel=3)
            after = MAX_AFTER_ORBITS
        return after
    if not (isinstance(after_orbits, (int, float)) and not isinstance(after_orbits, bool)
            and math.isfinite(after_orbits) and 0 < after_orbits <= 1e5):
        raise ParameterError(f"after_orbits = {after_orbits!r} must be a number in (0, 1e5] or \"longest\"")
    return float(after_orbits)


# -- the released bodies and the summary ---------------------------------------------------------------
def release_bodies(scene: Scene, states: States) -> list[FreeBody]:
    """Every body of ``scene`` as a :class:`FreeBody` with its state at the (single) sample of ``states``.

    Inertia: a body alone at the origin of a rigid node keeps the node's inertia and gravity points;
    other cylinders get the solid-cylinder inertia of their mass, radius, length and axis; points are
    mass points. Massless bodies are returned with mass 0 (free_flight leaves them out).
    """
    out = []
    for b in scene.bodies:
        node = scene.node(b.node_name)
        on_node = [x for x in scene.bodies if x.node_name == b.node_name and x.mass_kg > 0.0]
        rotation = states.body_rotation(b.name)[0]
        common = dict(name=b.name, mass_kg=float(b.mass_kg), shape=b.shape,
                      position=states.body_position(b.name)[0].copy(), velocity=states.body_velocity(b.name)[0].copy(),
                      rotation=np.array(rotation), omega=states.omega_global(node.name)[0].copy(),
                      radius_m=float(b.radius_m), length_m=float(b.length_m), axis_local=np.asarray(b.axis_local, float))
        if node.kind == "rigid" and on_node == [b] and np.allclose(b.local_position, 0.0, atol=1e-12) \
                and math.isclose(node.mass_kg, b.mass_kg, rel_tol=1e-12):
            R = np.asarray(b.local_rotation, float)          # body frame → node frame
            inertia = R.T @ node.inertia_local @ R
            gravity_set = (node.gravity_points_local @ R, node.gravity_masses_kg.copy())
            out.append(FreeBody(**common, inertia_local=inertia, gravity_set=gravity_set))
        elif b.shape == "cylinder" and b.mass_kg > 0.0:
            inertia = cylinder_inertia_about(b.mass_kg, b.radius_m, b.length_m, b.axis_local)
            out.append(FreeBody(**common, inertia_local=inertia, gravity_set=gravity_points(b.mass_kg, inertia)))
        else:
            out.append(FreeBody(**common))
    return out


_ELEMENT_KEYS = ("a_m", "e", "r_per_m", "r_apo_m", "i_rad", "raan_rad", "argp_rad", "nu_rad", "period_s",
                 "eps_J_kg", "h_m2_s", "speed_m_s")


def _element_attrs(prefix: str, r: np.ndarray, v: np.ndarray, mu: float) -> dict:
    el = kepler.elements_from_state(r, v, mu)
    period = kepler.period(el.a_m, mu) if el.e < 1.0 and el.a_m > 0 else math.inf
    values = (el.a_m, el.e, el.perigee_radius_m, el.apogee_radius_m, el.inclination, el.raan, el.arg_perigee,
              el.true_anomaly, period, el.specific_energy, el.specific_angular_momentum, np.linalg.norm(v))
    return {f"{prefix}_{k}": float(x) for k, x in zip(_ELEMENT_KEYS, values)}


def summarise_release(scene: Scene, states: States, *, warn: bool = True) -> dict:
    """Flat release summary (attribute names in the module doc) from the state at the release."""
    p = scene.params
    mu = p.orbit.mu
    payloads, facility = _body_groups(scene)
    obs = scalar_observables(states)
    t = float(states.t[0])
    r_sys, v_sys = obs["r_com"][0], obs["v_com"][0]
    radial = r_sys / np.linalg.norm(r_sys)
    normal = np.cross(r_sys, v_sys)
    normal /= np.linalg.norm(normal)
    along = np.cross(normal, radial)
    out: dict = {"release_time_s": t, "release_orbits": t / p.orbit.period_s,
                 "release_theta_rad": math.remainder(float(obs["theta"][0]), TWO_PI),
                 "release_mu": mu, "release_system_mass_kg": float(scene.total_mass_kg)}
    if scene.payloads:
        psi = float(obs["psi_inertial"][0] - obs["theta"][0])
        out.update(release_psi_rad=math.remainder(psi, TWO_PI), release_psi_dot_rad_s=float(obs["psi_dot"][0]),
                   release_spin_rate_inertial_rad_s=float(obs["psi_dot"][0]) + float(
                       np.cross(r_sys, v_sys) @ normal / (r_sys @ r_sys)))
    out.update(_element_attrs("release_system", r_sys, v_sys, mu))
    groups = [(name, [name]) for name in payloads] + ([("facility", facility)] if facility else [])
    names = ["system"]
    for key, members in groups:
        r, v, mass = _centre_of_mass(states, members)
        r, v = r[0], v[0]
        out.update(_element_attrs(f"release_{key}", r, v, mu))
        dv = v - v_sys
        out.update({f"release_{key}_mass_kg": mass, f"release_{key}_dv_m_s": float(np.linalg.norm(dv)),
                    f"release_{key}_dv_radial_m_s": float(dv @ radial), f"release_{key}_dv_along_m_s": float(dv @ along),
                    f"release_{key}_dv_normal_m_s": float(dv @ normal)})
        names.append(key)
    out["release_system_mass_kg"] = float(scene.total_mass_kg)
    out["release_rows"] = ",".join(names)
    # Re-entry: every flying body, not only the summary rows (tether mass points fly too).
    floor = p.orbit.reentry_floor_m
    perigees = {}
    for b in scene.bodies:
        if b.mass_kg > 0.0:
            el = kepler.elements_from_state(states.body_position(b.name)[0], states.body_velocity(b.name)[0], mu)
            perigees[b.name] = float(el.perigee_radius_m)
    lowest = min(perigees, key=perigees.get)
    low = [n for n, r in perigees.items() if r < floor]
    out.update(release_perigee_floor_m=floor, release_lowest_perigee_m=perigees[lowest],
               release_lowest_perigee_body=lowest, release_reentry_bodies=",".join(low))
    if low and warn:
        text = ", ".join(f"{n} ({perigees[n] / 1e3:.1f} km)" for n in low)
        warnings.warn(f"released bodies with perigee below Earth radius + 100 km = {floor / 1e3:.1f} km: {text}",
                      ReentryWarning, stacklevel=3)
    return out


def release_summary(results: Results | xr.Dataset | dict) -> dict:
    """The ``release_*`` attributes of a results object (or dataset, or attrs dict)."""
    attrs = results.ds.attrs if isinstance(results, Results) else getattr(results, "attrs", results)
    summary = {k: v for k, v in attrs.items() if k.startswith("release_")}
    if "release_time_s" not in summary:
        raise ParameterError("these results hold no payload release (no release_time_s attribute)")
    return summary


def release_table(results: Results | xr.Dataset | dict) -> str:
    """The release summary as a printable text table (km, deg, m/s)."""
    s = release_summary(results)
    deg = math.degrees
    lines = [f"Release at t = {s['release_time_s']:.6f} s (Tn = {s['release_orbits']:.6f}), "
             f"true anomaly θ = {s['release_theta_rad']:.6f} rad; {s.get('release_kind', '')}: "
             f"{s.get('release_condition', '')}"]
    if "release_psi_rad" in s:
        lines.append(f"ψ = {s['release_psi_rad']:.3e} rad, ψ̇ = {s['release_psi_dot_rad_s']:.6e} rad/s, "
                     f"inertial spin rate {s['release_spin_rate_inertial_rad_s']:.6e} rad/s")
    if "release_psi_residual_rad" in s:
        lines.append(f"event time: Hermite residual {s['release_hermite_residual_rad']:.2e} rad, "
                     f"final residual {s['release_psi_residual_rad']:.2e} rad "
                     f"({'refined once' if s.get('release_refined') else 'no refinement needed'})")
    head = (f"{'body':<10} {'mass kg':>9} {'a km':>11} {'e':>9} {'r_per km':>10} {'r_apo km':>11} {'i deg':>7} "
            f"{'ω deg':>8} {'ν deg':>8} {'T s':>9} {'Δv m/s':>8} {'Δv_r':>7} {'Δv_t':>8} {'Δv_n':>6}")
    lines += [head, "-" * len(head)]
    for key in str(s.get("release_rows", "system")).split(","):
        g = lambda k: s.get(f"release_{key}_{k}", math.nan)  # noqa: E731
        label = "system*" if key == "system" else key
        mass = s["release_system_mass_kg"] if key == "system" else g("mass_kg")
        dv = ("" if key == "system" else
              f" {g('dv_m_s'):>8.2f} {g('dv_radial_m_s'):>7.2f} {g('dv_along_m_s'):>8.2f} {g('dv_normal_m_s'):>6.2f}")
        lines.append(f"{label:<10} {mass:>9.1f} {g('a_m') / 1e3:>11.3f} {g('e'):>9.6f} {g('r_per_m') / 1e3:>10.3f} "
                     f"{g('r_apo_m') / 1e3:>11.3f} {deg(g('i_rad')):>7.3f} {deg(g('argp_rad')) % 360:>8.3f} "
                     f"{deg(g('nu_rad')) % 360:>8.3f} {g('period_s'):>9.1f}{dv}")
    lines.append("* system: the whole system's centre of mass just before the cut (the pre-release orbit); "
                 "Δv relative to its velocity (radial, along-track, normal)")
    floor, low = s["release_perigee_floor_m"], s.get("release_reentry_bodies", "")
    if low:
        lines.append(f"RE-ENTRY WARNING: perigee below {floor / 1e3:.1f} km (Earth radius + 100 km): {low}")
    else:
        lines.append(f"re-entry check: every body's perigee is above {floor / 1e3:.1f} km (Earth radius + 100 km); "
                     f"lowest {s['release_lowest_perigee_m'] / 1e3:.3f} km ({s['release_lowest_perigee_body']})")
    return "\n".join(lines)


# -- one Results over the whole run ---------------------------------------------------------------------
UNITS = {"eps_payload1": "J/kg", "eps_payload2": "J/kg", "eps_facility": "J/kg",
         "h_payload1": "m^2/s", "h_payload2": "m^2/s", "h_facility": "m^2/s"}


def _hold(name: str) -> bool:
    """Accumulated work and dissipation (W_motor, W_reel, E_dissipated) stay at their release values."""
    return name.startswith("W_") or name == "E_dissipated"


def _zero(name: str) -> bool:
    """Powers and the elastic energy are 0 after the cut: no motor, no reel, no tether."""
    return name.startswith("P_") or name == "E_elastic"


def _merge(pre: Results, post: Results, t_release: float, scene: Scene, summary: dict, after: float) -> Results:
    a, b = pre.ds, post.ds
    n_post, np_post = b.sizes["t"] - 1, b.sizes["t_pose"] - 1       # the first post sample repeats the release
    t = np.concatenate([a["t"].values, b["t"].values[1:] + t_release])
    t_pose = np.concatenate([a["t_pose"].values, b["t_pose"].values[1:] + t_release])
    ds = a.drop_dims(["t", "t_pose"])
    ds = ds.assign_coords(t=("t", t, {"units": "s"}), t_pose=("t_pose", t_pose, {"units": "s"}))
    for name, var in a.data_vars.items():
        if "t" in var.dims:
            values = var.values
            if name in b:
                after_values = b[name].values[1:]
                if name == "theta":   # keep the unwrapped branch
                    after_values = after_values + TWO_PI * round((values[-1] - b[name].values[0]) / TWO_PI)
            elif _hold(name):
                after_values = np.repeat(values[-1:], n_post, axis=0)
            elif _zero(name):
                after_values = np.zeros((n_post,) + values.shape[1:])
            else:
                after_values = np.full((n_post,) + values.shape[1:], np.nan)
            ds[name] = (var.dims, np.concatenate([values, after_values]), dict(var.attrs))
    for name in b.data_vars:    # only in the free flight (none today, but keep whatever it adds)
        if "t" in b[name].dims and name not in ds:
            values = b[name].values
            ds[name] = (b[name].dims, np.concatenate([np.full((a.sizes["t"],) + values.shape[1:], np.nan), values[1:]]))
    bodies = list(a["body"].values)
    flying = list(b["body"].values)
    for name in ("body_position", "body_quaternion"):
        pre_values = a[name].transpose("t_pose", "body", ...).values
        post_values = np.empty((np_post,) + pre_values.shape[1:])
        for j, body in enumerate(bodies):
            if body in flying:
                post_values[:, j] = b[name].sel(body=body).transpose("t_pose", ...).values[1:]
            elif name == "body_position":      # massless marker: follows the CoM of the flying bodies
                m = b["body_mass"].values
                positions = b["body_position"].transpose("t_pose", "body", "xyz").values[1:]
                post_values[:, j] = np.einsum("b,nbi->ni", m, positions) / m.sum()
            else:
                post_values[:, j] = pre_values[-1, j]
        ds[name] = (("t_pose", "body", a[name].dims[-1]), np.concatenate([pre_values, post_values]), dict(a[name].attrs))
    if "tether_position" in a:
        values = a["tether_position"].transpose("t_pose", "tether_point", "xyz").values
        ds["tether_position"] = (("t_pose", "tether_point", "xyz"),
                                 np.concatenate([values, np.full((np_post,) + values.shape[1:], np.nan)]),
                                 dict(a["tether_position"].attrs))
    for name, unit in UNITS.items():
        if name in ds:
            ds[name].attrs["units"] = unit
    status = a.attrs.get("status", "complete")
    after_status = b.attrs.get("status", "complete")
    ds.attrs.update(summary)
    ds.attrs.update(after_orbits=after, after_step_s=b.attrs["step_s"], after_sample_interval_s=b.attrs["sample_interval_s"],
                    after_status=after_status, after_status_reason=b.attrs.get("status_reason", ""),
                    after_model=b.attrs.get("model", "free_flight"),
                    requested_end_time_s=t_release + float(b.attrs["requested_end_time_s"]),
                    status=status if status != "complete" else after_status,
                    interrupted=int(after_status == "interrupted" or status == "interrupted"))
    return Results(ds)


# -- the orbits plot ------------------------------------------------------------------------------------
def plot_release_orbits(results: Results, path: str | Path) -> Path:
    """PNG of the Earth and the osculating orbits at release (facility, both payloads, pre-release system),
    drawn in the pre-release orbital plane, with the post-release tracks of the payloads (matplotlib Agg)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    s = release_summary(results)
    p = results.params
    mu = s["release_mu"]
    plane = perifocal_to_eci(p.orbit.inclination_rad, p.orbit.raan_rad, p.orbit.arg_perigee_rad)
    fig, ax = plt.subplots(figsize=(7, 7))
    R_E = p.orbit.earth_radius_m / 1e3
    ax.add_patch(plt.Circle((0, 0), R_E, color="#9cc3e6", zorder=0, label="Earth"))
    ax.add_patch(plt.Circle((0, 0), s["release_perigee_floor_m"] / 1e3, fill=False, ls=":", color="0.5",
                            label="Earth radius + 100 km"))
    styles = {"system": ("0.4", "--"), "facility": ("k", "-"), "payload1": ("tab:red", "-"), "payload2": ("tab:blue", "-")}
    extent = R_E
    for key in str(s["release_rows"]).split(","):
        el = {k: s[f"release_{key}_{k}"] for k in ("a_m", "e", "i_rad", "raan_rad", "argp_rad", "nu_rad")}
        points = _conic_points(el, mu)
        xy = points @ plane[:, :2] / 1e3
        color, ls = styles.get(key, ("0.5", "-"))
        label = "pre-release orbit (system CoM)" if key == "system" else f"{key} (a = {el['a_m'] / 1e3:.0f} km, e = {el['e']:.4f})"
        ax.plot(xy[:, 0], xy[:, 1], color=color, ls=ls, lw=1.0, label=label)
        extent = max(extent, np.abs(xy).max())
    if "body_position" in results:
        t_pose = results["t_pose"].values
        after = t_pose >= s["release_time_s"]
        for key in ("payload1", "payload2"):
            if key in results.ds["body"].values and after.sum() > 1:
                track = results["body_position"].sel(body=key).values[after] @ plane[:, :2] / 1e3
                ax.plot(track[:, 0], track[:, 1], ".", ms=2, color=styles[key][0], alpha=0.6)
    r_rel = _conic_points({k: s[f"release_system_{k}"] for k in ("a_m", "e", "i_rad", "raan_rad", "argp_rad", "nu_rad")},
                          mu, at_nu=True) @ plane[:, :2] / 1e3
    ax.plot(r_rel[:, 0], r_rel[:, 1], "k*", ms=10, label="release point")
    lim = 1.08 * extent
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (perigee direction) [km]")
    ax.set_ylabel("y [km]")
    ax.set_title(f"{results.model}: orbits after release at t = {s['release_time_s']:.1f} s "
                 f"(Tn = {s['release_orbits']:.4f})", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _conic_points(el: dict, mu: float, n: int = 721, at_nu: bool = False) -> np.ndarray:
    """ECI points of the osculating conic (ellipse, or the hyperbola out to 4 a-lengths); at_nu: the body's point."""
    a, e = el["a_m"], el["e"]
    p = a * (1.0 - e * e)
    if at_nu:
        nu = np.array([el["nu_rad"]])
    elif e < 1.0:
        nu = np.linspace(-math.pi, math.pi, n)
    else:
        nu_max = math.acos(-1.0 / e) * 0.97
        nu = np.linspace(-nu_max, nu_max, n)
    r = p / (1.0 + e * np.cos(nu))
    rot = perifocal_to_eci(el["i_rad"], el["raan_rad"], el["argp_rad"])
    return np.stack([r * np.cos(nu), r * np.sin(nu), 0.0 * nu], axis=1) @ rot.T


__all__ = ["ReleaseAt", "ReleaseWhen", "ReleaseNotFound", "ReentryWarning", "simulate_with_release",
           "parse_release_when", "release_bodies", "summarise_release", "release_summary", "release_table",
           "plot_release_orbits", "hermite_crossing", "in_window"]
