"""Contact space of two fingers on a polygon: nodes, rectangles, their minima.

Contact space is the torus ``U = [0, L) x [0, L)`` of finger parameters
``(s1, s2)``; rectangle ``R_ab`` holds finger 1 on edge ``a`` and finger 2 on
edge ``b``. The nodes of the caging graph are

* ``VV(i, j)``: finger 1 at vertex ``i``, finger 2 at vertex ``j``;
* ``VE(i, j)``: finger 1 at vertex ``i``, finger 2 at the foot of the
  perpendicular from vertex ``i`` on edge ``j`` (only when the foot lies
  strictly inside the edge);
* ``EV(i, j)``: finger 1 at the foot of vertex ``j`` on edge ``i``, finger 2
  at vertex ``j``.

A node is an ``int``: ``kind * n * n + i * n + j`` with kind 0, 1, 2 for VV,
VE, EV. Everything here is O(1) per call so that a search can generate the
graph lazily as it expands nodes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..polygon import Polygon

if TYPE_CHECKING:  # the table module builds on this one
    from .minima import MinimaTable

__all__ = ["ContactSpace", "VV", "VE", "EV", "KIND_NAMES", "node_geometry", "finger_directions", "first_rectangle"]

VV, VE, EV = 0, 1, 2
KIND_NAMES = ("VV", "VE", "EV")


class ContactSpace:
    """Node and rectangle geometry of a polygon's two-finger contact space.

    Parameters
    ----------
    polygon : Polygon
        A normalised polygon.
    """

    def __init__(self, polygon: Polygon):
        self.polygon = polygon
        self.n = n = polygon.n
        self.nn = n * n
        self.eps = polygon.eps
        self._vx = polygon.vertices[:, 0].tolist()
        self._vy = polygon.vertices[:, 1].tolist()
        self._tx = polygon.tangents[:, 0].tolist()
        self._ty = polygon.tangents[:, 1].tolist()
        self._len = polygon.edge_lengths.tolist()
        self._arc = polygon.arc.tolist()
        self._rect: dict[int, tuple[int, list[int]]] = {}
        self._foot: dict[int, float | None] = {}
        self._value: dict[int, float] = {}
        self.minima_table: MinimaTable | None = (
            None  # set by minima.table_for: the per-object table of minima and tunnels
        )

    # -- encoding -------------------------------------------------------
    def node(self, kind: int, i: int, j: int) -> int:
        """Encode a node."""
        return kind * self.nn + i * self.n + j

    def decode(self, node: int) -> tuple[int, int, int]:
        """``(kind, i, j)`` of a node."""
        kind, rest = divmod(node, self.nn)
        i, j = divmod(rest, self.n)
        return kind, i, j

    # -- feet -------------------------------------------------------------
    def foot(self, vertex: int, edge: int) -> float | None:
        """Position along ``edge`` of the foot of ``vertex``, if strictly inside.

        Returns
        -------
        float or None
            Distance from the edge's start, or None when the foot is not
            farther than the length tolerance from both end points.
        """
        key = vertex * self.n + edge
        try:
            return self._foot[key]
        except KeyError:
            pass
        t = (self._vx[vertex] - self._vx[edge]) * self._tx[edge] + (self._vy[vertex] - self._vy[edge]) * self._ty[edge]
        out = t if self.eps < t < self._len[edge] - self.eps else None
        self._foot[key] = out
        return out

    def _foot_distance(self, vertex: int, edge: int) -> float:
        """Perpendicular distance from a vertex to the line of an edge."""
        return abs(
            (self._vx[vertex] - self._vx[edge]) * self._ty[edge] - (self._vy[vertex] - self._vy[edge]) * self._tx[edge]
        )

    # -- geometry of a node ---------------------------------------------------
    def points(self, node: int) -> tuple[float, float, float, float]:
        """Finger positions ``(x1, y1, x2, y2)`` of a node."""
        kind, i, j = self.decode(node)
        if kind == VV:
            return self._vx[i], self._vy[i], self._vx[j], self._vy[j]
        if kind == VE:
            t = self.foot(i, j)
            return self._vx[i], self._vy[i], self._vx[j] + t * self._tx[j], self._vy[j] + t * self._ty[j]
        t = self.foot(j, i)
        return self._vx[i] + t * self._tx[i], self._vy[i] + t * self._ty[i], self._vx[j], self._vy[j]

    def describe(self, node: int) -> tuple[int, int, int, float, float, float, float, float, float]:
        """``(kind, i, j, x1, y1, x2, y2, s1, s2)`` of a node in one decoding: what :meth:`decode`,
        :meth:`points` and :meth:`params` give, with the same operations (for answers listing many grasps)."""
        kind, rest = divmod(node, self.nn)
        i, j = divmod(rest, self.n)
        vx, vy, arc = self._vx, self._vy, self._arc
        if kind == VV:
            return kind, i, j, vx[i], vy[i], vx[j], vy[j], arc[i], arc[j]
        if kind == VE:
            t = self.foot(i, j)
            return kind, i, j, vx[i], vy[i], vx[j] + t * self._tx[j], vy[j] + t * self._ty[j], arc[i], arc[j] + t
        t = self.foot(j, i)
        return kind, i, j, vx[i] + t * self._tx[i], vy[i] + t * self._ty[i], vx[j], vy[j], arc[i] + t, arc[j]

    def params(self, node: int) -> tuple[float, float]:
        """Contact-space coordinates ``(s1, s2)`` of a node."""
        kind, i, j = self.decode(node)
        if kind == VV:
            return self._arc[i], self._arc[j]
        if kind == VE:
            return self._arc[i], self._arc[j] + self.foot(i, j)
        return self._arc[i] + self.foot(j, i), self._arc[j]

    def value(self, node: int) -> float:
        """Inter-finger distance ``d`` at a node."""
        try:
            return self._value[node]
        except KeyError:
            pass
        kind, rest = divmod(node, self.nn)
        i, j = divmod(rest, self.n)
        if kind == VV:
            d = math.hypot(self._vx[i] - self._vx[j], self._vy[i] - self._vy[j])
        elif kind == VE:
            d = self._foot_distance(i, j)
        else:
            d = self._foot_distance(j, i)
        self._value[node] = d
        return d

    def is_escape(self, node: int) -> bool:
        """Both fingers at the same vertex."""
        return node < self.nn and node % (self.n + 1) == 0

    # -- rectangles -----------------------------------------------------------
    def rectangles(self, node: int) -> tuple[tuple[int, int], ...]:
        """Rectangles ``(a, b)`` (finger 1 on edge a, finger 2 on edge b) holding the node."""
        kind, rest = divmod(node, self.nn)
        i, j = divmod(rest, self.n)
        n = self.n
        if kind == VV:
            ip, jp = (i - 1) % n, (j - 1) % n
            return ((ip, jp), (ip, j), (i, jp), (i, j))
        if kind == VE:
            return (((i - 1) % n, j), (i, j))
        return ((i, (j - 1) % n), (i, j))

    def rectangle_keys(self, node: int) -> tuple[int, ...]:
        """Flat keys ``a * n + b`` of the rectangles holding the node (as :meth:`rectangles`)."""
        n = self.n
        kind, rest = divmod(node, self.nn)
        i, j = divmod(rest, n)
        if kind == VV:
            ip, jp = (i - 1) % n * n, (j - 1) % n
            return (ip + jp, ip + j, i * n + jp, i * n + j)
        if kind == VE:
            return ((i - 1) % n * n + j, i * n + j)
        return (i * n + (j - 1) % n, i * n + j)

    def rectangle_entry(self, key: int) -> tuple[int, list[int]]:
        """``(minimum node, nodes)`` of the rectangle with flat key ``a * n + b``."""
        entry = self._rect.get(key)
        return entry if entry is not None else self._rectangle(*divmod(key, self.n))

    def touched_rectangles(self) -> list[tuple[int, int]]:
        """``(flat key, minimum node)`` of every rectangle evaluated so far."""
        return [(key, entry[0]) for key, entry in self._rect.items()]

    def rectangle_nodes(self, a: int, b: int) -> list[int]:
        """All nodes on the boundary of rectangle ``R_ab``: 4 corners and up to 4 feet."""
        return self._rectangle(a, b)[1]

    def rectangle_min(self, a: int, b: int) -> int:
        """The node of smallest ``d`` on ``R_ab`` (ties broken by node id).

        ``d`` is convex on a rectangle and its minimum (the distance between
        two segments) is attained at a corner or a foot, so it is a node.
        """
        return self._rectangle(a, b)[0]

    def _rectangle(self, a: int, b: int) -> tuple[int, list[int]]:
        """``(minimum node, nodes)`` of a rectangle, cached; node values are cached on the way."""
        key = a * self.n + b
        entry = self._rect.get(key)
        if entry is not None:
            return entry
        n, nn, eps = self.n, self.nn, self.eps
        vx, vy, tx, ty, length = self._vx, self._vy, self._tx, self._ty, self._len
        vals = self._value
        a1, b1 = (a + 1) % n, (b + 1) % n
        nodes = [a * n + b, a1 * n + b, a * n + b1, a1 * n + b1]
        ds = [math.hypot(vx[p] - vx[q], vy[p] - vy[q]) for p, q in ((a, b), (a1, b), (a, b1), (a1, b1))]
        # Feet: vertex a or a+1 on edge b (VE), vertex b or b+1 on edge a (EV).
        for vert, edge, node in (
            (a, b, nn + a * n + b),
            (a1, b, nn + a1 * n + b),
            (b, a, 2 * nn + a * n + b),
            (b1, a, 2 * nn + a * n + b1),
        ):
            wx, wy = vx[vert] - vx[edge], vy[vert] - vy[edge]
            t = wx * tx[edge] + wy * ty[edge]
            if eps < t < length[edge] - eps:
                nodes.append(node)
                ds.append(abs(wx * ty[edge] - wy * tx[edge]))
        best, best_d = nodes[0], ds[0]
        for v, d in zip(nodes, ds):
            vals[v] = d
            if d < best_d or (d == best_d and v < best):
                best, best_d = v, d
        entry = (best, nodes)
        self._rect[key] = entry
        return entry

    def is_local_min(self, node: int) -> bool:
        """True when the node is the minimum (ties included) of every rectangle it lies on.

        By convexity of ``d`` on each rectangle this is exactly a local minimum
        of ``d`` on the torus.
        """
        d = self.value(node)
        return all(self.value(self.rectangle_min(a, b)) >= d - self.eps for a, b in self.rectangles(node))

    def swapped(self, node: int) -> int:
        """The same placement with the fingers' roles exchanged."""
        kind, i, j = self.decode(node)
        return self.node((VV, EV, VE)[kind], j, i)

    def finger_features(self, node: int) -> tuple[tuple[str, int], tuple[str, int]]:
        """``(("vertex"|"edge", index), ...)`` for finger 1 and finger 2."""
        kind, i, j = self.decode(node)
        if kind == VV:
            return ("vertex", i), ("vertex", j)
        if kind == VE:
            return ("vertex", i), ("edge", j)
        return ("edge", i), ("vertex", j)


