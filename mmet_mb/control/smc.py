"""Sliding-mode controller with skyhook axial damping (thesis ch. 9, spec §5).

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

# Project defaults (spec §2): sub-span axial stiffness EA/L0 with E = 113 GPa,
# A = pi*(5 mm^2 - 2.5 mm^2) = 5.89e-5 m^2, L0 = 50 km.
K_AXIAL_DEFAULT = 113e9 * math.pi * (0.005**2 - 0.0025**2) / 50e3  # N/m, ~133.1
# Skyhook damping: half of critical, c_crit = 2*sqrt(k*M_P), for the 1000 kg
# payload on one sub-span spring; c0/k ~ 2.7 s.
C0_DEFAULT = 0.5 * 2.0 * math.sqrt(K_AXIAL_DEFAULT * 1000.0)  # N*s/m, ~365


class SkyhookSMC:
    """Sliding-mode spin tracking plus skyhook axial damping; output dL (m).

    Parameters
    ----------
    lam : float
        Sliding-surface slope lambda, 1/s: on s = 0 the error decays as
        exp(-lam*t). Default 0.01 /s (a 100 s time constant, the e/ec ratio
        of the expected signals, 0.1 rad against 1e-3 rad/s).
    phi : float
        Boundary-layer width, rad/s. Default 5e-4 rad/s, so a 0.1 rad error
        (lam*e = 1e-3 rad/s) drives the switching term to tanh(2) = 96 % of K,
        matching the FLC's default full scale.
    K : float
        Switching gain, m. Default 2500 m = 0.05*L0, the dL bound.
    c0 : float
        Skyhook damping coefficient, N*s/m. Default C0_DEFAULT (~365 N*s/m).
    k_axial : float
        Sub-span axial stiffness EA/L0, N/m. Default K_AXIAL_DEFAULT (~133 N/m).
    dt : float
        Control period, s, used to difference s when ``ec_dot`` is not
        passed. Default 1 s (spec §5 default control period).

    Defaults are starting points for the lead's tuning on the default scenario.
    """

    def __init__(self, lam: float = 0.01, phi: float = 5e-4, K: float = 2500.0,
                 c0: float = C0_DEFAULT, k_axial: float = K_AXIAL_DEFAULT, dt: float = 1.0):
        for name, value in (("lam", lam), ("phi", phi), ("K", K), ("k_axial", k_axial), ("dt", dt)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if not (math.isfinite(c0) and c0 >= 0.0):
            raise ValueError(f"c0 must be a non-negative finite number, got {c0!r}")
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
        s = ec + self.lam * e
        if ec_dot is not None:
            s_dot = ec_dot + self.lam * ec  # d/dt (ec + lam*e), exact
        elif self._s_prev is not None:
            s_dot = (s - self._s_prev) / self.dt
        else:
            s_dot = math.nan
        self._s_prev = s
        u_smc = -self.K * math.tanh(s / self.phi)
        u_sky = -(self.c0 / self.k_axial) * xi_dot
        info = {"s": s, "s_dot": s_dot, "V": 0.5 * s * s, "V_dot": s * s_dot,
                "u_smc": u_smc, "u_sky": u_sky}
        return u_smc + u_sky, info

    def reset(self) -> None:
        """Forget the previous s (start of a new run)."""
        self._s_prev = None

    def get_state(self) -> dict:
        """Internal state for checkpointing (a plain, picklable dict)."""
        return {"s_prev": self._s_prev}

    def set_state(self, state: dict) -> None:
        """Restore a state returned by ``get_state``."""
        self._s_prev = state["s_prev"]
