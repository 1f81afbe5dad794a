"""The commanded unstretched sub-span length L_cmd(t): the controllers' input to the elastic tether.

The commanded unstretched length of *each* sub-span is a linear function of time between set-points::

    L_cmd(t) = L_m + rate_m_s · (t − t_s)

and every segment's unstretched length follows it uniformly: ℓ_i(t) = f_i · L_cmd(t), with f_i the
segment's fraction of the sub-span (Σ f_i = 1). Inside Exudyn this is exact at every Runge–Kutta
stage: the axial springs' symbolic user functions read three named symbolic variables (``L_ref``,
``L_rate``, ``t_ref``) and the stage time, so a rate-limited reel (a ramp) is integrated without
error, and the dampers' velocity offset is f_i·rate (the damper does not fight the reel). While the
command stays at the nominal length with zero rate (every uncontrolled run) that law is the plain
native spring; the springs take their user functions at the first set-point that moves the command
(:meth:`LengthCommand.when_moved`), with the same numbers either way.

* ``build(model, params, length_command=fn)``: ``fn(t) -> L`` (m) or ``fn(t) -> (L, rate)``. It is
  evaluated at every step's start; without a returned rate the command is interpolated linearly to
  the step's end (the secant), so a ramp is exact and a jump becomes a one-step ramp.
* From a controller: ``scene.set_length_command(L_m, rate_m_s=0.0, t_s=None)`` inside a pre-step
  hook, for a zero-order hold ``rate_m_s = 0``, for a reel moving at a limited speed the speed.
  ``t_s`` defaults to ``scene.length_command.state_time``: the time of the state the current hook
  sees (the simulation advances this clock at every step's start, before any hook runs).
* ``scene.length_command.value`` / ``.rate`` give the present command; ``.L0_m`` the nominal length.
"""

from __future__ import annotations

import bisect
import itertools
import math

import numpy as np
import exudyn as exu

from ...errors import ParameterError

esym = exu.symbolic