def node_geometry(space: ContactSpace, nodes: np.ndarray) -> tuple[np.ndarray, ...]:
    """Vectorised node geometry.

    Parameters
    ----------
    space : ContactSpace
    nodes : (m,) int

    Returns
    -------
    kind, i, j : (m,) int
    p1, p2 : (m, 2) float
        Finger positions.
    """
    poly = space.polygon
    nodes = np.asarray(nodes, dtype=np.int64)
    kind, rest = np.divmod(nodes, space.nn)
    i, j = np.divmod(rest, space.n)
    v, t = poly.vertices, poly.tangents
    p1 = v[i].copy()
    p2 = v[j].copy()
    ve, ev = kind == VE, kind == EV
    along = np.einsum("ij,ij->i", v[i[ve]] - v[j[ve]], t[j[ve]])
    p2[ve] = v[j[ve]] + along[:, None] * t[j[ve]]
    along = np.einsum("ij,ij->i", v[j[ev]] - v[i[ev]], t[i[ev]])
    p1[ev] = v[i[ev]] + along[:, None] * t[i[ev]]
    return kind, i, j, p1, p2


def finger_directions(space: ContactSpace, nodes: np.ndarray) -> tuple[np.ndarray, ...]:
    """Where each finger is and the direction from finger 1 to finger 2.

    Parameters
    ----------
    nodes : (m,) int

    Returns
    -------
    at_vertex1, index1, at_vertex2, index2 : (m,) bool, int, bool, int
        Each finger's feature: a vertex, or the relative interior of an edge.
    u : (m, 2) float
        Unit direction from finger 1 to finger 2.
    apart : (m,) bool
        The fingers are farther apart than the length tolerance.
    """
    kind, i, j, p1, p2 = node_geometry(space, nodes)
    w = p2 - p1
    d = np.linalg.norm(w, axis=1)
    return kind != EV, i, kind != VE, j, w / np.maximum(d, space.eps)[:, None], d > space.eps


def first_rectangle(space: ContactSpace, nodes: np.ndarray) -> np.ndarray:
    """Flat index ``a * n + b`` of the first rectangle of each node (as :meth:`ContactSpace.rectangles`)."""
    nodes = np.asarray(nodes, dtype=np.int64)
    kind, rest = np.divmod(nodes, space.nn)
    i, j = np.divmod(rest, space.n)
    a = np.where(kind == EV, i, (i - 1) % space.n)
    b = np.where(kind == VE, j, (j - 1) % space.n)
    return a * space.n + b
