"""The geometric predicates of planar caging, each decided in one place.

* :func:`direction_free` — can a finger at a boundary feature move locally
  in a direction without entering the object?
* :func:`in_normal_cone` — is a direction in the cone of inward contact
  normals (a finger pushing that way is an equilibrium force)?
* :func:`cast_rays` — first boundary hit of segments leaving the boundary,
  ignoring the hit at each segment's own origin.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from ..polygon import Polygon

__all__ = ["direction_free", "in_normal_cone", "cast_rays"]


def _ccw_angle(ax: float, ay: float, bx: float, by: float) -> float:
    """Counter-clockwise angle from direction a to direction b, in [0, 2 pi)."""
    ang = math.atan2(ax * by - ay * bx, ax * bx + ay * by)
    return ang if ang >= 0.0 else ang + 2.0 * math.pi


def direction_free(poly: Polygon, feature: tuple[str, int], ux: float, uy: float) -> bool:
    """Whether a finger on ``feature`` can leave the boundary along unit ``(ux, uy)``.

    Parameters
    ----------
    poly : Polygon
    feature : ("vertex", i) or ("edge", j)
        Where the finger is (an edge means its relative interior).
    ux, uy : float
        Unit direction.

    Returns
    -------
    bool
        True only if the direction points strictly into the exterior, by
        more than the angle tolerance (tangent directions are not free).
    """
    tol = poly.tol.angle
    kind, k = feature
    if kind == "edge":
        nx, ny = poly.outward_normals[k]
        return ux * nx + uy * ny > tol
    ax, ay = poly.tangents[k - 1]
    bx, by = poly.tangents[k]
    # Around vertex k the exterior is the counter-clockwise sweep from the
    # incoming edge (pointing back) to the outgoing edge.
    wedge = _ccw_angle(-ax, -ay, bx, by)
    ang = _ccw_angle(-ax, -ay, ux, uy)
    return tol < ang < wedge - tol


def in_normal_cone(poly: Polygon, feature: tuple[str, int], ux: float, uy: float) -> bool:
    """Whether unit ``(ux, uy)`` lies in the cone of inward normals at ``feature``.

    At an edge the cone is the single inward normal; at a vertex it is the
    convex cone spanned by the inward normals of the two edges meeting there
    (the generalised contact normal of the thesis, Lemma 2.4.1).
    """
    tol = poly.tol.angle
    kind, k = feature
    if kind == "edge":
        nx, ny = poly.outward_normals[k]
        return ux * nx + uy * ny < -1.0 + tol
    c1x, c1y = -poly.outward_normals[k - 1]
    c2x, c2y = -poly.outward_normals[k]
    if c1x * c2y - c1y * c2x < 0.0:
        c1x, c1y, c2x, c2y = c2x, c2y, c1x, c1y
    span = _ccw_angle(c1x, c1y, c2x, c2y)
    ang = _ccw_angle(c1x, c1y, ux, uy)
    return ang <= span + tol or ang >= 2.0 * math.pi - tol


def cast_rays(poly: Polygon, origins: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First boundary hit along each segment ``origin -> target``.

    Parameters
    ----------
    poly : Polygon
    origins : (m, 2) float
        Segment starts (on the boundary; the hit there is ignored).
    targets : (m, 2) float
        Segment ends.

    Returns
    -------
    t : (m,) float
        Fraction of the segment at the first hit beyond the origin
        (``inf`` when nothing is hit, which cannot happen when the target is
        on the boundary).
    edge : (m,) int
        Edge hit first (-1 when none).
    """
    origins = np.atleast_2d(np.asarray(origins, dtype=np.float64))
    targets = np.atleast_2d(np.asarray(targets, dtype=np.float64))
    m = origins.shape[0]
    t_best = np.full(m, np.inf)
    e_best = np.full(m, -1, dtype=np.int64)
    if m == 0:
        return t_best, e_best
    lines = shapely.linestrings(np.stack([origins, targets], axis=1))
    ray_idx, edge_idx = poly.edge_tree.query(lines, predicate="intersects")
    if ray_idx.size == 0:
        return t_best, e_best
    p = origins[ray_idx]
    r = targets[ray_idx] - p
    q = poly.vertices[edge_idx]
    s = poly.edge_vectors[edge_idx]
    qp = q - p
    denom = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    rr = np.einsum("ij,ij->i", r, r)
    length = np.sqrt(rr)
    # Transversal crossings: the classic two-segment parametrisation.
    with np.errstate(divide="ignore", invalid="ignore"):
        t_cross = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / denom
    # Collinear overlaps: the entry point is the nearer edge end point (or the origin).
    t0 = np.einsum("ij,ij->i", qp, r) / rr
    t1 = np.einsum("ij,ij->i", qp + s, r) / rr
    parallel = np.abs(denom) <= poly.tol.angle * length * poly.edge_lengths[edge_idx]
    t_par = np.where(np.minimum(t0, t1) > 0.0, np.minimum(t0, t1), np.maximum(t0, t1))
    t = np.where(parallel, t_par, t_cross)
    skip = poly.eps / np.maximum(length, poly.eps)
    t = np.where(np.isfinite(t) & (t > skip), t, np.inf)
    order = np.lexsort((t, ray_idx))
    ray_sorted = ray_idx[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = ray_sorted[1:] != ray_sorted[:-1]
    sel = order[first]
    t_best[ray_idx[sel]] = t[sel]
    e_best[ray_idx[sel]] = np.where(np.isfinite(t[sel]), edge_idx[sel], -1)
    return t_best, e_best
