"""Capture regions of a caging set (thesis section 2.9, Fig. 2.14), as polygons.

A caging set around the grasp G (opening sigma_0) is a component C of ``{d < sigma}`` in
contact space; its projections on the two fingers' boundary parameters are boundary pieces
Gamma1 and Gamma2 (`solver.planar.extent`), the curves gamma_1 and gamma_2 of the thesis.
The regions drawn here are, with m = (sigma - sigma_0) / 2 (half the set's margin),

    R1 = {x outside B : dist(x, Gamma1) < m, dist(x, Gamma2) < sigma,
          dist(x, boundary minus Gamma1) >= m}

and R2 likewise with the roles swapped: each finger near its own piece and nearer to it than
to any other part of the boundary, within reach of the other finger's piece. This is the
thesis's picture (a band along gamma_1 bounded by the curve gamma'_2 at distance sigma from
gamma_2), cut to a band of width m. That it is a sufficient (inner) description is NOT
proven here: the thesis's own argument needs a technical condition (its reference [33]) that
is not checked. The regions are therefore verified by sampling (:func:`verify_regions`),
decided independently by the free-space placement query, and their status is "sampled"
with its counts: a failed sample is reported, never hidden. (Without the last condition,
sampling found placements beside the ends of Gamma1 that touch a neighbouring edge first
and escape: 21 of 10,000 on the U slot.)

Shapely buffers approximate arcs by chords from inside; the excluded band is buffered by a
radius grown so its chords clear m, so that approximation only shrinks the regions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from shapely.ops import substring

from ..polygon import Polygon

__all__ = ["boundary_pieces", "capture_regions", "verify_regions", "regions_json"]

_QUAD = 8
_CHORD = 1.0 / math.cos(math.pi / (4 * _QUAD))


def boundary_pieces(poly: Polygon, intervals: Sequence[Sequence[float]]) -> Any:
    """The boundary pieces ``s in [lo, hi]`` as a shapely MultiLineString."""
    ring = shapely.LineString(np.vstack([poly.vertices, poly.vertices[:1]]))
    parts = [substring(ring, float(lo), float(hi)) for lo, hi in intervals if hi > lo]
    parts = [p if p.geom_type == "LineString" else shapely.LineString([p.coords[0], p.coords[0]]) for p in parts]
    return shapely.MultiLineString(parts) if parts else shapely.MultiLineString()


def _complement(poly: Polygon, intervals: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
    length = float(poly.arc[-1] + poly.edge_lengths[-1])
    out, at = [], 0.0
    for lo, hi in sorted((float(a), float(b)) for a, b in intervals):
        if lo > at:
            out.append((at, lo))
        at = max(at, hi)
    if at < length:
        out.append((at, length))
    return out


def _region(
    poly: Polygon, own: Sequence[Sequence[float]], other: Sequence[Sequence[float]], sigma: float, margin: float
) -> Any:
    near_own = boundary_pieces(poly, own).buffer(margin, quad_segs=_QUAD)
    reach = boundary_pieces(poly, other).buffer(sigma, quad_segs=_QUAD)
    region = near_own.intersection(reach).difference(poly.shape)
    rest = boundary_pieces(poly, _complement(poly, own))
    if not rest.is_empty:
        # A finger as close to another part of the boundary as to its own piece may touch
        # that part first (seen in sampling beside the ends of the piece): leave it out.
        region = region.difference(rest.buffer(margin * _CHORD, quad_segs=_QUAD))
    return shapely.make_valid(region)


def capture_regions(poly: Polygon, caging_set: dict[str, Any]) -> dict[str, Any]:
    """The two capture regions of one caging set (``CagingSet`` dict with an ``extent``).

    Returns
    -------
    dict
        ``finger1``, ``finger2``: ``{"geojson", "area"}``; ``max_opening``; and the shapely
        geometries under ``shapes`` (not JSON: dropped by :func:`regions_json`).
    """
    sigma = float(caging_set["max_opening"])
    ext = caging_set["extent"]
    margin = 0.5 * (sigma - min(g["opening"] for g in caging_set["grasps"]))
    r1 = _region(poly, ext["finger1"], ext["finger2"], sigma, margin)
    r2 = _region(poly, ext["finger2"], ext["finger1"], sigma, margin)
    return {
        "max_opening": sigma,
        "finger1": {"geojson": shapely.geometry.mapping(r1), "area": float(r1.area)},
        "finger2": {"geojson": shapely.geometry.mapping(r2), "area": float(r2.area)},
        "shapes": (r1, r2),
    }


def _sample_in(region: Any, count: int, rng: np.random.Generator) -> np.ndarray:
    """Up to ``count`` points ``(k, 2)`` uniform in a region (rejection from its bounding box).

    At most 64 rounds: a sliver filling a tiny share of its box yields fewer points, not a hang.
    """
    minx, miny, maxx, maxy = region.bounds
    out: list[np.ndarray] = [np.zeros((0, 2))]
    have = 0
    for _ in range(64):
        if have >= count:
            break
        pts = rng.uniform((minx, miny), (maxx, maxy), size=(4 * count + 16, 2))
        pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]
        out.append(pts)
        have += len(pts)
    return np.concatenate(out)[:count]


def _same_grasp(poly: Polygon, a: dict[str, Any], grasps: list[dict[str, Any]]) -> bool:
    tol = 1e3 * poly.eps
    return any(
        abs(a["finger1"]["s"] - g["finger1"]["s"]) <= tol and abs(a["finger2"]["s"] - g["finger2"]["s"]) <= tol
        for g in grasps
    )


def _decide(poly: Polygon, tree: Any, p1: np.ndarray, p2: np.ndarray, caging_set: dict[str, Any]) -> bool:
    """Independently: is the placement caged below the set's limit, closing onto a grasp of the set?"""
    from ..planar.placement import cage_placement

    res = cage_placement(poly, p1, p2, tree=tree)
    return bool(
        res.caged
        and res.escape_opening >= caging_set["max_opening"] - poly.eps
        and res.immobilizing_grasp is not None
        and _same_grasp(poly, res.immobilizing_grasp, caging_set["grasps"])
    )


