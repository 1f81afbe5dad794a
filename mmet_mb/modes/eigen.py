"""Mode frequencies of a linear gyroscopic system and what each mode is (axial, pendular, torsion, rotor)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .linear import DOF_KINDS, LinearSystem

RIGID_RAD_S = 1e-7      # below this a mode is a rigid-body motion (a zero eigenvalue)


@dataclass(frozen=True)
class Mode:
    frequency_rad_s: float
    kind: str                  # the coordinate class carrying most of the kinetic energy
    fractions: dict            # kinetic-energy fraction per class (sum 1)
    line: str                  # "straight": both sub-spans turn the same way about the hub; "bent": opposite
    order: int = 0             # 1, 2, … within its kind, by frequency
    growth_rad_s: float = 0.0  # |Re λ| (> 0: the linear system is unstable there)


def _coordinate_weights(system: LinearSystem, vector: np.ndarray) -> np.ndarray:
    """Kinetic energy of a mode shape per body coordinate."""
    return system.coordinate_mass * np.abs(vector) ** 2


def _line(system: LinearSystem, vector: np.ndarray, kind: str) -> str:
    """Do both sub-spans turn the same way about the hub (the line stays straight) or opposite ways?"""
    transverse = "out_of_plane" if kind == "out_of_plane" else "in_plane"
    if kind not in ("in_plane", "out_of_plane"):
        return ""
    # outermost transverse coordinate of each sub-span; sub-span 2 lies along −x
    picks = [np.flatnonzero((system.kinds == transverse) & (system.subspan == k))[-1] for k in (1, 2)]
    a1, a2 = vector[picks[0]], -vector[picks[1]]
    if abs(a1) < 1e-3 * max(abs(a1), abs(a2)) or abs(a2) < 1e-3 * max(abs(a1), abs(a2)):
        return "one sub-span"
    return "straight" if np.real(a1 * np.conj(a2)) > 0 else "bent"


def modes(system: LinearSystem) -> list[Mode]:
    """All modes with ω > 0, sorted by frequency, each classified by its kinetic energy."""
    n = len(system.mass)
    Minv = np.linalg.inv(system.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ system.stiffness, -Minv @ system.gyroscopic]])
    lam, vec = scipy.linalg.eig(A)
    out = []
    for j in np.flatnonzero(lam.imag > RIGID_RAD_S):
        q = system.basis @ vec[:n, j]
        w = _coordinate_weights(system, q)
        total = w.sum()
        fractions = {kind: float(w[system.kinds == kind].sum() / total) for kind in DOF_KINDS}
        kind = max(fractions, key=fractions.get)
        out.append(Mode(float(lam[j].imag), kind, fractions, _line(system, q, kind),
                        growth_rad_s=float(abs(lam[j].real))))
    out.sort(key=lambda m: m.frequency_rad_s)
    counters: dict[str, int] = {}
    numbered = []
    for m in out:
        counters[m.kind] = counters.get(m.kind, 0) + 1
        numbered.append(Mode(m.frequency_rad_s, m.kind, m.fractions, m.line, counters[m.kind], m.growth_rad_s))
    return numbered
