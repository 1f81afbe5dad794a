"""The control instant's arithmetic as numba kernels: one place for each formula of the loop and the laws.

The FLC table lookup, the SkyhookSMC, the β blend, the spin measurement, the continuous error and the
reel's bound and rate limit are written once, here, and compiled by numba (``njit``). The laws' own
Python entry points (``FuzzyController.__call__``, ``SkyhookSMC.evaluate``, ``HybridFSMC.evaluate``)
call these functions, and :func:`instant` runs them all in one call at every control instant
(mmet_mb/control/loop.py): a Python instant cost ≈ 8 µs of interpreter work at nearly every step.

Importing this module imports numba (≈ 0.5–0.9 s), so only the code that runs a law imports it, and
only when it runs one: an uncontrolled run never does. Compiled kernels are cached (numba
``cache=True``, in ``__pycache__`` beside this file or numba's user-wide cache directory). When no
cache directory is writable they are compiled in every process instead (≈ 1 s), with a warning.

Everything a kernel reads is in this file, on purpose: numba keys its cache on the content of the file
a kernel is written in, so a constant or a function imported from another module would be frozen, stale,
into the cached code after that module changed.

Bit for bit the arithmetic of the Python floats these kernels replaced: no ``fastmath`` (so no fused
multiply–adds and no reassociation; each operation rounds as in Python), libm's ``atan2`` and ``tanh``
as CPython's ``math``, IEEE ``sqrt``, error model "python" (a division by zero raises
ZeroDivisionError). numba has no ``math.remainder``; :func:`remainder` is CPython's exact algorithm.
"""

from __future__ import annotations

import math
import warnings

import numba

TWO_PI = 2.0 * math.pi

# The loop's store (SpinUpController): one float64 array that instant reads and updates in place.
# State: the error of the last instant, the hold (L, rate, t) and the SMC's previous s (with a flag,
# 1.0 once there is one).
E_PREV, L_HOLD, RATE_HOLD, T_HOLD, S_PREV, HAS_S_PREV = range(6)
# The reel's bound (m), the nominal length (m) and the rate limit (m/s).
DL_MAX, L0, RATE_LIMIT = range(6, 9)
# The laws' numbers: FLC gains and table geometry, SMC gains, the FLC's weight β.
K_E, K_EC, K_U, INV_STEP, LAST_CELL, LAM, PHI, K_SWITCH, C0, K_AXIAL, BETA = range(9, 20)
# The reference positions (m) of the hub's and the two payloads' nodes, 3 each, then the orbital frame's
# P, Q and normal n (3 each): the measurement's geometry.
GEOMETRY = 20
STORE_SIZE = GEOMETRY + 18


_UNCACHED: list[str] = []      # the kernels numba could find no cache directory for


def _jit(function):
    try:
        return numba.njit(cache=True)(function)
    except RuntimeError as error:           # numba: "cannot cache function ...: no locator available"
        if not _UNCACHED:                   # one warning for the module, not one per kernel
            warnings.warn(f"numba cannot cache the control kernels ({error}); they are compiled in every "
                          f"process (≈ 1 s)", RuntimeWarning, stacklevel=2)
        _UNCACHED.append(function.__name__)
        return numba.njit(function)


@_jit
def remainder(x, y):
    """IEEE 754 remainder x − n·y, n the integer nearest x/y (ties to even): CPython's math.remainder
    for finite y ≠ 0, exact (every operation below is), a NaN for a NaN, ValueError for an infinite x."""
    if x != x:
        return x
    if math.isinf(x):
        raise ValueError("math domain error")
    absx = abs(x)
    absy = abs(y)
    m = absx % absy                 # fmod: both operands positive
    c = absy - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:                           # half way: the even multiple
        r = m - 2.0 * ((0.5 * (absx - m)) % absy)
    return math.copysign(1.0, x) * r


@_jit
def continuous_error(e_prev, psi_ref, psi_in):
    """e = ψ_ref − ψ_in continued from the last instant's e_prev (rad): the wrapped error moves by far
    less than π between control instants."""
    return e_prev + remainder(psi_ref - psi_in - e_prev, TWO_PI)


