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

from ...scene import Scene, Stop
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
    """Keeps the run's peak stress in the results' attrs, warns once when it exceeds the strength, and is the
    scene's stop check there (status "overstressed", docs/model.md §4): the first sample above the strength
    ends the run; which sub-span and segment, the stress and the strength go to the attrs."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self.warned = False
        self.over = None        # (t of the chunk, row, segment, stress Pa) of the chunk's first overstressed sample

    def reset(self) -> None:
        self.warned = False
        self.over = None
        self.scene.results_attrs.pop("stress_warning", None)
        self.scene.results_attrs["stress_peak_Pa"] = 0.0

    def get_state(self) -> dict:
        return {"warned": self.warned}

    def set_state(self, state: dict) -> None:
        self.warned = state["warned"]

    def check(self, t, segment_stress, segments: list) -> None:
        """``segment_stress`` (n, segments), Pa, of the AxialSegment records ``segments``: the peak up to the
        first sample above the strength (the run ends there), and that sample."""
        self.over = None
        if not len(t) or not segment_stress.shape[1]:
            return
        stress = segment_stress.max(axis=1)
        strength = self.scene.params.tether.tensile_strength_Pa
        rows = np.flatnonzero(stress > strength)
        upto = rows[0] + 1 if len(rows) else len(t)
        attrs = self.scene.results_attrs
        attrs["stress_peak_Pa"] = max(attrs.get("stress_peak_Pa", 0.0), float(np.max(stress[:upto])))
        if not len(rows):
            return
        k = int(rows[0])
        seg = segments[int(np.argmax(segment_stress[k]))]
        self.over = (t, k, seg, float(stress[k]))
        attrs["stress_warning"] = (f"tether stress {stress[k]:.4g} Pa exceeds the tensile strength "
                                   f"{strength:.4g} Pa at t = {t[k]:.6g} s (sub-span {seg.subspan})")
        if not self.warned:
            self.warned = True
            warnings.warn(attrs["stress_warning"], RuntimeWarning, stacklevel=2)

    def stop(self, states, observables) -> Stop | None:
        """The scene's stop check: a :class:`Stop` at the first overstressed sample of these states."""
        if self.over is None or not np.array_equal(self.over[0], states.t):
            return None
        t, k, seg, stress = self.over
        tp = self.scene.params.tether
        reason = (f"tether sub-span {seg.subspan} overstressed at t = {t[k]:.6g} s (segment {seg.index} from the "
                  f"rim): stress {stress:.4g} Pa > tensile strength {tp.tensile_strength_Pa:.4g} Pa")
        if tp.break_at_strength:
            reason += " (tether.break_at_strength: mmet_mb.release.simulate_with_breaks follows the break)"
        return Stop(k, "overstressed", reason, {
            "overstress_time_s": float(t[k]), "overstress_subspan": seg.subspan, "overstress_segment": seg.index,
            "overstress_stress_Pa": stress, "overstress_strength_Pa": float(tp.tensile_strength_Pa)})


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
        broken = [subspan for subspan, _ in SUBSPANS if subspan in layout.cuts]
        for subspan in broken:            # a broken sub-span is no tether any more: its observables are NaN
            out[f"L{subspan}"] = np.full(n, np.nan)
            for name in layout.chain(subspan):
                label = _label(name, subspan)
                for kind, wanted in (("axial", True), ("torsion", freedoms.torsion), ("pendular_xy", freedoms.pendular),
                                     ("pendular_zy", freedoms.pendular)):
                    if wanted:
                        out[f"{kind}_{label}"] = np.full(n, np.nan)
        for subspan, _ in SUBSPANS:
            if subspan in broken:
                continue
            segs = [s for s in layout.segments if s.subspan == subspan]
            lengths = np.stack([layout.segment_length(states, s) for s in segs], axis=1)
            along = np.cumsum(lengths, axis=1)
            unstretched = np.cumsum([s.fraction for s in segs])[None, :] * L_cmd[:, None]
            out[f"L{subspan}"] = along[:, -1]
            for j, name in enumerate(layout.chain(subspan)):
                out[f"axial_{_label(name, subspan)}"] = along[:, j] - unstretched[:, j]
        if freedoms.torsion:
            R_rot = states.rotation["rotor"]
            bodies = [(name, subspan) for subspan in (s for s, _ in SUBSPANS if s not in broken)
                      for name in layout.chain(subspan)]
            if bodies:          # one rotation call for all bodies (each matrix is converted on its own)
                twist = _twist_about_x(np.concatenate([np.einsum("nji,njk->nik", R_rot, states.rotation[name])
                                                       for name, _ in bodies]))
                for j, (name, subspan) in enumerate(bodies):
                    out[f"torsion_{_label(name, subspan)}"] = twist[j * n:(j + 1) * n]
        if freedoms.pendular:
            R_rot = states.rotation["rotor"]
            for subspan, sign in (s for s in SUBSPANS if s[0] not in broken):
                pts = layout.attach_points(subspan)
                for j, name in enumerate(layout.chain(subspan)):
                    label = _label(name, subspan)
                    d = states.point(pts[j + 1].node, pts[j + 1].local) - states.point(pts[j].node, pts[j].local)
                    local = np.einsum("nji,nj->ni", R_rot, d) * np.array([sign, sign, 1.0])
                    out[f"pendular_xy_{label}"] = np.arctan2(local[:, 1], local[:, 0])
                    out[f"pendular_zy_{label}"] = np.arctan2(local[:, 2], local[:, 0])
        out["tension_max"] = tension.max(axis=1) if len(layout.segments) else np.zeros(n)
        out["stress_max"] = out["tension_max"] / self.scene.params.tether.area_m2
        watched = [j for j, seg in enumerate(layout.segments) if seg.subspan not in layout.cuts]   # not a broken one
        self.monitor.check(t, tension[:, watched] / self.scene.params.tether.area_m2, [layout.segments[j] for j in watched])
        out["E_dissipated"], out["W_reel"], out["W_motor"] = self.integrals.at_samples(t)
        return out
