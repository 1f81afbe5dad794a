"""The planner's search on the rigid model: which pass, how long (or when) to spin up.

One target, one continuous variable (the spin-up duration D at the given torque, then coasting): two
runs, one spinning up throughout and one not at all, give the released element at every pass of the
chosen θ for D = 0 and for "until the cut" (:mod:`.evaluate`). The first pass whose bracket changes
sign is narrowed to about one orbit of spin-up (the ψ phase at the pass then moves by less than a
turn, so the nearest crossing stays the same one and the element is continuous in D), and
:func:`scipy.optimize.brentq` finds the root there. If the sign change was a jump (the nearest crossing
switched), the next pass is tried, and the jump is the answer's closest point only when no pass has a
root. ``--spin-up-orbits``: the torque for a fixed duration (:func:`solve_torque`). Two targets:
:func:`scipy.optimize.least_squares` over (D, the spin-up's start) from the one-target root, residuals
in units of each target's tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, least_squares

from ..errors import MmetError
from .evaluate import Cut, Pass, RigidEvaluator, Schedule
from .targets import Target


MAX_FIT_EVALUATIONS = 40          # two-target fit: ~0.5 s per evaluation on rigid_mmet over 6 orbits


class PlanInfeasible(MmetError, ValueError):
    """The targets cannot be reached: the message names the limiting value and the closest one."""

    def __init__(self, message: str, closest: float | None = None, limit: float | None = None):
        super().__init__(message)
        self.closest, self.limit = closest, limit


@dataclass
class Found:
    """The search's answer: the spin-up, the pass and its (rigid, analytic) release."""

    schedule: Schedule
    where: Pass
    cut: Cut
    met: bool
    note: str = ""
    history: list = field(default_factory=list)      # (D s, on s, residuals) of every evaluation
    baseline: Cut | None = None                       # the same pass' release without any spin-up


def _value(cut: Cut | None, target: Target) -> float:
    return math.nan if cut is None else cut.elements[target.body][target.element]


def _miss(cut: Cut | None, target: Target) -> float:
    """achieved − target (argp wrapped to (−180, 180] deg); NaN without a release."""
    return math.nan if cut is None else target.residual(cut.elements[target.body])


def passes(params, payload: int, psi: float, theta_centre: float, max_orbits: float) -> list[Pass]:
    """Every pass of θ = theta_centre that begins before the spin-up limit ends (one orbit more to cut)."""
    T = params.orbit.period_s
    out, k = [], 0
    while True:
        where = Pass(payload, psi, theta_centre, k)
        if where.time_s(params) > (max_orbits + 1.0) * T:
            return out
        if where.time_s(params) >= 0.25 * T:        # a pass already under way at t = 0 is left out
            out.append(where)
        k += 1


def solve_duration(ev: RigidEvaluator, target: Target, torque_Nm: float, candidates: list[Pass],
                   max_orbits: float) -> Found:
    """The spin-up duration D ∈ [0, max_orbits·T] at ``torque_Nm`` that meets one target (brentq)."""
    params = ev.params
    D_max = max_orbits * params.orbit.period_s
    end = candidates[-1].end_orbits(params)
    through = ev.run(Schedule(torque_Nm, math.inf), end)
    still = ev.run(Schedule(torque_Nm, 0.0), end)
    history = []
    cache: dict[float, Cut | None] = {}

    def release(D: float, where: Pass) -> Cut | None:
        key = round(D, 6)
        if key not in cache:
            cache[key] = ev.release(Schedule(torque_Nm, D), where)
            history.append((D, 0.0, [_miss(cache[key], target)]))
        return cache[key]

    best: tuple = (math.inf, None, None, 0.0)          # (|residual|, cut, pass, D)
    jump: Found | None = None
    for where in candidates:
        cut_hi = ev.cut(through, where)
        cut_lo = ev.cut(still, where)
        if cut_hi is None or cut_lo is None:
            continue
        D_hi = cut_hi.time_s
        if D_hi > D_max:                       # the spin-up must stop at D_max: one run coasting from there
            D_hi, cut_hi = D_max, release(D_max, where)
        f_hi, f_lo = _miss(cut_hi, target), _miss(cut_lo, target)
        for f, cut, D in ((f_hi, cut_hi, D_hi), (f_lo, cut_lo, 0.0)):
            if abs(f) < best[0]:
                best = (abs(f), cut, where, D)
        if not (np.sign(f_hi) != np.sign(f_lo)):
            continue
        # Narrow to about one orbit of spin-up below D_hi (continuous there), falling back to [0, D_hi].
        D_lo, f_lo_used = 0.0, f_lo
        step = params.orbit.period_s
        D_try = D_hi - step
        while D_try > 0.0:
            f_try = _miss(release(D_try, where), target)
            if np.sign(f_try) != np.sign(f_hi):
                D_lo, f_lo_used = D_try, f_try
                break
            D_hi, f_hi = D_try, f_try
            D_try -= step
        cache.setdefault(round(D_lo, 6), cut_lo if D_lo == 0.0 else None)
        root = brentq(lambda D: _miss(release(D, where), target), D_lo, D_hi,
                      xtol=0.5, rtol=1e-12, maxiter=60)
        cut = release(root, where)
        if cut is not None and target.met(cut.elements[target.body]):
            return Found(Schedule(torque_Nm, root), where, cut, True, "", history, cut_lo)
        if jump is None:        # a sign change across a jump of the element: try the next pass first
            jump = Found(Schedule(torque_Nm, root), where, cut, False,
                         "the element jumps across the target (the release crossing changes): closest point",
                         history, cut_lo)
    if jump is not None:
        return jump
    closest = best[1]
    value = _value(closest, target)
    raise PlanInfeasible(
        f"{target.key} = {target.value:g} is out of reach with {torque_Nm:g} N m within --max-orbits "
        f"{max_orbits:g}: the closest is {value:.6g} (D = {best[3]:.6g} s, pass {best[2].index})",
        closest=value)


