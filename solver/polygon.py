"""Planar polygon validation, normalisation and boundary parametrisation.

The solver works on a simple polygon given counter-clockwise, without a
repeated closing vertex, without duplicate or collinear vertices. Every
change made on the way in is reported, so that a client can map its own
vertex indices onto the normalised ones.

Examples
--------
>>> poly, report = normalize_polygon([(0, 0), (0, 1), (1, 1), (1, 0), (0, 0)])
>>> poly.n, [c["kind"] for c in report.changes]
(4, ['closing_vertex_removed', 'orientation_reversed'])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike
from shapely.validation import explain_validity

from .errors import GeometryError
from .tolerance import TOL, Tolerance

__all__ = ["Polygon", "NormalizationReport", "normalize_polygon"]


@dataclass
class NormalizationReport:
    """What normalisation changed and what it noticed.

    Attributes
    ----------
    changes : list of dict
        One entry per change, each with a ``kind`` (``closing_vertex_removed``,
        ``duplicate_vertex_removed``, ``collinear_vertex_removed``,
        ``orientation_reversed``) and the input indices concerned.
    index_map : list of int or None
        For every input vertex, its index in the normalised polygon, or None
        if it was removed.
    holes_ignored : int
        Number of interior rings dropped (fingers stay outside the object).
    """

    changes: list[dict[str, Any]] = field(default_factory=list)
    index_map: list[int | None] = field(default_factory=list)
    holes_ignored: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "changes": self.changes,
            "index_map": self.index_map,
            "holes_ignored": self.holes_ignored,
        }


class Polygon:
    """A normalised simple polygon and its arc-length parametrisation.

    Parameters
    ----------
    vertices : (n, 2) float
        Counter-clockwise vertices, no closing repeat, no duplicates.
    tol : Tolerance, optional
        Tolerances; lengths are taken relative to :attr:`scale`.

    Notes
    -----
    Edge ``i`` runs from vertex ``i`` to vertex ``(i + 1) % n``; the boundary
    parameter ``s`` is arc length from vertex 0, ``s in [0, L)``.
    """

    def __init__(self, vertices: np.ndarray, tol: Tolerance = TOL):
        v = np.ascontiguousarray(vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
            raise GeometryError("too_few_vertices", "a polygon needs at least 3 vertices")
        self.vertices = v
        self.tol = tol
        self.n = v.shape[0]
        nxt = np.roll(v, -1, axis=0)
        self.edge_vectors = nxt - v
        self.edge_lengths = np.hypot(self.edge_vectors[:, 0], self.edge_vectors[:, 1])
        self.tangents = self.edge_vectors / self.edge_lengths[:, None]
        # Counter-clockwise boundary: the interior is to the left of each edge.
        self.outward_normals = np.column_stack([self.tangents[:, 1], -self.tangents[:, 0]])
        self.arc = np.concatenate([[0.0], np.cumsum(self.edge_lengths)[:-1]])
        self.perimeter = float(self.edge_lengths.sum())
        lo, hi = v.min(axis=0), v.max(axis=0)
        self.scale = float(np.hypot(*(hi - lo)))
        self.eps = tol.length(self.scale)

    @cached_property
    def convexity(self) -> np.ndarray:
        """(n,) int: +1 convex vertex, -1 reflex vertex, 0 straight."""
        t_in = np.roll(self.tangents, 1, axis=0)
        cross = t_in[:, 0] * self.tangents[:, 1] - t_in[:, 1] * self.tangents[:, 0]
        out = np.zeros(self.n, dtype=np.int8)
        out[cross > self.tol.angle] = 1
        out[cross < -self.tol.angle] = -1
        return out

    @cached_property
    def shape(self) -> shapely.Polygon:
        """The polygon as a shapely geometry."""
        return shapely.Polygon(self.vertices)

    @cached_property
    def edge_tree(self) -> shapely.STRtree:
        """Spatial index of the edges (edge ``i`` is tree item ``i``)."""
        segs = np.stack([self.vertices, np.roll(self.vertices, -1, axis=0)], axis=1)
        return shapely.STRtree(shapely.linestrings(segs))

    def point_at(self, s: ArrayLike) -> np.ndarray:
        """Boundary points at arc-length parameters.

        Parameters
        ----------
        s : (m,) float or float
            Arc-length parameters, taken modulo the perimeter.

        Returns
        -------
        (m, 2) float or (2,) float
        """
        s_arr = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        edge = np.clip(np.searchsorted(self.arc, s_arr, side="right") - 1, 0, self.n - 1)
        local = s_arr - self.arc[edge]
        return self.vertices[edge] + self.tangents[edge] * local[..., None]

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest boundary point of each query point.

        Parameters
        ----------
        points : (m, 2) float

        Returns
        -------
        s : (m,) float
            Arc-length parameter of the nearest boundary point.
        distance : (m,) float
            Distance from the query point to the boundary.
        edge : (m,) int
            Edge holding the nearest point.
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        rel = p[:, None, :] - self.vertices[None, :, :]
        t = np.einsum("mnk,nk->mn", rel, self.tangents)
        t = np.clip(t, 0.0, self.edge_lengths[None, :])
        foot = self.vertices[None, :, :] + t[..., None] * self.tangents[None, :, :]
        dist = np.hypot(*(p[:, None, :] - foot).transpose(2, 0, 1))
        edge = np.argmin(dist, axis=1)
        rows = np.arange(p.shape[0])
        s = np.mod(self.arc[edge] + t[rows, edge], self.perimeter)
        return s, dist[rows, edge], edge


def _as_array(coords: Any) -> np.ndarray:
    try:
        arr = np.asarray(coords, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GeometryError("bad_coordinates", f"coordinates are not numbers: {exc}") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise GeometryError("bad_coordinates", f"expected a list of (x, y) pairs, got an array of shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise GeometryError(
            "non_finite_coordinate",
            f"vertex {int(bad[0])} has a non-finite coordinate",
            {"vertex": int(bad[0])},
        )
    return arr


def normalize_polygon(
    coords: Sequence[Sequence[float]] | np.ndarray,
    holes: int = 0,
    tol: Tolerance = TOL,
) -> tuple[Polygon, NormalizationReport]:
    """Validate and normalise an outer ring into a :class:`Polygon`.

    Parameters
    ----------
    coords : (m, 2) float
        The ring, in either orientation, closed or not.
    holes : int, optional
        Number of interior rings the caller dropped (reported only).
    tol : Tolerance, optional

    Returns
    -------
    polygon : Polygon
    report : NormalizationReport

    Raises
    ------
    GeometryError
        ``non_finite_coordinate``, ``too_few_vertices``, ``self_intersection``
        (with the point) or ``zero_area``.
    """
    arr = _as_array(coords)
    report = NormalizationReport(holes_ignored=int(holes))
    idx = list(range(arr.shape[0]))
    if arr.shape[0] == 0:
        raise GeometryError("too_few_vertices", "the polygon has no vertices")
    span = arr.max(axis=0) - arr.min(axis=0)
    eps = tol.length(float(np.hypot(*span)))

    if arr.shape[0] > 1 and np.hypot(*(arr[-1] - arr[0])) <= eps:
        report.changes.append({"kind": "closing_vertex_removed", "input_vertex": idx[-1]})
        idx.pop()

    idx = _drop_duplicates(arr, idx, eps, report)
    if len(idx) < 3:
        raise GeometryError(
            "too_few_vertices",
            f"the polygon has {len(idx)} distinct vertices; at least 3 are needed",
            {"distinct_vertices": len(idx)},
        )

    pts = arr[idx] - arr[idx].mean(axis=0)
    if np.linalg.svd(pts, compute_uv=False)[-1] <= eps:
        raise GeometryError("zero_area", "the polygon has zero area: all its vertices are on one line")
    ring = shapely.Polygon(arr[idx])
    if not ring.is_valid:
        reason = explain_validity(ring)
        where = _validity_point(reason)
        raise GeometryError("self_intersection", f"the polygon boundary is not simple: {reason}", where)
    area = ring.area
    if area <= eps * eps or area <= tol.rel * float(np.hypot(*span)) ** 2:
        raise GeometryError("zero_area", "the polygon has zero area", {"area": float(area)})

    if shapely.Polygon(arr[idx]).exterior.is_ccw is False:
        report.changes.append({"kind": "orientation_reversed"})
        idx = idx[::-1]

    idx = _drop_collinear(arr, idx, tol, report)
    if len(idx) < 3:
        raise GeometryError("zero_area", "the polygon has zero area")

    report.index_map = [None] * arr.shape[0]
    for new, old in enumerate(idx):
        report.index_map[old] = new
    return Polygon(arr[idx], tol), report


def _drop_duplicates(arr: np.ndarray, idx: list[int], eps: float, report: NormalizationReport) -> list[int]:
    kept: list[int] = []
    for i in idx:
        if kept and np.hypot(*(arr[i] - arr[kept[-1]])) <= eps:
            report.changes.append({"kind": "duplicate_vertex_removed", "input_vertex": i, "same_as": kept[-1]})
            continue
        kept.append(i)
    while len(kept) > 1 and np.hypot(*(arr[kept[-1]] - arr[kept[0]])) <= eps:
        report.changes.append({"kind": "duplicate_vertex_removed", "input_vertex": kept[-1], "same_as": kept[0]})
        kept.pop()
    return kept


def _drop_collinear(arr: np.ndarray, idx: list[int], tol: Tolerance, report: NormalizationReport) -> list[int]:
    """Remove vertices where the boundary goes straight on.

    A straight vertex adds contact-space nodes that are never critical; it is
    removed so that re-subdividing an edge cannot change node counts.
    """
    kept = list(idx)
    changed = True
    while changed and len(kept) > 3:
        changed = False
        pts = arr[kept]
        prev = np.roll(pts, 1, axis=0)
        nxt = np.roll(pts, -1, axis=0)
        a = pts - prev
        b = nxt - pts
        la = np.hypot(a[:, 0], a[:, 1])
        lb = np.hypot(b[:, 0], b[:, 1])
        cross = (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]) / (la * lb)
        dot = (a * b).sum(axis=1)
        straight = np.flatnonzero((np.abs(cross) <= tol.angle) & (dot > 0))
        if straight.size:
            k = int(straight[0])
            report.changes.append({"kind": "collinear_vertex_removed", "input_vertex": kept[k]})
            kept.pop(k)
            changed = True
    return kept


def _validity_point(reason: str) -> dict[str, Any]:
    """Extract the ``[x y]`` point shapely names in its validity explanation."""
    if "[" in reason and "]" in reason:
        inner = reason[reason.index("[") + 1 : reason.index("]")].split()
        try:
            return {"point": [float(inner[0]), float(inner[1])]}
        except (ValueError, IndexError):
            return {}
    return {}
