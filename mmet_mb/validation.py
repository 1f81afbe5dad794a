"""Validation of a parameter set: every field against its declared range, then the physical consistency.

The rules are listed in docs/model.md §2.6. Generic over the parameter dataclasses: a field's allowed
range and choices live in its metadata (``mmet_mb.parameters._p``), so a new parameter is checked here
without any change. Every failure is one :class:`ParameterError` line naming the parameter and the
allowed range or the reason. This module reads a :class:`mmet_mb.parameters.Parameters` through its
attributes only (it is imported by ``mmet_mb.parameters``, not the other way round).
"""

from __future__ import annotations

import dataclasses
import math

from .errors import ParameterError

# The heaviest body: 1e300 kg overflowed μ·m, m·r² and m·v²; 1e20 kg still ran on the rigid models (the
# elastic ones refuse such a payload as too heavy for their tether). Not tied to the Earth's mass: the
# tests put the models in free space with a 1e-6 kg Earth (docs/model.md §2.6).
MAX_BODY_MASS_KG = 1e20
# The lightest payload or motor: at 1e-6 kg a payload on the default tether has an axial mode of 1.2e4 rad/s
# (explicit step 2e-4 s); at 1e-30 kg it was 1e16 rad/s (docs/model.md §2.6).
MIN_BODY_MASS_KG = 1e-6
# The smallest sizes: a millimetre for the bodies, a metre of tether, a micrometre of tube radius. Far below
# them products such as m·r² underflow (a 1e-300 m payload arm has no spin inertia) (docs/model.md §2.6).
SMALLEST_SIZES_M = {"motor.radius_m": 1e-3, "motor.length_m": 1e-3, "payload.radius_m": 1e-3,
                    "payload.length_m": 1e-3, "tether.length_m": 1.0, "tether.outer_radius_m": 1e-6}
# Newtonian gravity, no relativity: the perigee speed below 1 % of the speed of light (the default is 8.3 km/s;
# μ = 2e301 m^3/s^2 overflowed v² in the builders).
MAX_SPEED_M_S = 0.01 * 299792458.0
# A tether along the orbit normal has no spin plane: |cos α0| at least this (π/2 − 2e-16 gave NaN angles).
MIN_COS_ALPHA = 1e-6
# The shortest step a run may take: 8e6 steps per default orbit, hours per orbit (the default models take
# 0.9-10 s); shorter is refused, naming what sets it (docs/model.md §2.6). A rule in seconds, not per orbit,
# since a free-space test has an orbital period of 1e19 s.
MIN_STEP_S = 1e-3


def range_text(meta) -> str:
    """The allowed range of a field as an interval, e.g. ``(0, inf)`` or ``[0, 1)``."""
    lo, hi = meta["low"], meta["high"]
    left = "(" if meta["low_open"] or lo is None else "["
    right = ")" if meta["high_open"] or hi is None else "]"
    lo_text = "-inf" if lo is None else f"{lo:g}"
    hi_text = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_text}, {hi_text}{right}"


def check_number(name: str, v, meta) -> None:
    """A one-line ParameterError if the number ``v`` is not finite or outside the field's range."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return
    lo, hi = meta.get("low"), meta.get("high")
    bad = not math.isfinite(v)
    bad |= lo is not None and (v < lo or (meta["low_open"] and v == lo))
    bad |= hi is not None and (v > hi or (meta["high_open"] and v == hi))
    if bad:
        unit = f" {meta['unit']}" if meta["unit"] not in ("", "1") else ""
        raise ParameterError(f"{name} = {v!r}{unit} is outside the allowed range {range_text(meta)}")


def check_fields(params) -> None:
    """Every field of every section against its choices or its declared range."""
    for section_field in dataclasses.fields(params):
        section_name = section_field.name
        section = getattr(params, section_name)
        for f in dataclasses.fields(section):
            value, meta, name = getattr(section, f.name), f.metadata, f"{section_name}.{f.name}"
            if meta.get("choices"):
                if value not in meta["choices"]:
                    raise ParameterError(f"{name} = {value!r} is not allowed; choose one of {', '.join(meta['choices'])}")
                continue
            for v in value if isinstance(value, list) else [value]:
                check_number(name, v, meta)


def validate(params):
    """Check every field's range and the physical consistency; raise ParameterError (one line)."""
    check_fields(params)
    check_consistency(params)
    return params


