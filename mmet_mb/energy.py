"""The energy audit: one table of the energy terms a run records, with the sign each enters with.

    A(t) = E_kin + E_grav + E_grav_J2 + E_elastic + E_dissipated − W_motor − W_reel − W_drag

Stored energies (kinetic, gravitational potential, elastic) and the energy the dampers took out
(``E_dissipated``, accumulated) enter with +1; the work an actuator did on the system since t = 0
(``W_motor`` by the motor torque, ``W_reel`` by the reel that pays out or hauls in the tether) enters
with −1. When the books balance, A is constant; its drift measures the integration error (or a missing
term). A term a model does not record is left out: a rigid model has no ``E_elastic`` and no reel.
A new energy source or sink (drag work ``W_drag``, say) is one new row of :data:`AUDIT_TERMS`, and every
user of the audit (metrics, examples, benchmarks, tests) sees it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AuditTerm:
    name: str      # the results' time series, J
    sign: float    # +1 stored or dissipated energy, −1 work done on the system
    meaning: str


AUDIT_TERMS: tuple[AuditTerm, ...] = (
    AuditTerm("E_kin", +1.0, "kinetic energy of all bodies"),
    AuditTerm("E_grav", +1.0, "gravitational potential energy"),
    AuditTerm("E_grav_J2", +1.0, "J2 part of the gravitational potential energy (environment.j2)"),
    AuditTerm("E_elastic", +1.0, "elastic energy of the tether springs"),
    AuditTerm("E_dissipated", +1.0, "energy dissipated by the dampers since t = 0"),
    AuditTerm("W_motor", -1.0, "work done by the motor torque since t = 0"),
    AuditTerm("W_reel", -1.0, "work done by the reel (length command) since t = 0"),
    AuditTerm("W_drag", -1.0, "work done by atmospheric drag since t = 0 (environment.drag; negative)"),
)
REQUIRED_TERM = "E_kin"


def _series(data, name: str) -> np.ndarray | None:
    """The time series ``name`` of a Results, an xarray Dataset or a mapping of arrays; None if absent."""
    ds = getattr(data, "ds", data)
    if name not in ds:
        return None
    values = ds[name]
    if getattr(values, "dims", ("t",)) != ("t",):   # a Dataset's variable on another dimension is not a term
        return None
    return np.asarray(getattr(values, "values", values), dtype=float)


def terms_present(data) -> list[AuditTerm]:
    """The rows of :data:`AUDIT_TERMS` that ``data`` records."""
    return [term for term in AUDIT_TERMS if _series(data, term.name) is not None]


def energy_audit(data) -> np.ndarray:
    """A(t), J, over the terms ``data`` records (a Results, its Dataset, or a mapping of arrays).

    Raises KeyError when ``E_kin`` is missing: without it there is no audit.
    """
    if _series(data, REQUIRED_TERM) is None:
        raise KeyError(f"the energy audit needs the time series {REQUIRED_TERM}")
    audit = 0.0
    for term in terms_present(data):
        audit = audit + term.sign * _series(data, term.name)
    return audit


def audit_deviation_J(data) -> float:
    """Largest abs(A(t) − A(0)) over the run, J."""
    audit = energy_audit(data)
    return float(np.max(np.abs(audit - audit[0])))


def energy_drift(data) -> float:
    """The audit's largest deviation relative to the initial kinetic energy, abs(A − A₀)_max / abs(E_kin₀).

    Raises ValueError when E_kin₀ = 0 (nothing to scale by).
    """
    deviation_J = audit_deviation_J(data)
    E_kin0 = _series(data, REQUIRED_TERM)[0]
    if E_kin0 == 0.0:
        raise ValueError("energy_drift: the initial kinetic energy is 0")
    return deviation_J / abs(E_kin0)
