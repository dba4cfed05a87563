"""The geometric predicates of planar caging, each decided in one place.

* :func:`direction_free` — can a finger at a boundary feature move locally
  in a direction without entering the object?
* :func:`in_normal_cone` — is a direction in the cone of inward contact
  normals (a finger pushing that way is an equilibrium force)?
* :func:`cast_rays` — first boundary hit of segments leaving the boundary,
  ignoring the hit at each segment's own origin.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..polygon import Polygon

__all__ = ["direction_free", "in_normal_cone", "cast_rays"]


def _ccw_angle(ax, ay, bx, by):
    """Counter-clockwise angle from direction a to direction b, in [0, 2 pi) (arrays)."""
    ang = np.arctan2(ax * by - ay * bx, ax * bx + ay * by)
    return np.where(ang >= 0.0, ang, ang + 2.0 * np.pi)


def direction_free(poly: Polygon, at_vertex: np.ndarray, index: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Whether a finger can leave the boundary along each unit direction.

    Parameters
    ----------
    poly : Polygon
    at_vertex : (m,) bool
        True where the finger is at vertex ``index``, False where it is in the
        relative interior of edge ``index``.
    index : (m,) int
    u : (m, 2) float
        Unit directions.

    Returns
    -------
    (m,) bool
        True only where the direction points strictly into the exterior, by
        more than the angle tolerance (tangent directions are not free).
    """
    tol = poly.tol.angle
    index = np.asarray(index, dtype=np.int64)
    normal = poly.outward_normals[index]
    edge_free = np.einsum("ij,ij->i", u, normal) > tol
    a = poly.tangents[(index - 1) % poly.n]
    b = poly.tangents[index]
    # Around a vertex the exterior is the counter-clockwise sweep from the
    # incoming edge (pointing back) to the outgoing edge.
    wedge = _ccw_angle(-a[:, 0], -a[:, 1], b[:, 0], b[:, 1])
    ang = _ccw_angle(-a[:, 0], -a[:, 1], u[:, 0], u[:, 1])
    vertex_free = (ang > tol) & (ang < wedge - tol)
    return np.where(at_vertex, vertex_free, edge_free)


def in_normal_cone(poly: Polygon, at_vertex: np.ndarray, index: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Whether each unit direction lies in the cone of inward normals at its feature.

    At an edge the cone is the single inward normal; at a vertex it is the
    convex cone spanned by the inward normals of the two edges meeting there
    (the generalised contact normal of the thesis, Lemma 2.4.1).

    Parameters and returns as :func:`direction_free`.
    """
    tol = poly.tol.angle
    index = np.asarray(index, dtype=np.int64)
    edge_in = np.einsum("ij,ij->i", u, poly.outward_normals[index]) < -1.0 + tol
    c1 = -poly.outward_normals[(index - 1) % poly.n]
    c2 = -poly.outward_normals[index]
    swap = (c1[:, 0] * c2[:, 1] - c1[:, 1] * c2[:, 0]) < 0.0
    lo = np.where(swap[:, None], c2, c1)
    hi = np.where(swap[:, None], c1, c2)
    span = _ccw_angle(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    ang = _ccw_angle(lo[:, 0], lo[:, 1], u[:, 0], u[:, 1])
    vertex_in = (ang <= span + tol) | (ang >= 2.0 * np.pi - tol)
    return np.where(at_vertex, vertex_in, edge_in)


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
