"""Extent of a caging set in contact space, as intervals of each finger's ``s``.

A caging set is the component of ``{d < sigma}`` holding the target grasp.
It meets a rectangle ``R_ab`` exactly when the rectangle's minimum node lies
in the component, and inside ``R_ab`` it is the convex set ``{d < sigma}``.
Its projection on ``s1`` is therefore, per rectangle, the set of points of
edge ``a`` closer than ``sigma`` to segment ``b``: the union of two discs
around ``b``'s end points and a slab along ``b``, each an interval of ``s1``
in closed form.
"""

from __future__ import annotations

import numpy as np

from ..polygon import Polygon

__all__ = ["caging_extent"]


def _near_segment_interval(poly: Polygon, a: np.ndarray, b: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """Interval ``[lo, hi]`` (along edge ``a``) of points closer than sigma to edge ``b``.

    Parameters
    ----------
    a, b : (k,) int
        Edge pairs.

    Returns
    -------
    lo, hi : (k,) float
        Distances along edge ``a``; ``lo > hi`` means empty.
    """
    pa, ta, la = poly.vertices[a], poly.tangents[a], poly.edge_lengths[a]
    pb, tb, lb = poly.vertices[b], poly.tangents[b], poly.edge_lengths[b]
    lo = np.full(a.shape, np.inf)
    hi = np.full(a.shape, -np.inf)

    def merge(low_end: np.ndarray, high_end: np.ndarray) -> None:
        ok = low_end < high_end
        lo[ok] = np.minimum(lo[ok], low_end[ok])
        hi[ok] = np.maximum(hi[ok], high_end[ok])

    for q in (pb, pb + tb * lb[:, None]):
        # |pa + u ta - q|^2 < sigma^2  <=>  u^2 + 2 u w.ta + |w|^2 - sigma^2 < 0, w = pa - q
        w = pa - q
        half_b = np.einsum("ij,ij->i", w, ta)
        c = np.einsum("ij,ij->i", w, w) - sigma * sigma
        disc = half_b * half_b - c
        root = np.sqrt(np.maximum(disc, 0.0))
        u_lo, u_hi = -half_b - root, -half_b + root
        u_lo[disc <= 0] = np.inf
        merge(u_lo, u_hi)
    # Slab: perpendicular distance below sigma and foot inside edge b, both linear in u.
    w = pa - pb
    cross0 = w[:, 0] * tb[:, 1] - w[:, 1] * tb[:, 0]
    cross1 = ta[:, 0] * tb[:, 1] - ta[:, 1] * tb[:, 0]
    dot0 = np.einsum("ij,ij->i", w, tb)
    dot1 = np.einsum("ij,ij->i", ta, tb)
    u_lo, u_hi = np.full(a.shape, -np.inf), np.full(a.shape, np.inf)
    for c0, c1, low, high in ((cross0, cross1, -sigma, sigma), (dot0, dot1, 0.0, lb)):
        with np.errstate(divide="ignore", invalid="ignore"):
            u1 = (low - c0) / c1
            u2 = (high - c0) / c1
        flat = np.abs(c1) < poly.tol.angle
        inside = (c0 > low) & (c0 < high)
        u_lo = np.where(flat, np.where(inside, u_lo, np.inf), np.maximum(u_lo, np.minimum(u1, u2)))
        u_hi = np.where(flat, u_hi, np.minimum(u_hi, np.maximum(u1, u2)))
    merge(u_lo, u_hi)
    return np.maximum(lo, 0.0), np.minimum(hi, la)


def _union(starts: np.ndarray, ends: np.ndarray, eps: float) -> list[tuple[float, float]]:
    """Union of intervals, as disjoint sorted intervals (gaps up to ``eps`` closed)."""
    ok = starts < ends
    order = np.argsort(starts[ok], kind="stable")
    lo, hi = starts[ok][order], ends[ok][order]
    if lo.size == 0:
        return []
    reach = np.maximum.accumulate(hi)
    new = np.ones(lo.size, dtype=bool)
    new[1:] = lo[1:] > reach[:-1] + eps
    first = np.flatnonzero(new)
    last = np.append(first[1:] - 1, lo.size - 1)
    return list(zip(lo[first].tolist(), reach[last].tolist()))


def caging_extent(poly: Polygon, rectangles: np.ndarray, sigma: float) -> dict[str, list[tuple[float, float]]]:
    """Intervals of ``s1`` and ``s2`` covered by ``{d < sigma}`` on the given rectangles.

    Parameters
    ----------
    poly : Polygon
    rectangles : (k, 2) int
        Distinct rectangles ``(a, b)`` whose minimum node lies in the caging set.
    sigma : float
        The set's opening limit.

    Returns
    -------
    dict
        ``{"finger1": [(lo, hi), ...], "finger2": [...]}``, disjoint sorted
        intervals within ``[0, L]``.
    """
    rect = np.asarray(rectangles, dtype=np.int64).reshape(-1, 2)
    if rect.size == 0:
        return {"finger1": [], "finger2": []}
    out = {}
    for name, first, second in (("finger1", rect[:, 0], rect[:, 1]), ("finger2", rect[:, 1], rect[:, 0])):
        lo, hi = _near_segment_interval(poly, first, second, sigma)
        base = poly.arc[first]
        out[name] = _union(base + lo, base + hi, poly.eps)
    return out
