"""The tether's energy terms: its elastic energy at the samples, and the dissipated energy, reel work and
motor work integrated over every step.

*Dissipated energy, reel and motor work* are integrated at every step: the recorder keeps the system's
coordinates and velocities at the start of every step of a chunk (``Scene.record_steps``, the same copy
that serves the samples; 40 per-step Exudyn sensors cost ≈50 µs per step; the sample grid of 400 per
orbit would alias the 0.06–0.4 Hz modes and the rotor's wobble). At the end of each chunk the powers are
integrated on the step grid with the per-step command known exactly (:meth:`StepIntegrals.at_samples`:
cubic Hermite for ∫L dt, Simpson for ∫L̇² dt, exact terms for the reel's linear motion, the
elastic-energy jump for a zero-order-hold set-point). ``W_motor`` from these per-step values replaces simulate()'s
Simpson-of-samples estimate, which the rotor's wobble would alias.

``W_reel`` is the work the reel does on the tether (−∫ Σ T_i ℓ̇_i dt), so the audit with a length
command reads E_kin + E_grav + E_elastic − W_motor − W_reel + E_dissipated = const.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...observables import States, motor_power
from ...scene import Scene
from .command import LengthCommand
from .layout import TetherLayout
from .straight_line import straightness_energy


def elastic_energy(layout: TetherLayout, command: LengthCommand, states) -> np.ndarray:
    """Energy stored in every tether connector at the samples of ``states``, J."""
    n = len(states.t)
    L_cmd, _ = command.sampled(states.t)
    E = np.zeros(n)
    for seg in layout.segments:
        E += layout.segment_energy(seg, layout.segment_length(states, seg), L_cmd)
    relative = [np.einsum("nji,njk->nik", states.rotation[spring.node0], states.rotation[spring.node1])
                for spring in layout.rotary]
    # one rotation call for all springs (the same numbers: each matrix is converted on its own)
    all_angles = Rotation.from_matrix(np.concatenate(relative)).as_rotvec() if relative else np.zeros((0, 3))
    for j, spring in enumerate(layout.rotary):
        R0 = states.rotation[spring.node0]
        angles = all_angles[j * n:(j + 1) * n]
        E += 0.5 * np.einsum("ni,i->n", angles**2, spring.rotational_stiffness)
        if spring.transverse_stiffness:
            d = states.point(spring.node1, spring.local1) - states.point(spring.node0, spring.local0)
            local = np.einsum("nji,nj->ni", R0, d)
            E += 0.5 * spring.transverse_stiffness * (local[:, 1] ** 2 + local[:, 2] ** 2)
    for clamp in layout.clamps:
        local = layout.clamp_local(states, clamp)
        ell = clamp.fraction * L_cmd + clamp.extra_m
        E += 0.5 * clamp.stiffness_Nm_rad / ell**2 * (local[:, 1] ** 2 + local[:, 2] ** 2)
    if layout.straightness is not None:
        E += straightness_energy(states, layout.straightness)
    return E


class StepIntegrals:
    """Integrates E_dissipated, W_reel and W_motor over the state at every step's start, which the recorder
    keeps in ``scene.steps`` (the scene's ``record_steps``)."""

    def __init__(self, scene: Scene, layout: TetherLayout, command: LengthCommand):
        self.scene, self.layout, self.command = scene, layout, command
        self.E_diss = self.W_reel = self.W_motor = 0.0     # J, up to the last chunk's end
        scene.record_steps = True

    def reset(self) -> None:
        self.E_diss = self.W_reel = self.W_motor = 0.0

    def get_state(self) -> dict:
        return dict(E_diss=self.E_diss, W_reel=self.W_reel, W_motor=self.W_motor)

    def set_state(self, state: dict) -> None:
        self.E_diss, self.W_reel, self.W_motor = state["E_diss"], state["W_reel"], state["W_motor"]

    def _step_states(self, t: np.ndarray):
        """States at every step of the chunk that ends at t[-1] (the steps recorded, plus the chunk's end),
        or None when no step was recorded."""
        steps, self.scene.steps = self.scene.steps, None          # each chunk's steps are integrated once
        if steps is None or not len(steps.t_start):
            return None
        return States(self.scene, np.append(steps.t_start, float(t[-1])), steps.q, steps.q_t)

    def at_samples(self, t: np.ndarray):
        """E_dissipated, W_reel and W_motor at the sample times t, integrated over this chunk's steps.

        Within a step the command is linear in time (one set-point per step: rate r, ℓ = f·L_cmd linear),
        so per segment and step, with F = k(L − ℓ) + c(L̇ − f r):
        ∫F dt = k(∫L dt − ∫ℓ dt) + c(ΔL − f r h), ∫L dt by the cubic Hermite rule (L and L̇ at both ends,
        4th order), ∫ℓ dt exact; reel work −f r ∫F dt; dissipation c(∫L̇² dt − 2 f r ΔL + f² r² h) with
        ∫L̇² dt by Simpson over pairs of steps (L̇ is smooth across set-point changes). A jump of the
        set-point between steps (a zero-order hold) changes the elastic energy instantly: that jump is
        the reel's work. Steps where a tension-only segment is slack or clipped use the trapezoid.
        """
        n = len(t)
        steps = self._step_states(t)
        if steps is None or n == 0:
            return np.zeros(n), np.zeros(n), np.zeros(n)
        layout = self.layout
        ts = steps.t
        h = np.diff(ts)
        Lm, rate_m = self.command.sampled(ts, "left")       # the set-point of the step ending at ts
        Lp, rate_p = self.command.sampled(ts, "right")      # the set-point of the step starting at ts
        r = rate_p[:-1]                                     # each step's rate
        integrate = _StepRule(ts).integrate
        diss = np.zeros(len(h))
        reel = np.zeros(len(h))
        jump = np.zeros(len(ts))
        for seg in layout.segments:
            d, v = layout.segment_vectors(steps, seg)
            L_full = np.linalg.norm(d, axis=1)
            Ld = np.einsum("ni,ni->n", d, v) / L_full
            L = L_full - seg.extension_m
            frac, k_ax, c_ax = seg.fraction, seg.stiffness, seg.damping
            ell_s, ell_e = frac * Lp[:-1], frac * Lm[1:]
            dL = np.diff(L)
            int_L = 0.5 * h * (L[:-1] + L[1:]) + h**2 / 12.0 * (Ld[:-1] - Ld[1:])
            int_F = k_ax * (int_L - 0.5 * h * (ell_s + ell_e)) + c_ax * (dL - frac * r * h)
            step_reel = -frac * r * int_F
            step_diss = c_ax * (integrate(Ld**2) - 2.0 * frac * r * dL + (frac * r) ** 2 * h)
            if layout.tension_only:
                F_s, dl_s, w_s = layout.axial_law(seg, L, Ld, Lp, rate_p)
                F_e, dl_e, w_e = layout.axial_law(seg, L, Ld, Lm, rate_m)
                linear_s = (dl_s > 0) & (k_ax * dl_s + c_ax * w_s >= 0)
                linear_e = (dl_e > 0) & (k_ax * dl_e + c_ax * w_e >= 0)
                odd = ~(linear_s[:-1] & linear_e[1:])
                if odd.any():
                    Pd_s = np.where(dl_s > 0, (F_s - k_ax * dl_s) * w_s, 0.0)
                    Pd_e = np.where(dl_e > 0, (F_e - k_ax * dl_e) * w_e, 0.0)
                    step_diss[odd] = (0.5 * h * (Pd_s[:-1] + Pd_e[1:]))[odd]
                    step_reel[odd] = (-0.5 * h * frac * r * (F_s[:-1] + F_e[1:]))[odd]
            diss += step_diss
            reel += step_reel
            jump += layout.segment_energy(seg, L, Lp) - layout.segment_energy(seg, L, Lm)
        for clamp in layout.clamps:
            u = layout.clamp_local(steps, clamp)
            rho2 = u[:, 1] ** 2 + u[:, 2] ** 2
            ell_p, ell_m = clamp.fraction * Lp + clamp.extra_m, clamp.fraction * Lm + clamp.extra_m
            dVdt_s = -clamp.stiffness_Nm_rad * rho2 * clamp.fraction * rate_p / ell_p**3
            dVdt_e = -clamp.stiffness_Nm_rad * rho2 * clamp.fraction * rate_m / ell_m**3
            reel += 0.5 * h * (dVdt_s[:-1] + dVdt_e[1:])                      # ∂V/∂t of the clamp
            jump += 0.5 * clamp.stiffness_Nm_rad * rho2 * (1.0 / ell_p**2 - 1.0 / ell_m**2)
        for spring in layout.rotary:
            if np.any(spring.rotational_damping > 0.0):
                # what the RigidBodySpringDamper's damper sees: A0ᵀ(ω1 − ω0), global ω of both bodies (each once)
                w = np.einsum("nji,nj->ni", steps.rotation[spring.node0],
                              steps.omega_global(spring.node1) - steps.omega_global(spring.node0))
                P = np.einsum("ni,i->n", w * w, spring.rotational_damping)
                diss += integrate(P)
        P_motor = motor_power(steps)
        jump[-1] = 0.0                       # the set-point at the chunk's end belongs to the next chunk
        E = np.concatenate([[0.0], np.cumsum(diss)]) + self.E_diss
        W = np.concatenate([[0.0], np.cumsum(reel)]) + np.cumsum(jump) + self.W_reel
        Wm = np.concatenate([[0.0], np.cumsum(integrate(P_motor))]) + self.W_motor
        rows = np.clip(np.searchsorted(ts, t - 1e-9 * (1.0 + np.abs(t))), 0, len(ts) - 1)
        if np.max(np.abs(ts[rows] - t)) > 1e-6 * (1.0 + np.max(np.abs(t))):
            raise RuntimeError("the recorded steps do not match the sample times")
        self.E_diss, self.W_reel, self.W_motor = float(E[-1]), float(W[-1]), float(Wm[-1])
        self.command.prune(float(ts[-1]))
        return E[rows], W[rows], Wm[rows]


class _StepRule:
    """∫ P dt over each step ts[k] → ts[k+1] of a power P known at the rows ts and continuous there:
    Simpson over pairs of equal steps, the trapezoid for a step left over; the pairs found once per chunk."""

    def __init__(self, ts: np.ndarray):
        self.h = np.diff(ts)
        h = self.h
        pair = np.arange(0, len(ts) - 2, 2)
        self.pair = pair[np.abs(h[pair] - h[pair + 1]) <= 1e-9 * h[pair]]
        self.h_pair = h[self.pair]

    def integrate(self, P: np.ndarray) -> np.ndarray:
        if len(P) < 2:
            return np.zeros(0)
        pair, h = self.pair, self.h_pair
        a, b = P[:-1], P[1:]
        steps = 0.5 * self.h * (a + b)
        f0, f1, f2 = a[pair], b[pair], b[pair + 1]
        steps[pair] = h / 12.0 * (5 * f0 + 8 * f1 - f2)
        steps[pair + 1] = h / 12.0 * (-f0 + 8 * f1 + 5 * f2)
        return steps
