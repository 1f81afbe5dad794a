"""Tether breaks (``tether.break_at_strength = true``): an overstressed sub-span breaks and the run goes on.

A break is a release of one sub-span, triggered by its stress. At the first sample at which a sub-span's
stress exceeds the tensile strength (the stop check of :mod:`mmet_mb.builders.tether.observables`), that
sub-span is cut at its most stressed segment: its payload (with any mass points outboard of the cut) flies
free, the other sub-span stays on the motor, and the run goes on to the requested end. Phases, as in a
release (:mod:`.phases`):

A. the run; it stops as "overstressed" at the first sample t* above the strength;
B. a fresh scene simulated again to exactly t* (the same grid, so the same trajectory up to the round-off of
   the last chunk's shorter span: 6e-8 of the stress at the break of tests/test_overstress.py, whose rotor
   whirls), checkpointed there; the break records this run's sample;
C. the scene after the break, ``build(..., cuts={sub-span: segment})`` (the same bodies without the broken
   segment and what tied the freed bodies to the rotor's side), resumed from that checkpoint to the end.

If the other sub-span exceeds the strength later it breaks the same way (A and B from the last break's
checkpoint). The step is phase A's throughout (a cut scene's default step could differ). A break at t = 0
(the initial state is above the strength) starts the cut scene from the initial state.

The Results run from t = 0 to the end on one grid. The sample at t* is the last one of the intact
sub-span (its stress above the strength); after it the broken sub-span's observables (``L1``, ``axial_P1``,
…) and tether points are NaN, its strain energy has left the model (``E_elastic`` steps down, as at a
release), and ``eps_payloadN``/``h_payloadN`` of the freed payload are constant. Attributes: ``break_count``
and per break n = 1, 2 ``break_n_time_s``, ``_orbits``, ``_subspan``, ``_segment`` (1 = at the rim),
``_stress_Pa``, ``_strength_Pa``, ``_freed`` (the freed bodies) and the freed payload's osculating orbit at
the cut ``break_n_payload_a_m``, ``_e``, ``_r_per_m``, … (the keys of :func:`.summary.release_summary`'s
rows). The first break is also written as a release of that payload (``release_time_s``,
``release_kind = "break"``, ``release_rows = "system,payloadN"``, ``release_payloadN_*``), which is how the
viewer shows the new orbit; :func:`.summary.release_table` prints it.
"""

from __future__ import annotations

import os
import re
import tempfile
import warnings

import numpy as np

from .. import orbit as kepler
from ..errors import MmetError, ParameterError
from ..parameters import Parameters, validate
from ..results import Results
from ..simulation import Checkpoint, current_states, simulate
from .summary import ReentryWarning, prepare, summarise_release

# Attributes of the run's stop that a break replaces with its own (the resumed run restores them).
_STOP_KEYS = ("overstress_time_s", "overstress_subspan", "overstress_segment", "overstress_stress_Pa",
              "overstress_strength_Pa")


def simulate_with_breaks(model: str, params: Parameters | None = None, orbits: float = 4.01, *,
                         build_options: dict | None = None, max_step_s: float | None = None,
                         progress: bool | None = None, warn: bool = True) -> Results:
    """Simulate ``model`` for ``orbits`` (Tn); an overstressed sub-span breaks and the run goes on (module doc).

    Needs ``params.tether.break_at_strength = true``. ``warn``: a :class:`ReentryWarning` when a freed body's
    perigee is below the Earth's radius plus 100 km.
    """
    params = validate(params if params is not None else Parameters())
    if not params.tether.break_at_strength:
        raise ParameterError("simulate_with_breaks needs tether.break_at_strength = true "
                             "(otherwise a run stops as overstressed)")
    from ..models import build
    options = dict(build_options or {})

    def scene_for(cuts: dict):
        scene = prepare(build(model, params, cuts=dict(cuts), **options))
        # A freed payload may re-enter: an outcome (the ReentryWarning at the break), not a failure, as in a
        # release's free flight; non-finite states still stop the run.
        scene.stop_below_surface = not cuts
        return scene

    T = params.orbit.period_s
    cuts: dict[int, int] = {}
    breaks: list[dict] = []
    resume = None
    with tempfile.TemporaryDirectory(prefix="mmet_mb_break_") as folder:
        results = simulate(scene_for(cuts), orbits, max_step_s=max_step_s, progress=progress)
        step_s = float(results.ds.attrs["step_s"])
        while results.ds.attrs.get("status") == "overstressed":
            stop = results.ds.attrs
            t_break, subspan = float(stop["overstress_time_s"]), int(stop["overstress_subspan"])
            if subspan in cuts:       # the monitor watches unbroken sub-spans only: this would be a bug
                raise MmetError(f"sub-span {subspan} is already broken")
            approach = scene_for(cuts)
            if t_break > 0.0:
                path = os.path.join(folder, f"break{len(breaks) + 1}.checkpoint")
                with warnings.catch_warnings():      # phase A has warned about this stretch of the run
                    warnings.simplefilter("ignore", RuntimeWarning)
                    pre = simulate(approach, t_break / T, max_step_s=step_s, progress=progress, resume=resume,
                                   checkpoint=Checkpoint(path, every_orbits=orbits, at_end=True))   # only at t*
                if float(pre.t[-1]) != t_break or not os.path.exists(path):
                    raise MmetError(f"the run to the break at t = {t_break:.6g} s did not end there "
                                    f"({pre.ds.attrs.get('status_reason', '')})")
                resume = path
                if pre.ds.attrs.get("status") == "overstressed":
                    stop = pre.ds.attrs      # the recorded sample's own stress (the last chunk's step rounds apart)
            breaks.append(_describe(approach, current_states(approach, t_break), stop, len(breaks) + 1, warn))
            cuts[subspan] = int(stop["overstress_segment"])
            results = simulate(scene_for(cuts), orbits, max_step_s=step_s, progress=progress, resume=resume)
    return _annotate(results, breaks)


