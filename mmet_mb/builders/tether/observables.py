"""The tether's observables: lengths, stretch, twist, pendular angles, tension and stress (with its monitor).

Per sample: ``L1``, ``L2`` (stretched sub-span lengths), ``L_cmd``, ``axial_*`` (stretch of the tether up
to each body), ``torsion_*`` (twist relative to the rotor), ``pendular_xy_*``/``pendular_zy_*`` (in- and
out-of-plane angles of each segment in the rotor frame), ``tension_max``, ``stress_max``, and the step
integrals ``E_dissipated``, ``W_reel``, ``W_motor`` (:mod:`.energy`).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from ...scene import Scene
from .command import LengthCommand
from .energy import StepIntegrals
from .layout import SUBSPANS, TetherLayout


def _twist_about_x(rel: np.ndarray) -> np.ndarray:
    """Twist angle about the local x axis of relative rotations (n, 3, 3): swing-twist decomposition."""
    quat = Rotation.from_matrix(rel).as_quat()          # x, y, z, w
    return 2.0 * np.arctan2(quat[:, 0], quat[:, 3]) if len(quat) else np.zeros(0)


def _label(name: str, subspan: int) -> str:
    return f"P{subspan}" if name.startswith("payload") else name


class StressMonitor:
    """Keeps the run's peak stress in the results' attrs and warns once when it exceeds the strength."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self.warned = False

    def reset(self) -> None:
        self.warned = False
        self.scene.results_attrs.pop("stress_warning", None)
        self.scene.results_attrs["stress_peak_Pa"] = 0.0

    def get_state(self) -> dict:
        return {"warned": self.warned}

    def set_state(self, state: dict) -> None:
        self.warned = state["warned"]

    def check(self, t, stress) -> None:
        if not len(stress):
            return
        peak = float(np.max(stress))
        attrs = self.scene.results_attrs
        attrs["stress_peak_Pa"] = max(attrs.get("stress_peak_Pa", 0.0), peak)
        strength = self.scene.params.tether.tensile_strength_Pa
        if peak > strength:
            attrs["stress_warning"] = (f"tether stress {peak:.4g} Pa exceeds the tensile strength "
                                       f"{strength:.4g} Pa at t = {t[int(np.argmax(stress))]:.6g} s")
            if not self.warned:
                self.warned = True
                warnings.warn(attrs["stress_warning"], RuntimeWarning, stacklevel=2)


class TetherObservables:
    """The observable provider of a flexible scene (``scene.extra_observables``)."""

    def __init__(self, scene: Scene, layout: TetherLayout, command: LengthCommand, integrals: StepIntegrals,
                 monitor: StressMonitor):
        self.scene, self.layout, self.command = scene, layout, command
        self.integrals, self.monitor = integrals, monitor

    def __call__(self, states) -> dict:
        layout = self.layout
        freedoms = layout.freedoms
        t = states.t
        n = len(t)
        if n and t[0] == 0.0:                       # a new run starts
            self.integrals.reset()
            self.monitor.reset()
        out: dict[str, np.ndarray] = {}
        L_cmd, rate = self.command.sampled(t)
        out["L_cmd"] = L_cmd
        tension = np.zeros((n, len(layout.segments)))
        for j, seg in enumerate(layout.segments):
            tension[:, j] = layout.segment_force(states, seg, L_cmd, rate)
        for subspan, _ in SUBSPANS:
            segs = [s for s in layout.segments if s.subspan == subspan]
            lengths = np.stack([layout.segment_length(states, s) for s in segs], axis=1)
            along = np.cumsum(lengths, axis=1)
            unstretched = np.cumsum([s.fraction for s in segs])[None, :] * L_cmd[:, None]
            out[f"L{subspan}"] = along[:, -1]
            for j, name in enumerate(layout.chain(subspan)):
                out[f"axial_{_label(name, subspan)}"] = along[:, j] - unstretched[:, j]
        if freedoms.torsion:
            R_rot = states.rotation["rotor"]
            for subspan, _ in SUBSPANS:
                for name in layout.chain(subspan):
                    out[f"torsion_{_label(name, subspan)}"] = _twist_about_x(
                        np.einsum("nji,njk->nik", R_rot, states.rotation[name]))
        if freedoms.pendular:
            R_rot = states.rotation["rotor"]
            for subspan, sign in SUBSPANS:
                pts = layout.attach_points(subspan)
                for j, name in enumerate(layout.chain(subspan)):
                    label = _label(name, subspan)
                    d = states.point(pts[j + 1].node, pts[j + 1].local) - states.point(pts[j].node, pts[j].local)
                    local = np.einsum("nji,nj->ni", R_rot, d) * np.array([sign, sign, 1.0])
                    out[f"pendular_xy_{label}"] = np.arctan2(local[:, 1], local[:, 0])
                    out[f"pendular_zy_{label}"] = np.arctan2(local[:, 2], local[:, 0])
        out["tension_max"] = tension.max(axis=1)
        out["stress_max"] = out["tension_max"] / self.scene.params.tether.area_m2
        self.monitor.check(t, out["stress_max"])
        out["E_dissipated"], out["W_reel"], out["W_motor"] = self.integrals.at_samples(t)
        return out