class LengthCommand:
    """The commanded unstretched sub-span length, shared by every axial spring (see the module docstring)."""

    def __init__(self, L0_m: float, function=None):
        self.L0_m = float(L0_m)
        self.function = function
        self._L = esym.Real("L_ref", self.L0_m)
        self._rate = esym.Real("L_rate", 0.0)
        self._t = esym.Real("t_ref", 0.0)
        self.state_time = 0.0
        self.history: list[tuple[float, float, float]] = []   # (t_ref, L_ref, rate) set-points
        self._on_move: list = []                  # called once, when the command first leaves L0_m
        if function is not None:
            L, rate = self._evaluate(0.0)
            self.set(L, rate, 0.0)
        else:
            self.set(self.L0_m, 0.0, 0.0)

    # -- symbolic pieces the user functions use ------------------------------------------------
    def symbolic_length(self, t):
        """L_cmd at the (symbolic) stage time t."""
        return self._L + self._rate * (t - self._t)

    @property
    def symbolic_rate(self):
        return self._rate

    # -- API ------------------------------------------------------------------------------------------
    def set(self, L_m: float, rate_m_s: float = 0.0, t_s: float | None = None) -> None:
        """L_cmd(t) = L_m + rate_m_s·(t − t_s) from now on (t_s: default the present state time)."""
        L_m, rate_m_s = float(L_m), float(rate_m_s)
        # Finite and positive: chained comparisons (False for NaN) are cheaper than math.isfinite, and a
        # controller sets a set-point at nearly every step.
        if not (0.0 < L_m < math.inf and -math.inf < rate_m_s < math.inf):
            raise ParameterError(f"length command L = {L_m!r} m, rate = {rate_m_s!r} m/s is not a positive length")
        t_s = self.state_time if t_s is None else float(t_s)
        self._L.SetValue(L_m)
        self._rate.SetValue(rate_m_s)
        self._t.SetValue(t_s)
        history = self.history
        while history and history[-1][0] >= t_s:
            history.pop()
        history.append((t_s, L_m, rate_m_s))
        if self._on_move:             # once switched, nothing more per set-point
            self._check_moved()

    def at_nominal(self) -> bool:
        """The command is the nominal length at rest (L_cmd = L0_m, zero rate): every ℓ_i = f_i·L0_m."""
        return float(self._L.Evaluate()) == self.L0_m and float(self._rate.Evaluate()) == 0.0

    def when_moved(self, switch) -> None:
        """Call ``switch()`` once, as soon as the command leaves the nominal length (now, if it has)."""
        self._on_move.append(switch)
        self._check_moved()

    def _check_moved(self) -> None:
        if self._on_move and not self.at_nominal():
            switches, self._on_move = self._on_move, []
            for switch in switches:
                switch()

    @property
    def value(self) -> float:
        return self.at(self.state_time)

    @property
    def rate(self) -> float:
        return float(self._rate.Evaluate())

    def at(self, t: float) -> float:
        return float(self._L.Evaluate() + self._rate.Evaluate() * (t - self._t.Evaluate()))

    def initial_value(self) -> float:
        return self.history[0][1] if self.history else self.L0_m

    def _evaluate(self, t: float, h: float = 0.0) -> tuple[float, float]:
        """(L, rate) of the user's function at a step's start: its own rate if it returns one, else the
        secant to the step's end (linear interpolation between steps: exact for ramps, and a jump of a
        zero-order-hold function becomes a one-step ramp)."""
        out = self.function(t)
        if isinstance(out, (tuple, list)):
            return float(out[0]), float(out[1])
        if h <= 0.0:
            return float(out), 0.0
        return float(out), (float(self.function(t + h)) - float(out)) / h

    def advance(self, t_state_s: float, step_s: float) -> None:
        """The clock: the state is at t_state_s and a step of step_s follows (before any pre-step hook)."""
        self.state_time = t_state_s
        if self.function is not None:
            L, rate = self._evaluate(t_state_s, step_s)
            self.set(L, rate, t_state_s)

    def sampled(self, t: np.ndarray, side: str = "right"):
        """(L_cmd, rate) at the times t from the set-point history, (n,) each.

        ``side="right"``: the set-point in force from t on (what a sample at t sees); ``"left"``: the one
        in force just before t (the step that ends at t).
        """
        t = np.asarray(t, float)
        # One flat conversion of the set-points (a controller adds one per step): a third cheaper than
        # three list comprehensions, and np.array of the tuples is slower still.
        flat = np.fromiter(itertools.chain.from_iterable(self.history), float, count=3 * len(self.history))
        times, Ls, rates = flat.reshape(-1, 3).T
        tol = 1e-9 * (1.0 + np.abs(t))
        if side == "right":
            row = np.searchsorted(times, t + tol, side="right") - 1
        else:
            row = np.searchsorted(times, t - tol, side="right") - 1
        row = np.clip(row, 0, None)
        return Ls[row] + rates[row] * (t - times[row]), rates[row]

    def prune(self, before_t: float) -> None:
        """Forget set-points that no time ≥ before_t needs: all before the last one at or before before_t
        (the history's times increase strictly, see set)."""
        last = bisect.bisect_right(self.history, before_t + 1e-9 * (1 + abs(before_t)), key=lambda h: h[0]) - 1
        del self.history[:max(last, 0)]

    # -- checkpointing (a stateful part of the scene) -----------------------------------------------
    def get_state(self) -> dict:
        return dict(history=list(self.history), state_time=self.state_time,
                    values=(float(self._L.Evaluate()), float(self._rate.Evaluate()), float(self._t.Evaluate())))

    def set_state(self, state: dict) -> None:
        self.history = list(state["history"])
        self.state_time = state["state_time"]
        L, rate, t = state["values"]
        self._L.SetValue(L)
        self._rate.SetValue(rate)
        self._t.SetValue(t)
        self._check_moved()
