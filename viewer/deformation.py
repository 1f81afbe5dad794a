"""Exaggerating the tether's elastic deformation about its rigid line, and its tension.

**Rigid line.** For each sub-span, the straight chord from the hub (the motor or rotor body)
to the sub-span's last tether point (the payload's inner face). A point x of that sub-span
(tether point, mass point or payload, offsets from the CoM) splits into its distance along
the chord, s = (x − hub)·u, and its lateral offset x − hub − s u. Its reference distance is
where uniform stretching would put it: s_ref = s_rim + f (s_end − s_rim), with f its fraction
of the chord at the run's first pose. Drawn with factor D:

    x_D = hub + u (s_ref + D (s − s_ref)) + D (x − hub − s u)

so D = 1 is the true pose, the chord's ends stay put, and bending (the chain's pendular
modes) and uneven stretch (its axial modes) grow D-fold, which makes metre-sized motion on a
50 km tether visible.

**Tension.** A segment between consecutive chain points k, k+1 of a sub-span stretches by
δ = axial_{k+1} − axial_k (``axial_*``: each point's distance along the chain minus the
unstretched one, docs/model.md §4; 0 at the rim), so its unstretched length is ℓ − δ and its
tension EA δ / (ℓ − δ) (none in compression when the tether is tension-only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .data import Geometry

HUB_NAMES = ("motor", "rotor")


@dataclass(frozen=True)
class ChainLayout:
    """Which points belong to which sub-span, and their fractions of the chord at the first pose."""

    hub: int                                     # body index of the hub
    spans: tuple[tuple[int, np.ndarray], ...]    # (sub-span, its tether point indices, rim first)
    tether_fraction: np.ndarray                  # (P,)
    body_span: np.ndarray                        # (B,) sub-span of each body (0: the hub and bodies on it)
    body_fraction: np.ndarray                    # (B,)


def _chord(hub: np.ndarray, tether: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, float, float]:
    u = tether[points[-1]] - hub
    u = u / np.linalg.norm(u)
    return u, float((tether[points[0]] - hub) @ u), float((tether[points[-1]] - hub) @ u)


def chain_layout(geometry: Geometry, body_offset_m: np.ndarray, tether_offset_m: np.ndarray | None) -> ChainLayout | None:
    """The layout from a pose with a tether (the run's first); None without a hub or a tether."""
    hub_index = next((geometry.body_index(n) for n in HUB_NAMES if geometry.body_index(n) is not None), None)
    if hub_index is None or tether_offset_m is None or geometry.tether_subspan is None:
        return None
    hub = body_offset_m[hub_index]
    spans, tether_fraction = [], np.zeros(len(tether_offset_m))
    body_span, body_fraction = np.zeros(len(body_offset_m), int), np.zeros(len(body_offset_m))
    rim_radius = 0.0
    for span in np.unique(geometry.tether_subspan):
        points = np.flatnonzero(geometry.tether_subspan == span)
        if len(points) < 2:
            continue
        u, s_rim, s_end = _chord(hub, tether_offset_m, points)
        if s_end - s_rim <= 0:
            continue
        spans.append((int(span), points))
        tether_fraction[points] = ((tether_offset_m[points] - hub) @ u - s_rim) / (s_end - s_rim)
        rim_radius = max(rim_radius, float(np.linalg.norm(tether_offset_m[points[0]] - hub)))
    if not spans:
        return None
    for i, x in enumerate(body_offset_m):
        rel = x - hub
        if i == hub_index or np.linalg.norm(rel) <= 1.01 * rim_radius:
            continue   # the hub, and a stator on it
        # the sub-span whose chord points most nearly at the body
        best = max(spans, key=lambda sp: rel @ _chord(hub, tether_offset_m, sp[1])[0])
        u, s_rim, s_end = _chord(hub, tether_offset_m, best[1])
        body_span[i] = best[0]
        body_fraction[i] = (rel @ u - s_rim) / (s_end - s_rim)
    return ChainLayout(hub_index, tuple(spans), tether_fraction, body_span, body_fraction)


def _exaggerate(x: np.ndarray, fraction: np.ndarray, hub: np.ndarray, u: np.ndarray, s_rim: float, s_end: float,
                factor: float) -> np.ndarray:
    rel = x - hub
    s = rel @ u
    s_ref = s_rim + fraction * (s_end - s_rim)
    lateral = rel - s[:, None] * u
    return hub + np.outer(s_ref + factor * (s - s_ref), u) + factor * lateral


def exaggerate_deformation(layout: ChainLayout | None, body_offset_m: np.ndarray, tether_offset_m: np.ndarray | None,
                           factor: float) -> tuple[np.ndarray, np.ndarray | None]:
    """Body and tether offsets with the elastic deformation scaled by ``factor`` (see the module doc);
    unchanged for factor 1, without a layout, or without a tether (after a release's cut)."""
    if layout is None or tether_offset_m is None or factor == 1.0:
        return body_offset_m, tether_offset_m
    hub = body_offset_m[layout.hub]
    body, tether = body_offset_m.copy(), tether_offset_m.copy()
    for span, points in layout.spans:
        if not np.isfinite(tether_offset_m[points]).all():     # a broken sub-span: nothing left to exaggerate
            continue
        u, s_rim, s_end = _chord(hub, tether_offset_m, points)
        tether[points] = _exaggerate(tether_offset_m[points], layout.tether_fraction[points], hub, u, s_rim, s_end,
                                     factor)
        on_span = np.flatnonzero(layout.body_span == span)
        if len(on_span):
            body[on_span] = _exaggerate(body_offset_m[on_span], layout.body_fraction[on_span], hub, u, s_rim, s_end,
                                        factor)
    return body, tether


def segment_tensions(tether_offset_m: np.ndarray, subspan: np.ndarray, axial_m: np.ndarray, axial_stiffness_N: float,
                     tension_only: bool = True) -> np.ndarray:
    """(S,) tension of each segment between consecutive points of a sub-span (see the module doc).

    ``axial_m`` holds each tether point's axial displacement (0 at the rims; NaN where unknown,
    which gives NaN); ``axial_stiffness_N`` is E·A."""
    k = np.flatnonzero(subspan[:-1] == subspan[1:])
    length = np.linalg.norm(tether_offset_m[k + 1] - tether_offset_m[k], axis=1)
    stretch = axial_m[k + 1] - axial_m[k]
    tension = axial_stiffness_N * stretch / (length - stretch)
    return np.maximum(tension, 0.0) if tension_only else tension
