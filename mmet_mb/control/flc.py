"""Mamdani fuzzy-logic controller for spin-up tracking (thesis ch. 8, docs/model.md §5.2).

Inputs are the spin tracking error ``e = psi_ref - psi_inertial`` (rad) and its
rate ``ec = de/dt`` (rad/s); the output is the tether length change ``dL`` (m)
added to L0 in the commanded unstretched sub-span length. A lagging spin
(e > 0) gives dL < 0: a shorter tether lowers the spin inertia and so raises
the spin rate.

The inference runs on a normalised universe [-1, 1] for every variable, so
the gains K_e, K_ec, K_u are the only link to physical units. That makes the
lookup table (``__call__``) independent of the gains: retuning a controller
is an attribute assignment, and tables are shared between instances.

The thesis' rule table and membership parameters are not available; the
ones here are project defaults, documented below. The gains have no defaults
here: they are ``ControlParams`` fields (mmet_mb/parameters.py).
"""

from __future__ import annotations

import functools
import types
import warnings

import numpy as np
import skfuzzy as fuzz
from skfuzzy import control as ctrl

from ..parameters import check_range
from .lazy import kernel

TERMS = ("NB", "NM", "NS", "ZE", "PS", "PM", "PB")

# Gaussian-combination membership functions (skfuzzy.gauss2mf, MATLAB gauss2mf)
# on the normalised universe: seven terms centred at -1, -2/3, ..., 1, each
# flat over +-PLATEAU_HALF_WIDTH and with Gaussian flanks of SIGMA. Neighbours
# cross at membership 0.57. Narrower flanks (SIGMA = 0.10, crossing 0.45) made
# the surface a staircase whose local slope along e varied 12:1 over
# |e_n| < 0.8; with these it varies within -1.2...-0.3 (4:1) and is -1.0 at
# the origin, so near zero the FLC acts like dL ~ -K_u*(K_e*e + K_ec*ec).
# The universe edge cuts NB and PB in half, which makes them the shoulders.
PLATEAU_HALF_WIDTH = 0.04  # normalised units
SIGMA = 0.12  # normalised units
TERM_CENTRES = np.linspace(-1.0, 1.0, len(TERMS))

# term -> (mean1, sigma1, mean2, sigma2), the argument order of skfuzzy.gauss2mf
MF_PARAMS: types.MappingProxyType = types.MappingProxyType({
    term: (float(c) - PLATEAU_HALF_WIDTH, SIGMA, float(c) + PLATEAU_HALF_WIDTH, SIGMA)
    for term, c in zip(TERMS, TERM_CENTRES)
})


def _rule_table() -> np.ndarray:
    # Mac Vicar-Whelan form: output term = -sat(e term + ec term), with terms
    # counted -3 (NB) ... +3 (PB). It is constant along anti-diagonals and odd
    # under (e, ec) -> (-e, -ec), which gives u(-e, -ec) = -u(e, ec).
    signed = np.arange(-3, 4)
    out = -np.clip(signed[:, None] + signed[None, :], -3, 3)
    return out + 3


RULE_TABLE = _rule_table()
RULE_TABLE.setflags(write=False)
"""Rule table: ``RULE_TABLE[i, j]`` is the index into TERMS of the output dL
for e term ``TERMS[i]`` (rows) and ec term ``TERMS[j]`` (columns)::

             ec:  NB  NM  NS  ZE  PS  PM  PB
        e = NB    PB  PB  PB  PB  PM  PS  ZE
        e = NM    PB  PB  PB  PM  PS  ZE  NS
        e = NS    PB  PB  PM  PS  ZE  NS  NM
        e = ZE    PB  PM  PS  ZE  NS  NM  NB
        e = PS    PM  PS  ZE  NS  NM  NB  NB
        e = PM    PS  ZE  NS  NM  NB  NB  NB
        e = PB    ZE  NS  NM  NB  NB  NB  NB

Lagging and falling further behind (e > 0, ec > 0) shortens hard (NB);
lagging but catching up (e > 0, ec < 0) eases off towards ZE.
"""
RULE_TABLE_LABELS = tuple(tuple(TERMS[k] for k in row) for row in RULE_TABLE)