@_jit
def _node_state(q, q_t, index, geometry, node):
    """Position (m) and velocity (m/s) of node 0 (the hub), 1 or 2 (the payloads): 3 + 3 floats."""
    k = 3 * node
    return (geometry[k] + q[index[k]], geometry[k + 1] + q[index[k + 1]], geometry[k + 2] + q[index[k + 2]],
            q_t[index[k]], q_t[index[k + 1]], q_t[index[k + 2]])


@_jit
def _radial_velocity(dx, dy, dz, vx, vy, vz):
    """d|d|/dt = d·ḋ/|d| (m/s)."""
    return (dx * vx + dy * vy + dz * vz) / math.sqrt(dx * dx + dy * dy + dz * dz)


@_jit
def spin_measurement(q, q_t, index, geometry):
    """(ψ_in, ψ̇_in, ξ̇): the inertial spin angle (rad) and rate (rad/s) of the hub → payload 1 line
    projected on the orbital plane, and the payloads' mean radial velocity (m/s).

    ``q``, ``q_t``: the ODE2 coordinates and velocities; ``index``: the hub's, payload 1's and payload 2's
    3 position coordinates in them; ``geometry``: their 9 reference positions, then P, Q, n. ψ_in is
    atan2(d·Q, d·P) and ψ̇_in = ((d × ḋ)·n)/|d|², both of d projected on the plane (as
    observables.plane_angle_and_rate). ξ̇ is d|d|/dt, the payloads' velocity relative to the rigidly
    spinning frame in which they sit at a fixed distance from the hub; not minus the reel rate: the reel's
    own motion would then feed back positively into the skyhook term.
    """
    hx, hy, hz, hvx, hvy, hvz = _node_state(q, q_t, index, geometry, 0)
    ax, ay, az, avx, avy, avz = _node_state(q, q_t, index, geometry, 1)
    bx, by, bz, bvx, bvy, bvz = _node_state(q, q_t, index, geometry, 2)
    Px, Py, Pz = geometry[9], geometry[10], geometry[11]
    Qx, Qy, Qz = geometry[12], geometry[13], geometry[14]
    nx, ny, nz = geometry[15], geometry[16], geometry[17]
    dx, dy, dz, vx, vy, vz = ax - hx, ay - hy, az - hz, avx - hvx, avy - hvy, avz - hvz    # hub → payload 1
    d_n = dx * nx + dy * ny + dz * nz
    d_dot_n = vx * nx + vy * ny + vz * nz
    px, py, pz = dx - d_n * nx, dy - d_n * ny, dz - d_n * nz                   # d in the plane
    wx, wy, wz = vx - d_dot_n * nx, vy - d_dot_n * ny, vz - d_dot_n * nz       # ḋ in the plane
    psi_in = math.atan2(px * Qx + py * Qy + pz * Qz, px * Px + py * Py + pz * Pz)
    rate = (((py * wz - pz * wy) * nx + (pz * wx - px * wz) * ny + (px * wy - py * wx) * nz)
            / (px * px + py * py + pz * pz))
    xi_dot = 0.0
    xi_dot += _radial_velocity(dx, dy, dz, vx, vy, vz)
    xi_dot += _radial_velocity(bx - hx, by - hy, bz - hz, bvx - hvx, bvy - hvy, bvz - hvz)   # hub → payload 2
    return psi_in, rate, xi_dot / 2


@_jit
def flc_lookup(table, inv_step, last_cell, K_e, K_ec, K_u, e, ec):
    """FLC output dL (m): the normalised Mamdani table (control/flc.py) bilinearly interpolated at the
    clipped K_e·e, K_ec·ec, times K_u. ``inv_step``: nodes per normalised unit; ``last_cell``: the last
    cell's index (an input of exactly 1 falls in it). A NaN input raises ValueError, as int() in Python."""
    x = K_e * e
    y = K_ec * ec
    if x != x or y != y:
        raise ValueError("cannot convert float NaN to integer")
    x = -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)
    y = -1.0 if y < -1.0 else (1.0 if y > 1.0 else y)
    fx = (x + 1.0) * inv_step
    fy = (y + 1.0) * inv_step
    i = min(int(fx), last_cell)
    j = min(int(fy), last_cell)
    tx = fx - i
    ty = fy - j
    u = ((1.0 - tx) * ((1.0 - ty) * table[i, j] + ty * table[i, j + 1])
         + tx * ((1.0 - ty) * table[i + 1, j] + ty * table[i + 1, j + 1]))
    return K_u * u


