"""The control instant's numba kernels (mmet_mb/control/kernels.py) against independent computations.

Truths used: CPython's math.remainder (the wrap numba lacks), numpy's atan2, cross and dot products for
the spin measurement, and the laws' Python entry points composed by hand with numpy's clip for the
reel. That whole runs are unchanged is tests/test_reference_results.py's job (a controlled run included).
"""

import math
import os
import struct
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from mmet_mb import Parameters, build
from mmet_mb.control import kernels
from mmet_mb.control.loop import make_law


def bits(x: float) -> int:
    return struct.unpack("<q", struct.pack("<d", x))[0]


finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=3000, deadline=None)
@given(x=finite, y=finite.filter(lambda y: y != 0.0))
@example(x=2.5, y=1.0).via("a tie: the even multiple 2, remainder +0.5")
@example(x=3.5, y=1.0).via("a tie: the even multiple 4, remainder -0.5")
@example(x=-2.5, y=1.0).via("a tie, negative x")
@example(x=3 * math.pi, y=2 * math.pi).via("near a tie at 2π")
@example(x=1e300, y=2 * math.pi).via("a huge quotient")
@example(x=-0.0, y=2 * math.pi).via("the sign of zero")
@example(x=5e-324, y=2 * math.pi).via("a subnormal")
def test_remainder_is_cpythons_bit_for_bit(x, y):
    assert bits(kernels.remainder(x, y)) == bits(math.remainder(x, y))


@settings(max_examples=1000, deadline=None)
@given(x=st.floats(-math.pi, math.pi))
@example(x=math.pi).via("the half-way point rounds to the even multiple 0")
@example(x=-math.pi)
def test_within_pi_the_wrap_is_the_identity(x):
    """|x| ≤ π (the float π) is within half of 2π: the remainder is x itself, exactly."""
    assert bits(kernels.remainder(x, kernels.TWO_PI)) == bits(x)


def test_remainder_special_values_as_python():
    assert math.isnan(kernels.remainder(math.nan, kernels.TWO_PI))
    for x in (math.inf, -math.inf):
        with pytest.raises(ValueError):
            math.remainder(x, kernels.TWO_PI)
        with pytest.raises(ValueError):
            kernels.remainder(x, kernels.TWO_PI)


def random_frame(rng):
    """A right-handed orthonormal P, Q, n (rows), from the QR factorisation of a random matrix."""
    basis, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(basis) < 0:
        basis[:, 2] *= -1
    return basis.T


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_spin_measurement_against_numpy(seed):
    """ψ_in = atan2(d_p·Q, d_p·P), ψ̇_in = (d_p × ḋ_p)·n / |d_p|² with d_p, ḋ_p the hub → payload 1
    line and its rate projected on the plane; ξ̇ the mean of d·ḋ/|d| of the two payloads. Positions of
    orbit size (7e6 m) with arms of 1e3–1e5 m, as in a run. The two computations round differently (numpy
    sums the products in its own order): 1e-12 relative, and 1e-13 rad on the angle, are ~1e3 ε."""
    rng = np.random.default_rng(seed)
    frame = random_frame(rng)
    n_coordinates = 40
    index = rng.permutation(n_coordinates)[:9].astype(np.int64)
    hub = rng.normal(size=3) * 7e6
    arms = [rng.normal(size=3) * 10 ** rng.uniform(3, 5) for _ in range(2)]
    reference = np.concatenate([hub, hub + arms[0], hub + arms[1]])
    q = rng.normal(size=n_coordinates) * 10.0
    q_t = rng.normal(size=n_coordinates) * 100.0
    geometry = np.concatenate([reference, frame.ravel()])
    psi_in, rate, xi_dot = kernels.spin_measurement(q, q_t, index, geometry)

    position = (reference + q[index]).reshape(3, 3)
    velocity = q_t[index].reshape(3, 3)
    P, Q, n = frame
    d, d_dot = position[1] - position[0], velocity[1] - velocity[0]
    d_p, d_dot_p = d - np.dot(d, n) * n, d_dot - np.dot(d_dot, n) * n
    assert psi_in == pytest.approx(np.arctan2(np.dot(d_p, Q), np.dot(d_p, P)), abs=1e-13)
    scale = np.linalg.norm(d_dot) / np.linalg.norm(d_p)
    assert rate == pytest.approx(np.dot(np.cross(d_p, d_dot_p), n) / np.dot(d_p, d_p), abs=1e-12 * scale)
    radial = [np.dot(position[k] - position[0], velocity[k] - velocity[0]) / np.linalg.norm(position[k] - position[0])
              for k in (1, 2)]
    assert xi_dot == pytest.approx(np.mean(radial), abs=1e-12 * np.abs(velocity).max())