def solve_torque(ev: RigidEvaluator, target: Target, duration_s: float, candidates: list[Pass],
                 torque_ref_Nm: float, omega_max_rad_s: float) -> Found:
    """The constant torque over a spin-up of ``duration_s`` that meets one target (brentq), released at
    the first pass after the spin-up. The bracket grows from ``torque_ref_Nm`` by doubling, in the
    direction the target needs, until the element changes sign, the spin at the cut would break the
    tether (``omega_max_rad_s``) or |T| passes 1e9 N m."""
    later = [w for w in candidates if w.time_s(ev.params) >= duration_s]
    if not later:
        raise PlanInfeasible(f"no pass of θ = {candidates[0].theta_centre:.3g} rad after a spin-up of {duration_s:g} s "
                             "within --max-orbits: raise --max-orbits")
    where, history, cuts = later[0], [], {}

    def release(torque: float) -> Cut | None:
        if torque not in cuts:
            cuts[torque] = ev.release(Schedule(torque, duration_s), where)
            history.append((duration_s, 0.0, [_miss(cuts[torque], target)], torque))
        return cuts[torque]

    f = lambda torque: _miss(release(torque), target)  # noqa: E731
    f_zero = f(0.0)
    direction = 1.0 if f_zero < 0 else -1.0
    low, high = 0.0, direction * abs(torque_ref_Nm)
    while np.sign(f(high)) == np.sign(f_zero):
        if release(high).spin_rad_s > omega_max_rad_s or abs(high) >= 1e9:
            best = min(cuts.values(), key=lambda c: abs(_miss(c, target)))
            why = ("the tether's strength" if release(high).spin_rad_s > omega_max_rad_s else "|T| = 1e9 N m")
            raise PlanInfeasible(f"{target.key} = {target.value:g} is out of reach in a {duration_s:g} s spin-up "
                                 f"before {why} (T = {high:.4g} N m): the closest is {_value(best, target):.6g}",
                                 closest=_value(best, target))
        low, high = high, 2.0 * high
    root = brentq(f, low, high, xtol=1e-9 * abs(high), rtol=1e-12, maxiter=60)
    cut = release(root)
    met = cut is not None and target.met(cut.elements[target.body])
    return Found(Schedule(root, duration_s), where, cut, met,
                 "" if met else "the element jumps here (the release crossing changes): closest point",
                 [(D, on, res) for D, on, res, _ in history], cuts.get(0.0))


def solve_two(ev: RigidEvaluator, targets: list[Target], start: Found, max_orbits: float) -> Found:
    """Least squares over (D, start time of the spin-up) for two targets, from a one-target answer."""
    params, where, torque = ev.params, start.where, start.schedule.torque_Nm
    T = params.orbit.period_s
    D_max = max_orbits * T
    history = list(start.history)
    cuts: dict[tuple, Cut | None] = {}

    def residuals(x):
        D, on = float(x[0]) * T, float(x[1]) * T
        key = (round(D, 6), round(on, 6))
        if key not in cuts:
            cuts[key] = ev.release(Schedule(torque, D, on), where)
        cut = cuts[key]
        res = [1e3 if cut is None else t.residual(cut.elements[t.body]) / t.tolerance for t in targets]
        history.append((D, on, res))
        return np.array(res)

    on_max = max(0.1, where.time_s(params) / T - start.schedule.duration_s / T - 0.5)
    x0 = np.array([start.schedule.duration_s / T, min(0.05, 0.5 * on_max)])   # off the bound on_s = 0
    fit = least_squares(residuals, x0, bounds=([0.0, 0.0], [D_max / T, on_max]), diff_step=1e-2,
                        x_scale=[0.1, 0.3], max_nfev=MAX_FIT_EVALUATIONS)
    D, on = fit.x[0] * T, fit.x[1] * T
    cut = cuts.get((round(D, 6), round(on, 6))) or ev.release(Schedule(torque, D, on), where)
    met = cut is not None and all(t.met(cut.elements[t.body]) for t in targets)
    note = "" if met else (f"closest point of the least-squares fit (cost {fit.cost:.3g} in tolerance units², "
                           f"{fit.nfev} evaluations: {fit.message})")
    return Found(Schedule(torque, D, on), where, cut, met, note, history, start.baseline)