def check_consistency(p) -> None:
    """Rules between fields that hold for every model (docs/model.md §2.6)."""
    t, o = p.tether, p.orbit
    if t.inner_radius_m >= t.outer_radius_m:
        raise ParameterError(f"tether.inner_radius_m = {t.inner_radius_m!r} must be smaller than "
                             f"tether.outer_radius_m = {t.outer_radius_m!r}")
    positions = p.discretisation.positions
    if positions:
        if any(not 0.0 < x < 1.0 for x in positions) or sorted(positions) != positions or len(set(positions)) != len(positions):
            raise ParameterError("discretisation.positions must be strictly increasing fractions in the open range (0, 1)")
    _check_orbit(o)
    reach_m = p.motor.radius_m + t.length_m + p.payload.length_m
    floor_m = o.reentry_floor_m
    if o.perigee_radius_m - reach_m < floor_m:
        raise ParameterError(
            f"orbit.perigee_radius_m = {o.perigee_radius_m:g} m puts a body below the Earth's surface + "
            f"{(floor_m - o.earth_radius_m) / 1e3:g} km: "
            f"allowed range is > {floor_m + reach_m:g} m for this tether reach of {reach_m:g} m")
    if abs(math.cos(p.initial.alpha_rad)) < MIN_COS_ALPHA:
        raise ParameterError(f"initial.alpha_rad = {p.initial.alpha_rad!r} rad puts the tether within {MIN_COS_ALPHA:g} rad "
                             f"of the orbit normal, which leaves no spin plane: allowed |alpha| <= pi/2 - {MIN_COS_ALPHA:g}")
    _check_body_sizes(p)
    _check_scales(p, reach_m)
    _check_tether_sections(t)
    _check_masses(p)
    spo, pspo = p.solver.samples_per_orbit, p.solver.pose_samples_per_orbit
    if spo % pspo:
        raise ParameterError(f"solver.pose_samples_per_orbit = {pspo} must divide solver.samples_per_orbit = {spo}")


def _check_orbit(o) -> None:
    """μ, the orbit's size and its period must be finite numbers (products of fields can overflow), and the
    perigee speed Newtonian (below MAX_SPEED_M_S)."""
    if not 0.0 < o.mu < math.inf:
        raise ParameterError(f"orbit.gravitational_constant · orbit.earth_mass_kg = {o.mu:g} m^3/s^2 must be a "
                             f"finite positive number")
    speed = math.sqrt(o.mu * (1.0 + o.eccentricity) / o.perigee_radius_m)
    if not speed < MAX_SPEED_M_S:
        raise ParameterError(f"orbit.gravitational_constant, orbit.earth_mass_kg and orbit.perigee_radius_m give a "
                             f"perigee speed of {speed:.3g} m/s: Newtonian gravity needs it below {MAX_SPEED_M_S:g} m/s "
                             f"(1 % of the speed of light)")
    try:
        period = o.period_s
    except (OverflowError, ZeroDivisionError):
        period = math.inf
    if not 0.0 < period < math.inf:
        raise ParameterError(f"orbit.perigee_radius_m = {o.perigee_radius_m:g} m with orbit.eccentricity = "
                             f"{o.eccentricity:g} and μ = {o.mu:g} m^3/s^2 gives no finite orbital period")


def _check_scales(p, reach_m: float) -> None:
    """The central body is larger than the system's reach (the gravity sets of the builders take the bodies
    to be closer to each other than to the centre: R_E = 5.6e-44 m overflowed them), and the apogee is
    small enough that double precision resolves the smallest body to 1e-3 of its size (an orbit of 5.9e20 m
    put every body on the same float: NaN angles)."""
    o = p.orbit
    if o.earth_radius_m < reach_m:
        raise ParameterError(f"orbit.earth_radius_m = {o.earth_radius_m:g} m is smaller than the system's reach "
                             f"r_M + L0 + h_P = {reach_m:g} m: allowed range [{reach_m:g}, inf) m")
    smallest_m = min(p.motor.radius_m, p.motor.length_m, p.payload.radius_m, p.payload.length_m)
    largest_apogee_m = 1e-3 * smallest_m / 2.220446049250313e-16
    if o.apogee_radius_m > largest_apogee_m:
        raise ParameterError(f"orbit.perigee_radius_m = {o.perigee_radius_m:g} m with orbit.eccentricity = "
                             f"{o.eccentricity:g} gives an apogee of {o.apogee_radius_m:g} m, too far for double "
                             f"precision to resolve a {smallest_m:g} m body: at most {largest_apogee_m:.3g} m")


