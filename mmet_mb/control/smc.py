"""Sliding-mode controller with skyhook axial damping (thesis ch. 9, docs/model.md §5.3).

Output: the tether length change dL (m) of the commanded unstretched sub-span
length, the sum of

* the sliding-mode law ``u_smc = -K * tanh(s / phi)`` on the surface
  ``s = ec + lam * e`` (e = psi_ref - psi_inertial in rad, ec = de/dt in
  rad/s). A lagging spin (e > 0, so s > 0 unless it is already catching up
  fast) gives u_smc < 0: shorten the tether, lower the spin inertia, spin
  faster. tanh instead of sign() smooths the switching over the boundary
  layer |s| < phi and keeps |u_smc| < K.
* the ideal skyhook term ``u_sky = -(c0 / k_axial) * xi_dot``, xi_dot (m/s)
  being the payloads' radial elastic velocity relative to the rigidly
  spinning frame (positive outward). Shortening the tether by dL raises the
  tension by k_axial*|dL|, so this is the reel's version of a damper
  ``-c0 * xi_dot`` to an inertial "sky": an outward-moving payload (xi_dot > 0)
  gets the tether shortened, which pulls it back.

The Lyapunov function V = s^2/2 and its rate V_dot = s * s_dot are reported
in ``info``. s_dot is exact if the caller passes ``ec_dot`` (= d(ec)/dt);
otherwise the class differences successive s values over ``dt``, the control
period, which is right when it is called once per period (the thesis'
zero-order-hold loop). That memory is the controller's only state, see
``get_state``/``set_state``.
"""

from __future__ import annotations

import math

from ..parameters import check_range
from .lazy import kernel


class SkyhookSMC:
    """Sliding-mode spin tracking plus skyhook axial damping; output dL (m).

    Every argument is required: the gains' defaults and ranges live in
    ``ControlParams`` (mmet_mb/parameters.py, docs/model.md §5.5), the
    stiffness in ``TetherParams.axial_stiffness_N_m``.

    Parameters
    ----------
    lam : float
        Sliding-surface slope lambda, 1/s (``control.smc_lambda``): on s = 0
        the error decays as exp(-lam*t).
    phi : float
        Boundary-layer width, rad/s (``control.smc_phi``).
    K : float
        Switching gain, m (``control.smc_K``); 0 leaves the skyhook term alone.
    c0 : float
        Skyhook damping coefficient, N*s/m (``control.skyhook_c0``).
    k_axial : float
        Sub-span axial stiffness EA/L0, N/m (``TetherParams.axial_stiffness_N_m``).
    dt : float
        Interval, s, over which successive s values are differenced when
        ``ec_dot`` is not passed: the control period (the loop sets it to
        each actual hold interval).
    """

    def __init__(self, lam: float, phi: float, K: float, c0: float, k_axial: float, dt: float):
        check_range("control.smc_lambda", lam, "lam")
        check_range("control.smc_phi", phi, "phi")
        check_range("control.smc_K", K, "K")
        check_range("control.skyhook_c0", c0, "c0")
        for name, value in (("k_axial", k_axial), ("dt", dt)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        self.lam = float(lam)
        self.phi = float(phi)
        self.K = float(K)
        self.c0 = float(c0)
        self.k_axial = float(k_axial)
        self.dt = float(dt)
        self._s_prev: float | None = None

    def __call__(self, e: float, ec: float, xi_dot: float,
                 ec_dot: float | None = None) -> tuple[float, dict[str, float]]:
        """Return ``(dL, info)``; dL in m.

        ``info`` holds s (rad/s), s_dot (rad/s^2), V (rad^2/s^2),
        V_dot (rad^2/s^3), u_smc and u_sky (m, dL = u_smc + u_sky). s_dot,
        hence V_dot, is NaN on the first call without ``ec_dot``: there is no
        previous s to difference yet.
        """
        dL, s, s_dot, V, V_dot, u_smc, u_sky = self.evaluate(e, ec, xi_dot, ec_dot)
        return dL, {"s": s, "s_dot": s_dot, "V": V, "V_dot": V_dot, "u_smc": u_smc, "u_sky": u_sky}

    def evaluate(self, e: float, ec: float, xi_dot: float,
                 ec_dot: float | None = None) -> tuple[float, float, float, float, float, float, float]:
        """``__call__``'s values as a tuple ``(dL, s, s_dot, V, V_dot, u_smc, u_sky)``: no dict. The
        formulas are control/kernels.py's skyhook_smc, which the control loop's kernel runs too."""
        s_prev = self._s_prev
        out = self._skyhook_smc(self.lam, self.phi, self.K, self.c0, self.k_axial, self.dt, float(e), float(ec),
                          float(xi_dot), 0.0 if ec_dot is None else float(ec_dot), ec_dot is not None,
                          math.nan if s_prev is None else s_prev, s_prev is not None)
        self._s_prev = out[1]
        return out

    _skyhook_smc = kernel("skyhook_smc")      # numba on the first call, not at construction

    def reset(self) -> None:
        """Forget the previous s (start of a new run)."""
        self._s_prev = None

    def get_state(self) -> dict:
        """Internal state for checkpointing (a plain, picklable dict)."""
        return {"s_prev": self._s_prev}

    def set_state(self, state: dict) -> None:
        """Restore a state returned by ``get_state``."""
        self._s_prev = state["s_prev"]
