"""The distance function over contact space, vectorised, whole or by row blocks.

Arrays are indexed by vertex and edge numbers and cover many nodes at once;
they feed the merge tree, the table of local minima and the full listings.
Blocks of rows keep memory bounded for large polygons.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..polygon import Polygon

__all__ = ["DistanceField", "distance_field", "field_rows", "rect_min_nodes"]


@dataclass
class DistanceField:
    """``d`` on the nodes, rectangle sides and rectangles of rows ``rows``.

    Attributes
    ----------
    rows : (r,) int
        Row indices (finger-1 vertex or edge) held.
    vv : (r, n) float
        ``d`` at VV(i, j).
    ve : (r, n) float
        ``d`` at VE(i, j) (vertex i, foot on edge j); ``inf`` where the foot
        is not strictly inside the edge.
    ev : (r, n) float
        ``d`` at EV(i, j) (foot of vertex j on edge i); ``inf`` likewise.
    side1, side1_arg : (r, n) float, (r, n) int8
        Minimum of ``d`` with finger 1 at vertex k and finger 2 on edge b (the
        side shared by rectangles (k - 1, b) and (k, b)), and which node attains
        it: 0 VV(k, b), 1 VV(k, b + 1), 2 VE(k, b).
    side2, side2_arg : (r, n) float, (r, n) int8
        Minimum with finger 1 on edge a and finger 2 at vertex k (shared by
        rectangles (a, k - 1) and (a, k)): 0 VV(a, k), 1 VV(a + 1, k), 2 EV(a, k).
    rect, rect_arg : (r, n) float, (r, n) int8
        Minimum over rectangle (a, b) and the side attaining it: 0 side1[a, b],
        1 side1[a + 1, b], 2 side2[a, b], 3 side2[a, b + 1].
    """

    rows: np.ndarray
    vv: np.ndarray
    ve: np.ndarray
    ev: np.ndarray
    side1: np.ndarray
    side1_arg: np.ndarray
    side2: np.ndarray
    side2_arg: np.ndarray
    rect: np.ndarray
    rect_arg: np.ndarray

    @property
    def n(self) -> int:
        return self.rect.shape[1]

    def core(self) -> DistanceField:
        """Drop the first row (the extra row ``start - 1`` of :func:`field_rows`)."""
        return DistanceField(
            *(
                a[1:]
                for a in (
                    self.rows,
                    self.vv,
                    self.ve,
                    self.ev,
                    self.side1,
                    self.side1_arg,
                    self.side2,
                    self.side2_arg,
                    self.rect,
                    self.rect_arg,
                )
            )
        )

    def side1_node(self, k: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Node ids attaining ``side1`` at local rows ``k`` (global vertex ``rows[k]``), columns ``b``."""
        n, g = self.n, self.rows[k]
        code = self.side1_arg[k, b]
        return np.select([code == 0, code == 1], [g * n + b, g * n + (b + 1) % n], n * n + g * n + b)

    def side2_node(self, a: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Node ids attaining ``side2`` at local rows ``a``, columns ``k``."""
        n, g = self.n, self.rows[a]
        code = self.side2_arg[a, k]
        return np.select([code == 0, code == 1], [g * n + k, ((g + 1) % n) * n + k], 2 * n * n + g * n + k)


def _basics(poly: Polygon, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """VV, VE and EV openings for the given rows, each (r, n)."""
    v, t, length, eps = poly.vertices, poly.tangents, poly.edge_lengths, poly.eps
    dx = v[rows, None, 0] - v[None, :, 0]
    dy = v[rows, None, 1] - v[None, :, 1]
    vv = np.hypot(dx, dy)
    # VE: foot of vertex rows[r] on edge j.
    along = dx * t[None, :, 0] + dy * t[None, :, 1]
    ve = np.abs(dx * t[None, :, 1] - dy * t[None, :, 0])
    ve[~((along > eps) & (along < length[None, :] - eps))] = np.inf
    # EV: foot of vertex j on edge rows[r]; (dx, dy) point from vertex j to the edge's start.
    tr = t[rows]
    along = -(dx * tr[:, None, 0] + dy * tr[:, None, 1])
    ev = np.abs(dx * tr[:, None, 1] - dy * tr[:, None, 0])
    ev[~((along > eps) & (along < length[rows, None] - eps))] = np.inf
    return vv, ve, ev


def field_rows(poly: Polygon, start: int, stop: int) -> DistanceField:
    """Distance field of rows ``start .. stop - 1`` plus row ``start - 1`` of ``rect``.

    Returns
    -------
    DistanceField
        ``rows`` is ``start - 1 .. stop - 1`` (mod n) for every array; the
        first row's sides and rectangle are complete, so that local-minimum
        tests of rows ``start ..`` can look at rectangle row ``i - 1``.
    """
    n = poly.n
    ext = np.arange(start - 1, stop + 1) % n
    vv, ve, ev = _basics(poly, ext)
    side1, side1_arg = _argmin(vv, np.roll(vv, -1, axis=1), ve)
    side2, side2_arg = _argmin(vv[:-1], vv[1:], ev[:-1])
    rect, rect_arg = _argmin(side1[:-1], side1[1:], side2, np.roll(side2, -1, axis=1))
    return DistanceField(
        ext[:-1], vv[:-1], ve[:-1], ev[:-1], side1[:-1], side1_arg[:-1], side2, side2_arg, rect, rect_arg
    )


def _argmin(*arrays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Elementwise minimum of equally shaped arrays and the index of the first attaining it.

    Pairwise, so that no stacked copy of all the arrays is made.
    """
    best = arrays[0].copy()
    arg = np.zeros(best.shape, dtype=np.int8)
    for k, a in enumerate(arrays[1:], start=1):
        lower = a < best
        np.copyto(best, a, where=lower)
        arg[lower] = k
    return best, arg


def distance_field(poly: Polygon) -> DistanceField:
    """The whole field, rows ``0 .. n - 1`` (row ``-1`` dropped).

    Notes
    -----
    Memory is about 70 bytes per vertex pair (1.8 GB at n = 5000).
    """
    return field_rows(poly, 0, poly.n).core()


def rect_min_nodes(poly: Polygon, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Minimum node of each rectangle (a, b), ties broken by node id.

    Parameters
    ----------
    a, b : (m,) int

    Returns
    -------
    (m,) int64
        The same node :meth:`ContactSpace.rectangle_min` returns.
    """
    n, nn = poly.n, poly.n * poly.n
    v, t, length, eps = poly.vertices, poly.tangents, poly.edge_lengths, poly.eps
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    a1, b1 = (a + 1) % n, (b + 1) % n
    ids, vals = [], []
    for i, j in ((a, b), (a1, b), (a, b1), (a1, b1)):
        ids.append(i * n + j)
        vals.append(np.hypot(*(v[i] - v[j]).T))
    for vert, edge, code in ((a, b, 1), (a1, b, 1), (b, a, 2), (b1, a, 2)):
        w = v[vert] - v[edge]
        along = np.einsum("ij,ij->i", w, t[edge])
        dist = np.abs(w[:, 0] * t[edge, 1] - w[:, 1] * t[edge, 0])
        ok = (along > eps) & (along < length[edge] - eps)
        ids.append(np.where(code == 1, nn + vert * n + edge, 2 * nn + edge * n + vert))
        vals.append(np.where(ok, dist, np.inf))
    ids_arr, vals_arr = np.stack(ids), np.stack(vals)
    order = np.lexsort((ids_arr, vals_arr), axis=0)[0]
    return ids_arr[order, np.arange(a.size)]