def normalise(x: float | np.ndarray, gain: float, centre: float = 0.0):
    """Map a physical input onto the normalised universe [-1, 1].

    The thesis' three steps: (1) the scale factor ``gain`` = 2/(x_max - x_min)
    of the physical interval [x_min, x_max] (here 1/x_max, the intervals
    being symmetric), (2) scale: ``gain * x``, (3) shift by the scaled centre
    ``gain * centre`` of the interval (0 for symmetric intervals). Values
    outside the interval are clipped onto the universe edge.
    """
    return np.clip(gain * (x - centre), -1.0, 1.0)


def _universe(points: int) -> np.ndarray:
    return np.linspace(-1.0, 1.0, points)


def _term_mfs(universe: np.ndarray) -> np.ndarray:
    """Membership of every term sampled on ``universe``, shape (7, len)."""
    return np.array([fuzz.gauss2mf(universe, *MF_PARAMS[t]) for t in TERMS])


def _mamdani_normalised(en: np.ndarray, ecn: np.ndarray, universe_points: int) -> np.ndarray:
    """Vectorised Mamdani inference on normalised inputs of any equal shape.

    Same model as the scikit-fuzzy ControlSystem of ``evaluate_skfuzzy``:
    inputs fuzzified by linear interpolation of the sampled membership
    functions, min for AND and implication, max aggregation, centroid of the
    piecewise-linear aggregate. The one difference is that scikit-fuzzy adds
    the points where a cut crosses a membership function to the universe;
    here the aggregate is linear between samples, an O(dx^2) difference.
    """
    universe = _universe(universe_points)
    mfs = _term_mfs(universe)
    flat_e, flat_ec = np.ravel(en), np.ravel(ecn)
    mu_e = np.array([fuzz.interp_membership(universe, mf, flat_e) for mf in mfs])
    mu_ec = np.array([fuzz.interp_membership(universe, mf, flat_ec) for mf in mfs])

    # firing strength of rule (i, j), then the cut of each output term: the
    # max over the rules that conclude it
    firing = np.minimum(mu_e[:, None, :], mu_ec[None, :, :])  # (7, 7, n)
    cuts = np.zeros((len(TERMS), flat_e.size))
    for i in range(len(TERMS)):
        for j in range(len(TERMS)):
            k = RULE_TABLE[i, j]
            np.maximum(cuts[k], firing[i, j], out=cuts[k])

    aggregate = np.zeros((flat_e.size, universe.size))
    for k in range(len(TERMS)):
        np.maximum(aggregate, np.minimum(cuts[k][:, None], mfs[k][None, :]), out=aggregate)

    # exact centroid of a piecewise-linear function (as skfuzzy.defuzz)
    x1, x2 = universe[:-1], universe[1:]
    y1, y2 = aggregate[:, :-1], aggregate[:, 1:]
    area = 0.5 * (x2 - x1) * (y1 + y2)
    moment = (x2 - x1) * (x1 * (2.0 * y1 + y2) + x2 * (y1 + 2.0 * y2)) / 6.0
    u = moment.sum(axis=1) / area.sum(axis=1)
    return u.reshape(np.shape(en))


@functools.lru_cache(maxsize=8)
def _lookup_table(resolution: int, universe_points: int) -> np.ndarray:
    # Built once per (resolution, universe_points) and shared (read-only): the table is in normalised
    # units, so it does not depend on any controller's gains.
    nodes = np.linspace(-1.0, 1.0, resolution)
    en, ecn = np.meshgrid(nodes, nodes, indexing="ij")
    table = _mamdani_normalised(en, ecn, universe_points)
    table.setflags(write=False)
    return table


