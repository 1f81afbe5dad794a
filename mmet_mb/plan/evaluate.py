"""The planner's fast model: one rigid run gives every release it could make, without cutting anything.

A release from a rigid model only needs the state at the cut: the centre of mass (r, v), the spin
angle ψ and rate ψ̇. The payload k sits at ±d along the tether, u = cos ψ₁ r̂ + sin ψ₁ t̂ (ψ₁ of payload 1
from the local outward radial r̂, t̂ = n̂ × r̂ along-track), and moves with the inertial spin rate
ψ̇ + θ̇ about the orbit normal n̂: r_k = r + s d u, v_k = v + s (ψ̇ + θ̇) d (n̂ × u), s = +1 / −1. The
cut instant is found exactly as the release run's search finds it (:class:`~mmet_mb.release.search.
CrossingSearch`: the ψ crossing of the θ pass nearest the window's centre) and the state there by a
local cubic spline through the samples (error ≪ 1 m, ≪ 1 mm/s at 400 samples per orbit). Because the
spin-up is monotone in time, a single run spinning up throughout tells the released orbit at every
pass; runs that stop the motor at D (then coast) give the in-between values. Every result is
checked at the end by a real :func:`~mmet_mb.release.simulate_with_release` run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..builders.rigid import payload_arm_m
from ..models import build
from ..orbit import local_orbit_frame, mean_from_true, perifocal_to_eci
from ..parameters import Parameters
from ..release import ReleaseWhen
from ..release.search import CrossingSearch
from ..simulation import simulate
from .targets import achieved_elements

WINDOW_HALF_WIDTH_RAD = 3.0      # each θ pass spans all but ±0.14 rad about the opposite point


@dataclass(frozen=True)
class Schedule:
    """Constant motor torque on [on_s, on_s + duration_s), none outside (duration inf: until the cut)."""

    torque_Nm: float
    duration_s: float
    on_s: float = 0.0

    def torque(self, t: float, omega_rel: float) -> float:
        return self.torque_Nm if self.on_s <= t < self.on_s + self.duration_s else 0.0

    def build_options(self) -> dict:
        return {"torque_function": self.torque}


@dataclass(frozen=True)
class Pass:
    """The release: payload ``payload`` at spin angle ``psi`` (0: outward), θ pass number ``index`` about
    ``theta_centre`` (0: the first time the centre of mass reaches it)."""

    payload: int
    psi: float
    theta_centre: float
    index: int

    def time_s(self, params: Parameters) -> float:
        """When the centre of mass' Kepler orbit (of the parameters) passes θ = theta_centre this time, s."""
        o = params.orbit
        dm = (mean_from_true(self.theta_centre, o.eccentricity) - mean_from_true(o.true_anomaly_rad, o.eccentricity))
        return (dm % (2.0 * math.pi)) / o.mean_motion + self.index * o.period_s

    def condition(self, params: Parameters) -> ReleaseWhen:
        c, w = self.theta_centre, WINDOW_HALF_WIDTH_RAD
        not_before = max(0.0, self.time_s(params) - 0.5 * params.orbit.period_s)
        return ReleaseWhen(psi=self.psi, theta_window=(c - w, c + w), payload=self.payload,
                           not_before_s=not_before, pick="nearest")

    def end_orbits(self, params: Parameters) -> float:
        """Tn by which the pass is over (the window is left before θ = centre + π)."""
        return (self.time_s(params) + 0.5 * params.orbit.period_s) / params.orbit.period_s + 0.02


@dataclass(frozen=True)
class Cut:
    """A release found in a rigid run: time, θ, ψ̇ and both payloads' states and orbit elements."""

    time_s: float
    theta_rad: float
    psi_dot_rad_s: float
    spin_rad_s: float        # inertial spin rate ψ̇ + θ̇
    states: dict            # payload name -> (r m, v m/s)
    elements: dict          # payload name -> achieved_elements(...)


class RigidEvaluator:
    """Runs the search model (a one-body rigid model) and reads the releases out of it; counts its runs."""

    def __init__(self, model: str, params: Parameters):
        self.model, self.params = model, params
        self.arm_m = payload_arm_m(params)
        o = params.orbit
        self.normal = perifocal_to_eci(o.inclination_rad, o.raan_rad, o.arg_perigee_rad)[:, 2]
        self.simulations = 0
        self.simulated_s = 0.0

    def run(self, schedule: Schedule, orbits: float, stop_after: Pass | None = None) -> dict:
        """The sampled series of one run (stopped once ``stop_after``'s pass is over, if given)."""
        scene = build(self.model, self.params, **schedule.build_options())
        watcher = None
        if stop_after is not None:
            watcher = CrossingSearch(stop_after.condition(self.params), self.normal, None, None)
        results = simulate(scene, orbits, progress=False, on_chunk=watcher)
        self.simulations += 1
        self.simulated_s += float(results.t[-1])
        return {k: np.asarray(results[k].values) for k in ("psi_inertial", "theta", "r_com", "v_com", "psi_dot")} | {
            "t": np.asarray(results.t)}

    def cut(self, series: dict, where: Pass) -> Cut | None:
        """The release of pass ``where`` in a run's series (None if the run has no such crossing)."""
        search = CrossingSearch(where.condition(self.params), self.normal, None, None)
        search(series)
        search.finish()
        if search.event is None:
            return None
        t_cut = search.event.t
        t = series["t"]
        j = int(np.clip(np.searchsorted(t, t_cut), 4, len(t) - 4))
        near = slice(j - 4, j + 4)
        r = CubicSpline(t[near], series["r_com"][near])(t_cut)
        v = CubicSpline(t[near], series["v_com"][near])(t_cut)
        psi_dot = float(CubicSpline(t[near], series["psi_dot"][near])(t_cut))
        radial, along, normal = local_orbit_frame(r, v)
        theta_dot = float(np.linalg.norm(np.cross(r, v)) / (r @ r))
        psi1 = search.event.level                   # ψ of payload 1 at the cut
        u = math.cos(psi1) * radial + math.sin(psi1) * along
        spin = (psi_dot + theta_dot) * self.arm_m * np.cross(normal, u)
        states = {"payload1": (r + self.arm_m * u, v + spin), "payload2": (r - self.arm_m * u, v - spin)}
        mu = self.params.orbit.mu
        return Cut(t_cut, math.remainder(search.event.theta, 2 * math.pi), psi_dot, psi_dot + theta_dot, states,
                   {name: achieved_elements(rk, vk, mu) for name, (rk, vk) in states.items()})

    def release(self, schedule: Schedule, where: Pass) -> Cut | None:
        """One run with this spin-up, stopped after the pass, and its release."""
        return self.cut(self.run(schedule, where.end_orbits(self.params), stop_after=where), where)