def _describe(scene, states, stop, n: int, warn: bool) -> dict:
    """The ``break_n_*`` attributes (and, for the first, the ``release_*`` ones) of a break at ``states``."""
    subspan, segment = int(stop["overstress_subspan"]), int(stop["overstress_segment"])
    payload = f"payload{subspan}"
    freed = _freed_bodies(scene, subspan, segment)
    summary = summarise_release(scene, states, warn=False)
    t = float(states.t[0])
    out = {f"break_{n}_time_s": t, f"break_{n}_orbits": t / scene.params.orbit.period_s,
           f"break_{n}_subspan": subspan, f"break_{n}_segment": segment,
           f"break_{n}_stress_Pa": float(stop["overstress_stress_Pa"]),
           f"break_{n}_strength_Pa": float(stop["overstress_strength_Pa"]), f"break_{n}_freed": ",".join(freed)}
    prefix = f"release_{payload}_"
    out.update({f"break_{n}_payload_{k[len(prefix):]}": v for k, v in summary.items() if k.startswith(prefix)})
    mu, floor = scene.params.orbit.mu, scene.params.orbit.reentry_floor_m
    perigees = {name: float(kepler.elements_from_state(states.body_position(name)[0], states.body_velocity(name)[0],
                                                       mu).perigee_radius_m) for name in freed}
    low = [name for name, r in perigees.items() if r < floor]
    if low and warn:
        warnings.warn(f"bodies freed by the break of sub-span {subspan} have perigees below "
                      f"{floor / 1e3:.1f} km: {', '.join(low)}", ReentryWarning, stacklevel=3)
    if n == 1:      # the first break as a release of its payload: the viewer and release_table read these
        keep = ("release_time_s", "release_orbits", "release_theta_rad", "release_mu", "release_psi_rad",
                "release_psi_dot_rad_s", "release_spin_rate_inertial_rad_s")
        out.update({k: v for k, v in summary.items()
                    if k in keep or k.startswith(prefix) or k.startswith("release_system_")})
        lowest = min(perigees, key=perigees.get)
        out.update(release_kind="break", release_rows=f"system,{payload}",
                   release_condition=f"sub-span {subspan} broke: stress {out[f'break_{n}_stress_Pa']:.4g} Pa > "
                                     f"tensile strength {out[f'break_{n}_strength_Pa']:.4g} Pa",
                   release_perigee_floor_m=floor, release_lowest_perigee_m=perigees[lowest],
                   release_lowest_perigee_body=lowest, release_reentry_bodies=",".join(low))
    return out


def _freed_bodies(scene, subspan: int, segment: int) -> list[str]:
    """The sub-span's chain from the broken segment outward (mass points m1 … mN on sub-span 1, m(N+1) … m2N on
    sub-span 2, then the payload: the names of mmet_mb.builders.tether.layout)."""
    n_points = sum(1 for b in scene.bodies if re.fullmatch(r"m\d+", b.name)) // 2
    chain = [f"m{(subspan - 1) * n_points + i + 1}" for i in range(n_points)] + [f"payload{subspan}"]
    return chain[segment - 1:]


def _annotate(results: Results, breaks: list[dict]) -> Results:
    """The breaks into the attributes; the broken sub-spans' tether points NaN after their break."""
    ds = results.ds
    for key in _STOP_KEYS if ds.attrs.get("status") != "overstressed" else ():
        ds.attrs.pop(key, None)
    ds.attrs["break_count"] = len(breaks)
    for n, attrs in enumerate(breaks, start=1):
        ds.attrs.update(attrs)
        if "tether_position" in ds:
            after = ds["t_pose"].values > attrs[f"break_{n}_time_s"]       # at the break itself it still holds
            points = ds["tether_subspan"].values == attrs[f"break_{n}_subspan"]
            position = ds["tether_position"].transpose("t_pose", "tether_point", "xyz")
            values = position.values.copy()
            values[np.ix_(after, points)] = np.nan
            ds["tether_position"] = (position.dims, values, dict(position.attrs))
    return results