class FuzzyController:
    """Two-input Mamdani FLC, output dL (m) of the commanded sub-span length.

    Parameters
    ----------
    K_e : float
        Input gain of e, 1/rad (``control.K_e``): e = 1/K_e saturates the
        universe.
    K_ec : float
        Input gain of ec, s/rad (``control.K_ec``): ec = 1/K_ec saturates.
    K_u : float
        Output gain, m per normalised unit (``control.K_u``). Centroid
        defuzzification never reaches the universe edge: the largest output
        is 0.889*K_u, so K_u at the dL bound keeps the FLC inside it. The
        reel limits belong to the loop.
    resolution : int
        Nodes per normalised input axis of the lookup table used by
        ``__call__`` (default 101, a step of 0.02 on [-1, 1]).
    universe_points : int
        Samples of the normalised universe used by scikit-fuzzy and by the
        table build (default 201, a step of 0.01, SIGMA/12; doubling it
        moves the output by < 1e-4*K_u).

    The gains are required, their defaults and ranges live in ``ControlParams``
    (docs/model.md §5.5); they are plain attributes and can be changed at any
    time (the lookup table does not depend on them).
    """

    def __init__(self, K_e: float, K_ec: float, K_u: float, *, resolution: int = 101,
                 universe_points: int = 201):
        for name, value in (("K_e", K_e), ("K_ec", K_ec), ("K_u", K_u)):
            check_range(f"control.{name}", value, name)
        if resolution < 2 or universe_points < 2:
            raise ValueError("resolution and universe_points must be at least 2")
        self.K_e = float(K_e)
        self.K_ec = float(K_ec)
        self.K_u = float(K_u)
        self.resolution = int(resolution)
        self.universe_points = int(universe_points)
        self.mf_params = types.MappingProxyType({"e": MF_PARAMS, "ec": MF_PARAMS, "dL": MF_PARAMS})
        self.rule_table = RULE_TABLE
        self._table = _lookup_table(self.resolution, self.universe_points)
        self._inv_step = (self.resolution - 1) / 2.0  # nodes per normalised unit
        self._last_cell = self.resolution - 2
        self._simulation = None  # scikit-fuzzy system, built on first use

    # -- fast path ---------------------------------------------------------
    def __call__(self, e: float, ec: float) -> float:
        """dL (m) from the lookup table by bilinear interpolation (control/kernels.py, flc_lookup:
        the control loop's kernel runs the same function)."""
        return self._flc_lookup(self._table, self._inv_step, self._last_cell, self.K_e, self.K_ec, self.K_u,
                          float(e), float(ec))

    _flc_lookup = kernel("flc_lookup")      # numba on the first call, not at construction

    # -- reference path ----------------------------------------------------
    def _build_skfuzzy(self) -> ctrl.ControlSystemSimulation:
        universe = _universe(self.universe_points)
        e = ctrl.Antecedent(universe, "e")
        ec = ctrl.Antecedent(universe, "ec")
        dL = ctrl.Consequent(universe, "dL", defuzzify_method="centroid")
        for var in (e, ec, dL):
            for term in TERMS:
                var[term] = fuzz.gauss2mf(universe, *self.mf_params[var.label][term])
        # skfuzzy defaults: AND = fmin, implication = min (clip), aggregation = fmax
        rules = [ctrl.Rule(e[TERMS[i]] & ec[TERMS[j]], dL[TERMS[RULE_TABLE[i, j]]])
                 for i in range(len(TERMS)) for j in range(len(TERMS))]
        return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)

    def evaluate_skfuzzy(self, e: float, ec: float) -> float:
        """dL (m) by direct scikit-fuzzy evaluation (milliseconds; reference)."""
        if self._simulation is None:
            self._simulation = self._build_skfuzzy()
        sim = self._simulation
        sim.input["e"] = float(normalise(e, self.K_e))
        sim.input["ec"] = float(normalise(ec, self.K_ec))
        with warnings.catch_warnings():
            # scikit-fuzzy 0.5.0 calls np.maximum(a, b, out) positionally,
            # deprecated in numpy 2.x; harmless, and not ours to fix
            warnings.filterwarnings("ignore", "Passing more than 2 positional", DeprecationWarning)
            sim.compute()
        return self.K_u * float(sim.output["dL"])

    # -- for plots ---------------------------------------------------------
    def surface(self, n: int = 101) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Control surface on an n x n grid covering the normalised square.

        Returns ``(e, ec, dL)``, 2D arrays indexed [i_e, j_ec]: e in rad, ec in
        rad/s, dL in m, evaluated by the vectorised inference (not the table).
        """
        nodes = np.linspace(-1.0, 1.0, n)
        en, ecn = np.meshgrid(nodes, nodes, indexing="ij")
        dL = self.K_u * _mamdani_normalised(en, ecn, self.universe_points)
        return en / self.K_e, ecn / self.K_ec, dL

    def membership_functions(self, points: int | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Normalised universe and the membership of each term on it."""
        universe = _universe(points or self.universe_points)
        return universe, dict(zip(TERMS, _term_mfs(universe)))