@pytest.mark.parametrize("controller", ["flc", "smc", "fsmc"])
def test_the_loop_instant_is_the_laws_composed(controller):
    """At a few instants on the built scene's initial state, the loop's one kernel call equals the laws'
    Python entry points (a fresh law from the same parameters) fed the numpy measurement, with the bound
    and the rate limit by np.clip: the store carries every gain to its place."""
    p = Parameters()
    p.control.controller = controller
    p.control.reference_offset_rad = 0.2           # a lagging spin: the laws act from the first instant
    scene = build("discrete_flexible", p)
    hook, reference = scene.controller, scene.control_reference
    law = make_law(p.control, p.tether.axial_stiffness_N_m)
    q, q_t = scene.step_coordinates()
    position = (hook._reference + q[hook._index]).reshape(3, 3)
    velocity = q_t[hook._index].reshape(3, 3)
    d, d_dot = position[1] - position[0], velocity[1] - velocity[0]
    n = reference.normal
    d_p, d_dot_p = d - np.dot(d, n) * n, d_dot - np.dot(d_dot, n) * n
    psi_in = np.arctan2(np.dot(d_p, reference.Q), np.dot(d_p, reference.P))
    rate = np.dot(np.cross(d_p, d_dot_p), n) / np.dot(d_p, d_p)
    xi_dot = np.mean([np.dot(position[k] - position[0], velocity[k] - velocity[0])
                      / np.linalg.norm(position[k] - position[0]) for k in (1, 2)])
    L0, dL_max, rate_limit = p.tether.length_m, p.control.length_bound_fraction * p.tether.length_m, \
        p.control.rate_limit_m_s
    e, L, L_rate, t_hold = p.control.reference_offset_rad, L0, 0.0, 0.0
    for k in range(6):
        t, dt = float(k), 1.0
        law.smc.dt = dt
        hook._control(scene.mbs, t, dt)
        row = dict(zip(hook.LOG_FIELDS, hook._rows[-1]))
        psi_ref, psi_ref_dot = reference.at(t)
        e = e + math.remainder(psi_ref - psi_in - e, 2 * math.pi)
        ec = psi_ref_dot - rate
        u, _, (_, s, _, V, V_dot, _, _) = law.evaluate(e, ec, xi_dot)
        L = L + L_rate * (t - t_hold)
        L_rate, t_hold = np.clip((L0 + np.clip(u, -dL_max, dL_max) - L) / dt, -rate_limit, rate_limit), t
        expected = {"t": t, "e": e, "ec": ec, "u_ctrl": np.clip(u, -dL_max, dL_max), "s": s, "V": V,
                    "L_cmd": L, "reel_rate": L_rate}
        for name, value in expected.items():
            # the measurement's ~1e-13 rad (numpy's rounding, see above) through the gains: 1e-9 relative
            assert row[name] == pytest.approx(value, rel=1e-9, abs=1e-12), (controller, k, name)
        assert math.isnan(row["V_dot"]) == math.isnan(V_dot)


CHILD_ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}


def test_an_uncontrolled_run_does_not_import_numba():
    code = ("import sys; from mmet_mb import Parameters, build, simulate; "
            "simulate(build('discrete_flexible', Parameters()), 0.002, progress=False); "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], env=CHILD_ENV, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_kernels_work_without_a_writable_cache(tmp_path):
    """Only a cache directory that cannot be created (below a file): the kernels compile in the process,
    with a warning, and compute as usual."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    env = {**CHILD_ENV, "NUMBA_CACHE_DIR": str(blocker / "numba"),
           "NUMBA_CACHE_LOCATOR_CLASSES": "UserProvidedCacheLocator"}
    code = ("import math, warnings; warnings.simplefilter('always'); "
            "from mmet_mb.control import kernels; "
            "print(kernels.remainder(7.0, kernels.TWO_PI) == math.remainder(7.0, 2 * math.pi))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"
    assert out.stderr.count("numba cannot cache the control kernels") == 1
