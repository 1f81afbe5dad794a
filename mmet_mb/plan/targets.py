"""What a plan asks for: payload orbit targets (``payload1.apogee_km=12000``) and their achieved values.

Radii are from the Earth's centre (as ``release_payload1_r_apo_m`` of the release summary), not
altitudes: ``apogee_km`` and ``perigee_km`` are r_apo and r_per in km. ``period_s`` is the two-body
period, ``c3_km2_s2`` the characteristic energy C3 = v∞² = 2ε (negative for a bound orbit) and
``argp_deg`` the argument of perigee ω (where the line of apsides points, in [0, 360)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..orbit import elements_from_state, period

ELEMENTS = {            # key: (unit, what, default tolerance: relative, or absolute for argp in deg)
    "apogee_km": ("km", "apogee radius r_apo", 1e-3),
    "perigee_km": ("km", "perigee radius r_per", 1e-3),
    "period_s": ("s", "two-body period", 1e-3),
    "c3_km2_s2": ("km²/s²", "characteristic energy C3 = 2ε", 1e-3),
    "argp_deg": ("deg", "argument of perigee ω", 0.5),
}
PAYLOADS = ("payload1", "payload2")


@dataclass(frozen=True)
class Target:
    """One requested element of one payload's new orbit."""

    body: str            # payload1 or payload2
    element: str         # a key of ELEMENTS
    value: float

    @property
    def key(self) -> str:
        return f"{self.body}.{self.element}"

    @property
    def tolerance(self) -> float:
        """Absolute tolerance in the element's unit (0.1 % of the value; 0.5 deg for argp)."""
        tol = ELEMENTS[self.element][2]
        return tol if self.element == "argp_deg" else tol * abs(self.value)

    def residual(self, achieved: dict) -> float:
        """achieved − target in the element's unit (argp wrapped to (−180, 180])."""
        diff = achieved[self.element] - self.value
        return math.remainder(diff, 360.0) if self.element == "argp_deg" else diff

    def met(self, achieved: dict) -> bool:
        return abs(self.residual(achieved)) <= self.tolerance


def parse_target(text: str) -> Target:
    """``"payload1.apogee_km=12000"`` → :class:`Target`; a one-line ParameterError names what is wrong."""
    allowed = ", ".join(f"{b}.{e}" for b in PAYLOADS for e in ELEMENTS)
    key, sep, value = text.partition("=")
    body, dot, element = key.strip().partition(".")
    if not sep or not dot or body not in PAYLOADS or element not in ELEMENTS:
        raise ParameterError(f"--target {text!r}: the key must be one of {allowed} (e.g. payload1.apogee_km=12000)")
    try:
        number = float(value)
    except ValueError:
        raise ParameterError(f"--target {key.strip()} = {value.strip()!r} is not a number") from None
    if not math.isfinite(number):
        raise ParameterError(f"--target {key.strip()} = {number!r} must be finite")
    if element in ("apogee_km", "perigee_km", "period_s") and number <= 0:
        raise ParameterError(f"--target {key.strip()} = {number:g} must be > 0")
    return Target(body, element, number)


def check_targets(targets: list[Target]) -> None:
    if not targets:
        raise ParameterError("plan needs at least one --target (e.g. payload1.apogee_km=12000)")
    keys = [t.key for t in targets]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ParameterError(f"--target {twice[0]} is given twice")
    if len(targets) > 2:
        raise ParameterError(f"plan solves for at most 2 targets (2 free variables); {len(targets)} given")
    for t in targets:
        if t.element == "perigee_km" and any(o.element == "apogee_km" and o.body == t.body and o.value < t.value
                                             for o in targets):
            raise ParameterError(f"--target {t.key} = {t.value:g} is above the apogee target")


def achieved_elements(r: np.ndarray, v: np.ndarray, mu: float) -> dict:
    """Every target element of the two-body orbit through state (r in m, v in m/s)."""
    el = elements_from_state(np.asarray(r, float), np.asarray(v, float), mu)
    bound = el.e < 1.0 and el.a_m > 0
    return {"apogee_km": el.apogee_radius_m / 1e3 if bound else math.inf,
            "perigee_km": el.perigee_radius_m / 1e3,
            "period_s": period(el.a_m, mu) if bound else math.inf,
            "c3_km2_s2": 2.0 * el.specific_energy / 1e6,
            "argp_deg": math.degrees(el.arg_perigee) % 360.0}
