"""Phase A's event search: the first sample interval in which ψ crosses its target with θ in the window.

The event time is estimated by cubic Hermite interpolation of ψ with ψ and ψ̇ at both samples (and θ
likewise from θ̇ = (r × v)·n/r²), see :func:`hermite_crossing`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..orbit import spin_angle
from .condition import TWO_PI, ReleaseWhen, in_window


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


class CrossingSearch:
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
        psi = spin_angle(np.asarray(chunk["psi_inertial"]), np.asarray(chunk["theta"]))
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