@_jit
def skyhook_smc(lam, phi, K, c0, k_axial, dt, e, ec, xi_dot, ec_dot, exact_rate, s_prev, has_s_prev):
    """SkyhookSMC (control/smc.py): ``(dL, s, s_dot, V, V_dot, u_smc, u_sky)``.

    s = ec + λ·e; ṡ = ec_dot + λ·ec if ``exact_rate``, else (s − s_prev)/dt if ``has_s_prev``, else NaN;
    u_smc = −K·tanh(s/φ), u_sky = −(c0/k_axial)·ξ̇, dL = u_smc + u_sky, V = s²/2, V̇ = s·ṡ.
    """
    s = ec + lam * e
    if exact_rate:
        s_dot = ec_dot + lam * ec
    elif has_s_prev:
        s_dot = (s - s_prev) / dt
    else:
        s_dot = math.nan
    u_smc = -K * math.tanh(s / phi)
    u_sky = -(c0 / k_axial) * xi_dot
    return u_smc + u_sky, s, s_dot, 0.5 * s * s, s * s_dot, u_smc, u_sky


@_jit
def blend(beta, u_flc, u_skyhook_smc):
    """HybridFSMC: β·u_FLC + (1 − β)·u_SkyhookSMC (m)."""
    return beta * u_flc + (1.0 - beta) * u_skyhook_smc


@_jit
def reel(u, dL_max, L0, rate_limit, L_hold, rate_hold, t_hold, t, dt):
    """``(dL_target, L_now, rate_cmd)``: the law's u bounded to ±dL_max, the held command at t, and the
    rate (bounded to ±rate_limit) that reaches L0 + dL_target in dt."""
    dL_target = -dL_max if u < -dL_max else (dL_max if u > dL_max else u)
    L_now = L_hold + rate_hold * (t - t_hold)
    rate_cmd = (L0 + dL_target - L_now) / dt
    rate_cmd = -rate_limit if rate_cmd < -rate_limit else (rate_limit if rate_cmd > rate_limit else rate_cmd)
    return dL_target, L_now, rate_cmd


@_jit
def instant(q, q_t, index, table, store, t, dt, psi_ref, psi_ref_dot):
    """One control instant at t (s), the hold lasting dt (s), towards the reference (ψ_ref, ψ̇_ref):
    measure, error, law, reel; updates ``store`` (the layout above) and returns the log row
    ``(t, e, ec, dL_target, s, V, V_dot, L_now, rate_cmd)`` (SpinUpController.LOG_FIELDS)."""
    psi_in, rate, xi_dot = spin_measurement(q, q_t, index, store[GEOMETRY:])
    e = continuous_error(store[E_PREV], psi_ref, psi_in)
    store[E_PREV] = e
    ec = psi_ref_dot - rate
    u_flc = flc_lookup(table, store[INV_STEP], int(store[LAST_CELL]), store[K_E], store[K_EC], store[K_U], e, ec)
    u_smc, s, s_dot, V, V_dot, _, _ = skyhook_smc(store[LAM], store[PHI], store[K_SWITCH], store[C0],
                                                  store[K_AXIAL], dt, e, ec, xi_dot, 0.0, False,
                                                  store[S_PREV], store[HAS_S_PREV] != 0.0)
    store[S_PREV] = s
    store[HAS_S_PREV] = 1.0
    u = blend(store[BETA], u_flc, u_smc)
    dL_target, L_now, rate_cmd = reel(u, store[DL_MAX], store[L0], store[RATE_LIMIT], store[L_HOLD],
                                      store[RATE_HOLD], store[T_HOLD], t, dt)
    store[L_HOLD] = L_now
    store[RATE_HOLD] = rate_cmd
    store[T_HOLD] = t
    return t, e, ec, dL_target, s, V, V_dot, L_now, rate_cmd