def verify_regions(
    poly: Polygon, tree: Any, caging_set: dict[str, Any], regions: dict[str, Any], samples: int, seed: int = 0
) -> dict[str, Any]:
    """Check the regions by sampling, and measure what share of the caging set they cover.

    Inner check: ``samples`` placements with p1 in R1, p2 in R2 and opening below the limit,
    each decided by the free-space placement query (`solver.planar.placement`): all must be
    caged below the limit and close onto a grasp of the set. Coverage: ``samples``
    placements with each finger within the set's margin (limit minus grasp opening) of its
    own boundary piece (outside the object, opening below the limit); of those the query
    finds in the set, the share with p1 in R1 and p2 in R2.

    Returns
    -------
    dict
        ``kind: "sampled"``, ``samples``, ``inside_ok`` / ``inside_total``, ``coverage``
        (None when the window held no caging placement), ``caging_in_window``.
    """
    rng = np.random.default_rng(seed)
    sigma = caging_set["max_opening"]
    r1, r2 = regions["shapes"]
    ok = total = 0
    if r1.area > 0 and r2.area > 0:
        a, b = _sample_in(r1, 4 * samples, rng), _sample_in(r2, 4 * samples, rng)
        a, b = a[: len(b)], b[: len(a)]
        close = np.flatnonzero(np.hypot(*(a - b).T) < sigma * (1 - 1e-9))[:samples]
        for k in close:
            total += 1
            ok += _decide(poly, tree, a[k], b[k], caging_set)
    ext = caging_set["extent"]
    reach = sigma - min(g["opening"] for g in caging_set["grasps"])
    w1 = boundary_pieces(poly, ext["finger1"]).buffer(reach).difference(poly.shape)
    w2 = boundary_pieces(poly, ext["finger2"]).buffer(reach).difference(poly.shape)
    caging = covered = 0
    if w1.area > 0 and w2.area > 0:
        a, b = _sample_in(w1, 4 * samples, rng), _sample_in(w2, 4 * samples, rng)
        a, b = a[: len(b)], b[: len(a)]
        close = np.flatnonzero(np.hypot(*(a - b).T) < sigma * (1 - 1e-9))[:samples]
        for k in close:
            if _decide(poly, tree, a[k], b[k], caging_set):
                caging += 1
                covered += bool(shapely.contains_xy(r1, *a[k]) and shapely.contains_xy(r2, *b[k]))
    return {
        "kind": "sampled",
        "samples": int(samples),
        "inside_ok": int(ok),
        "inside_total": int(total),
        "caging_in_window": int(caging),
        "coverage": covered / caging if caging else None,
    }


def regions_json(regions: dict[str, Any]) -> dict[str, Any]:
    """The regions without their shapely geometries."""
    return {k: v for k, v in regions.items() if k != "shapes"}