def _check_tether_sections(t) -> None:
    """The tube's area and moments, and its stiffnesses per sub-span, must be finite and positive: the
    declared ranges alone allow an outer radius of 5e-324 m (area 0) or a length of 5e-324 m (EA/L0 = inf)."""
    derived = (("cross-section area", t.area_m2, "m^2", "tether.outer_radius_m, tether.inner_radius_m"),
               ("polar moment", t.polar_moment_m4, "m^4", "tether.outer_radius_m, tether.inner_radius_m"),
               ("axial stiffness EA/L0", t.axial_stiffness_N_m, "N/m",
                "tether.youngs_modulus_Pa, tether.outer_radius_m, tether.length_m"),
               ("torsional stiffness GJ/L0", t.shear_modulus_Pa * t.polar_moment_m4 / t.length_m, "N m/rad",
                "tether.shear_modulus_Pa, tether.outer_radius_m, tether.length_m"),
               ("bending stiffness EI/L0", t.youngs_modulus_Pa * t.area_moment_m4 / t.length_m, "N m/rad",
                "tether.youngs_modulus_Pa, tether.outer_radius_m, tether.length_m"))
    for what, value, unit, names in derived:
        if not 0.0 < value < math.inf:
            raise ParameterError(f"the tether's {what} is {value:g} {unit}: it must be a finite positive number "
                                 f"(set by {names})")


def _check_body_sizes(p) -> None:
    """Sizes between a floor (SMALLEST_SIZES_M) and the perigee's height above the re-entry floor: a larger
    body would not fit there (a 1e75 m motor overflowed the inertias); a 1e-300 m one has no inertia."""
    clearance_m = p.orbit.perigee_radius_m - p.orbit.reentry_floor_m
    for name, smallest_m in SMALLEST_SIZES_M.items():
        section, _, key = name.partition(".")
        size = getattr(getattr(p, section), key)
        if size > clearance_m:
            raise ParameterError(f"{name} = {size:g} m is larger than the perigee's height above the re-entry floor "
                                 f"({clearance_m:g} m): allowed range [{smallest_m:g}, {clearance_m:g}] m")
        if size < smallest_m:
            raise ParameterError(f"{name} = {size:g} m is outside the allowed range [{smallest_m:g}, {clearance_m:g}] m")


def _check_masses(p) -> None:
    """Payload and motor masses in [MIN_BODY_MASS_KG, MAX_BODY_MASS_KG], a sub-span's tube at most the latter."""
    for name, mass in (("payload.mass_kg", p.payload.mass_kg), ("motor.mass_kg", p.motor.mass_kg)):
        if not MIN_BODY_MASS_KG <= mass <= MAX_BODY_MASS_KG:
            raise ParameterError(f"{name} = {mass!r} kg is outside the allowed range [{MIN_BODY_MASS_KG:g}, "
                                 f"{MAX_BODY_MASS_KG:g}] kg")
    tube_kg = p.tether.subspan_mass_kg
    if not tube_kg <= MAX_BODY_MASS_KG:
        raise ParameterError(f"tether.density_kg_m3 = {p.tether.density_kg_m3:g} kg/m^3 gives a sub-span mass of "
                             f"{tube_kg:g} kg, more than {MAX_BODY_MASS_KG:g} kg")


def check_step(p, default_step_s: float, source: str) -> None:
    """Refuse a run whose step (the user's ``solver.max_step_s`` or the model's default, set by ``source``)
    is shorter than MIN_STEP_S. The step divides the sample interval, so it is never longer than that."""
    user = p.solver.max_step_s
    step_s = min(user or default_step_s, p.orbit.period_s / p.solver.samples_per_orbit)
    if step_s >= MIN_STEP_S:
        return
    steps = p.orbit.period_s / step_s
    if user:
        raise ParameterError(f"solver.max_step_s = {user:g} s is outside the allowed range [{MIN_STEP_S:g}, inf) s "
                             f"({steps:.3g} steps per orbit), or 0 for the model's default")
    raise ParameterError(f"the explicit step {step_s:.3g} s set by {source} is shorter than {MIN_STEP_S:g} s "
                         f"({steps:.3g} steps per orbit)")
