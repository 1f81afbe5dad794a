"""``plan(...)``: targets in, the spin-up and release that deliver them out, checked by a real release run.

Steps: check the input and the strength limit (before any simulation), search on the rigid model
(:mod:`.search`), run the found plan through :func:`~mmet_mb.release.simulate_with_release` on the same
model (the answer's achieved values are this run's, not the search's; one secant correction of D if it
misses by more than the tolerance), optionally re-run the plan on a ``verify`` model and report its
miss. The run's results carry the plan in ``plan_*`` attributes (:mod:`.record`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from ..errors import ParameterError
from ..models import MODELS
from ..parameters import Parameters, validate
from ..release import simulate_with_release
from ..results import Results
from .evaluate import Pass, RigidEvaluator, Schedule
from .limits import element_at_spin, max_spin_rate
from .record import achieved_from_release, plan_attrs
from .search import PlanInfeasible, passes, solve_duration, solve_torque, solve_two
from .targets import Target, check_targets, parse_target

SEARCH_MODELS = ("rigid_mmet", "cylindrical_mmet", "dumbbell_mmet")   # one rigid body with a motor
RAISING = ("apogee_km", "perigee_km", "period_s", "c3_km2_s2")        # grow with the release spin


@dataclass
class Plan:
    """A plan and the runs that check it (``results``: the release run on the search model)."""

    targets: list[Target]
    schedule: Schedule
    where: Pass
    achieved: dict                     # target key -> value of the release run
    met: bool
    note: str
    results: Results
    simulations: int
    cpu_s: float
    verify_model: str | None = None
    verify_achieved: dict = field(default_factory=dict)
    verify_results: Results | None = None
    baseline: object = None            # the search's release at the same pass without spin-up (a Cut)

    @property
    def residuals(self) -> dict:
        return {t.key: t.residual({t.element: self.achieved[t.key]}) for t in self.targets}


def plan(targets, *, model: str = "rigid_mmet", params: Parameters | None = None, torque_Nm: float | None = None,
         max_orbits: float = 10.0, spin_up_orbits: float | None = None, verify: str | None = None,
         after_orbits: float = 1.0) -> Plan:
    """Find the spin-up and release that put the payload(s) on the target orbit (see the module doc).

    ``targets``: ``Target`` objects or strings ``"payload1.apogee_km=12000"``. ``torque_Nm``: the motor
    torque during the spin-up (default: ``motor.torque_Nm`` of the parameters); ``max_orbits`` bounds
    the spin-up (orbits). ``spin_up_orbits``: spin up for exactly this long and solve for the torque
    instead (one target; ``torque_Nm`` then only seeds the bracket). ``verify``: another model to re-run
    the plan on (e.g. ``discrete_flexible``).
    """
    started = time.process_time()
    params = validate(params if params is not None else Parameters())
    targets = [parse_target(t) if isinstance(t, str) else t for t in targets]
    check_targets(targets)
    if model not in SEARCH_MODELS:
        raise ParameterError(f"plan --model {model!r}: the search needs a one-body rigid model with a motor, "
                             f"one of {', '.join(SEARCH_MODELS)} (check others with --verify)")
    if verify is not None and verify not in MODELS:
        raise ParameterError(f"--verify {verify!r}: choose one of {', '.join(MODELS)}")
    torque = params.motor.torque_Nm if torque_Nm is None else float(torque_Nm)
    if not (math.isfinite(torque) and 0.0 < abs(torque) <= 1e9):
        raise ParameterError(f"--torque-Nm {torque_Nm!r} must be non-zero with |T| ≤ 1e9 N m")
    if not (isinstance(max_orbits, (int, float)) and 0.0 < max_orbits <= 1000.0):
        raise ParameterError(f"--max-orbits {max_orbits!r} must be in (0, 1000]")
    if spin_up_orbits is not None:
        if not (isinstance(spin_up_orbits, (int, float)) and 0.0 < spin_up_orbits <= max_orbits):
            raise ParameterError(f"--spin-up-orbits {spin_up_orbits!r} must be in (0, --max-orbits = {max_orbits:g}]")
        if len(targets) != 1:
            raise ParameterError("--spin-up-orbits solves for the torque: give exactly one --target")
    first = targets[0]
    payload = 1 if first.body == "payload1" else 2
    # The payload goes out at the top moving forward (prograde spin): ψ = 0; at perigee for
    # everything but the perigee, which is raised at apogee.
    theta_centre = math.pi if first.element == "perigee_km" else 0.0
    psi = 0.0 if params.initial.spin_rate_ratio > -1.0 else math.pi
    _check_strength(params, first, psi, theta_centre)

    ev = RigidEvaluator(model, params)
    candidates = passes(params, payload, psi, theta_centre, max_orbits)
    if not candidates:
        raise ParameterError(f"--max-orbits {max_orbits:g} leaves no pass of θ = {theta_centre:.3g} rad to release at")
    if spin_up_orbits is not None:
        found = solve_torque(ev, first, spin_up_orbits * params.orbit.period_s, candidates, torque,
                             max_spin_rate(params))
    else:
        found = _solve_duration_either_way(ev, first, torque, candidates, max_orbits)
    if len(targets) == 2:
        found = solve_two(ev, targets, found, max_orbits)
    results, achieved = _release_run(model, params, found.schedule, found.where, after_orbits)
    ev.simulations += 1
    if len(targets) == 1 and not first.met({first.element: achieved[first.key]}) and found.met:
        found.schedule, results, achieved = _secant(model, params, found, first, results, achieved, after_orbits)
        ev.simulations += 1
    met = all(t.met({t.element: achieved[t.key]}) for t in targets)
    result = Plan(targets, found.schedule, found.where, achieved, met, found.note, results, ev.simulations, 0.0,
                  baseline=found.baseline)
    result.cpu_s = time.process_time() - started          # the planning cost, without the verify run
    if verify is not None:
        result.verify_model = verify
        result.verify_results, result.verify_achieved = _release_run(verify, params, found.schedule, found.where,
                                                                     after_orbits)
    results.ds.attrs.update(plan_attrs(result))
    if result.verify_results is not None:
        result.verify_results.ds.attrs.update(plan_attrs(result))
    return result


def _solve_duration_either_way(ev, target: Target, torque: float, candidates, max_orbits: float):
    """Spin up at ``torque``; if even no spin-up overshoots the target, spin down (−torque) instead."""
    try:
        return solve_duration(ev, target, torque, candidates, max_orbits)
    except PlanInfeasible as err:
        if not (target.element in RAISING and err.closest is not None and err.closest > target.value):
            raise
        return solve_duration(ev, target, -torque, candidates, max_orbits)


def _check_strength(params: Parameters, target: Target, psi: float, theta: float) -> None:
    """Refuse, before any simulation, a target beyond what the spin at the tether's strength gives."""
    if target.element not in RAISING:
        return
    omega = max_spin_rate(params)
    limit = element_at_spin(params, target.body, psi, theta, omega)[target.element]
    if target.value > limit:
        raise PlanInfeasible(
            f"{target.key} = {target.value:g} is beyond the tether's strength: the tether root reaches "
            f"{params.tether.tensile_strength_Pa:.4g} Pa at spin {omega:.5g} rad/s, where a release gives at most "
            f"{target.element} = {limit:.6g}", closest=limit, limit=limit)


def _release_run(model: str, params: Parameters, schedule: Schedule, where: Pass, after_orbits: float):
    results = simulate_with_release(model, params, where.end_orbits(params), where.condition(params), after_orbits,
                                    build_options=schedule.build_options(), progress=False)
    return results, achieved_from_release(results.ds.attrs)


def _secant(model, params, found, target: Target, results, achieved: dict, after_orbits: float):
    """One secant step of D on the release run's miss, with the search's slope near the root."""
    D = found.schedule.duration_s
    near = sorted(found.history, key=lambda h: abs(h[0] - D))[:2]
    slope = (near[0][2][0] - near[1][2][0]) / (near[0][0] - near[1][0]) if len(near) == 2 and near[0][0] != near[1][0] else 0.0
    if slope == 0.0 or not math.isfinite(slope):
        return found.schedule, results, achieved
    miss = achieved[target.key] - target.value
    schedule = Schedule(found.schedule.torque_Nm, max(0.0, D - miss / slope), found.schedule.on_s)
    results, achieved = _release_run(model, params, schedule, found.where, after_orbits)
    return schedule, results, achieved
