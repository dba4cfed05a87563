"""Bounding lines and regions of free space around a convex polygon (Section 4.1.1).

Vertex ``v_i`` and edge ``e_i`` (from ``v_i`` to ``v_{i+1}``) of a
counter-clockwise convex polygon. The bounding line ``b_i`` is the ray from
``v_i`` along the bisector of the exterior angle, ``u_i ~ n_{i-1} + n_i``
(``n`` the outward unit normals). Region ``R_i`` lies beside ``e_i`` between
``b_i`` and ``b_{i+1}``. With ``h_j(x) = n_j . (x - v_j)`` the signed distance
to the line of ``e_j``,

    R_i = {h_i >= 0} & {h_i >= h_{i-1}} & {h_i >= h_{i+1}},

because the line of ``b_i`` is exactly where ``h_{i-1} = h_i``. Every region
is therefore three half-planes ``N . x >= c`` with unit normals ``N``, and a
closed region never meets the polygon's interior.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError
from ..polygon import Polygon

__all__ = ["ConvexGeometry", "convex_geometry"]


@dataclass(frozen=True)
class ConvexGeometry:
    """The bounding lines and region half-planes of a convex polygon.

    Attributes
    ----------
    polygon : Polygon
        The normalised counter-clockwise polygon.
    vertices : (n, 2) float
    normals : (n, 2) float
        Outward unit normal of each edge.
    ray_dirs : (n, 2) float
        Unit direction ``u_i`` of bounding line ``b_i`` (it starts at ``v_i``).
    half_normals : (n, 3, 2) float
        Unit inward normals of the three half-planes of each region:
        ``[edge e_i, bounding line b_i, bounding line b_{i+1}]``.
    half_offsets : (n, 3) float
        Offsets ``c``: region ``R_i`` is ``half_normals[i] @ x >= half_offsets[i]``.
    eps : float
        Absolute length tolerance of this polygon.
    """

    polygon: Polygon
    vertices: np.ndarray
    normals: np.ndarray
    ray_dirs: np.ndarray
    half_normals: np.ndarray
    half_offsets: np.ndarray
    eps: float

    @property
    def n(self) -> int:
        """Number of edges (and regions, and bounding lines)."""
        return int(self.vertices.shape[0])

    def region_slack(self, region: int | np.ndarray, points: np.ndarray) -> np.ndarray:
        """Signed distance of points into their regions (negative outside).

        Parameters
        ----------
        region : int or (...,) int
            Region index for every point.
        points : (..., 2) float

        Returns
        -------
        (...,) float
            ``min_k (N_k . x - c_k)`` over the region's three half-planes; it
            is 1-Lipschitz in the point.
        """
        N = self.half_normals[region]
        c = self.half_offsets[region]
        return (np.einsum("...kj,...j->...k", N, points) - c).min(axis=-1)

    def in_region(self, region: int | np.ndarray, points: np.ndarray) -> np.ndarray:
        """True where a point lies in its closed region (with the tolerance)."""
        return self.region_slack(region, points) >= -self.eps

    def point_region_distance(self, region: int, point: np.ndarray) -> float:
        """Euclidean distance from a point to a closed region (0 inside)."""
        p = np.asarray(point, dtype=float)
        if self.region_slack(region, p) >= 0:
            return 0.0
        i, j = region, (region + 1) % self.n
        a, b = self.vertices[i], self.vertices[j]
        return min(_to_segment(p, a, b), _to_ray(p, a, self.ray_dirs[i]), _to_ray(p, b, self.ray_dirs[j]))

    def region_distance(self, a: int, b: int) -> float:
        """Distance between two closed regions.

        A region's boundary is the edge and two rays, whose only end points
        are the edge's two vertices; the distance between two such convex
        sets is attained at an end point of a boundary piece of one of them.
        """
        ends_a = (self.vertices[a], self.vertices[(a + 1) % self.n])
        ends_b = (self.vertices[b], self.vertices[(b + 1) % self.n])
        return min(
            min(self.point_region_distance(b, p) for p in ends_a),
            min(self.point_region_distance(a, p) for p in ends_b),
        )


def _to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.hypot(*(p - a - t * ab)))


def _to_ray(p: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> float:
    t = max(float(np.dot(p - origin, direction)), 0.0)
    return float(np.hypot(*(p - origin - t * direction)))


def convex_geometry(polygon: Polygon) -> ConvexGeometry:
    """Build bounding lines and regions; refuse a non-convex polygon.

    Parameters
    ----------
    polygon : Polygon
        A normalised polygon (counter-clockwise, no collinear vertices).

    Returns
    -------
    ConvexGeometry

    Raises
    ------
    GeometryError
        ``not_convex`` naming the first reflex vertex.

    Examples
    --------
    >>> from solver.polygon import normalize_polygon
    >>> g = convex_geometry(normalize_polygon([(0, 0), (1, 0), (1, 1), (0, 1)])[0])
    >>> g.ray_dirs[0].round(3).tolist()
    [-0.707, -0.707]
    """
    reflex = np.flatnonzero(polygon.convexity < 0)
    if reflex.size:
        k = int(reflex[0])
        x, y = polygon.vertices[k]
        raise GeometryError(
            "not_convex",
            f"robust three-finger caging needs a convex polygon; vertex {k} at ({x:.6g}, {y:.6g}) is reflex",
            {"vertex": k, "point": [float(x), float(y)]},
        )
    v = polygon.vertices
    n_out = polygon.outward_normals
    prev_n = np.roll(n_out, 1, axis=0)
    next_n = np.roll(n_out, -1, axis=0)
    bis = prev_n + n_out
    ray_dirs = bis / np.linalg.norm(bis, axis=1)[:, None]

    # Half-plane normals pointing into R_i: the edge's outward normal, then the
    # two bisector lines (through v_i and v_{i+1}) oriented towards e_i.
    d_prev = n_out - prev_n
    d_next = n_out - next_n
    d_prev /= np.linalg.norm(d_prev, axis=1)[:, None]
    d_next /= np.linalg.norm(d_next, axis=1)[:, None]
    v_next = np.roll(v, -1, axis=0)
    half_normals = np.stack([n_out, d_prev, d_next], axis=1)
    half_offsets = np.stack(
        [
            (n_out * v).sum(axis=1),
            (d_prev * v).sum(axis=1),
            (d_next * v_next).sum(axis=1),
        ],
        axis=1,
    )
    return ConvexGeometry(
        polygon=polygon,
        vertices=v,
        normals=n_out,
        ray_dirs=ray_dirs,
        half_normals=half_normals,
        half_offsets=half_offsets,
        eps=polygon.eps,
    )
