"""The local minima of ``d`` over contact space and their tunnel edges.

A node is a local minimum exactly when it is the minimum (ties included) of
every rectangle it lies on (``d`` is convex on each rectangle). A local
minimum where neither finger can move toward the other is a candidate
immobilizing grasp; at the others a finger retracts along the segment toward
the other finger until it hits the boundary, which gives a tunnel edge
(Algorithm 2.2). Tunnel edges are edges of the augmented caging graph like
any other — a search may need to cross one from its low end — so the table
is computed for the whole polygon, by row blocks of bounded memory, once
per object.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..polygon import Polygon
from .contact import EV, VE, VV, ContactSpace, finger_directions, node_geometry
from .fields import DistanceField, field_rows, rect_min_nodes
from .predicates import cast_rays, direction_free

__all__ = ["MinimaTable", "block_minima", "build_minima_table", "minima_table", "table_for"]

_BLOCK_CELLS = 4_000_000


def block_nodes(f: DistanceField) -> int:
    """Number of nodes (VV, VE, EV) in the core rows of a field block."""
    return int(f.vv[1:].size + np.isfinite(f.ve[1:]).sum() + np.isfinite(f.ev[1:]).sum())


def block_minima(f: DistanceField, eps: float) -> np.ndarray:
    """Node ids of local minima (``d > eps``) in the core rows of a field block.

    Parameters
    ----------
    f : DistanceField
        From :func:`field_rows` (first row is the extra row ``start - 1``),
        or :func:`distance_field` extended the same way.
    eps : float

    Returns
    -------
    (m,) int64
    """
    n = f.n
    rows = f.rows[1:]
    r, r_up = f.rect[1:], f.rect[:-1]  # rectangles (i, j) and (i - 1, j)
    r_left = np.roll(r, 1, axis=1)  # (i, j - 1)
    r_diag = np.roll(r_up, 1, axis=1)  # (i - 1, j - 1)
    vv, ve, ev = f.vv[1:], f.ve[1:], f.ev[1:]
    masks = (
        (vv <= np.minimum(np.minimum(r, r_up), np.minimum(r_left, r_diag)) + eps) & (vv > eps),
        np.isfinite(ve) & (ve <= np.minimum(r, r_up) + eps) & (ve > eps),
        np.isfinite(ev) & (ev <= np.minimum(r, r_left) + eps) & (ev > eps),
    )
    out = []
    for kind, m in zip((VV, VE, EV), masks):
        li, j = np.nonzero(m)
        out.append(kind * n * n + rows[li] * n + j)
    return np.concatenate(out).astype(np.int64)


@dataclass
class MinimaTable:
    """Local minima of a polygon's contact space and its tunnel edges.

    Attributes
    ----------
    minima : (m,) int64
        Every local minimum off the diagonal.
    candidates : (k,) int64
        The local minima where neither finger is free (immobilizing unless a
        tie plateau leads lower, see ``CagingGraph2D.is_immobilizing``).
    tunnel_src, tunnel_dst : (t,) int64
        Tunnel edges: start (a non-feasible local minimum) and end node.
    nodes_total : int
        Nodes of the whole caging graph.
    """

    minima: np.ndarray
    candidates: np.ndarray
    tunnel_src: np.ndarray
    tunnel_dst: np.ndarray
    nodes_total: int
    _adjacent: dict[int, list[int]] = field(default_factory=dict, repr=False)
    _candidate_set: frozenset = field(default_factory=frozenset, repr=False)

    def __post_init__(self) -> None:
        for s, d in zip(self.tunnel_src.tolist(), self.tunnel_dst.tolist()):
            self._adjacent.setdefault(s, []).append(d)
            self._adjacent.setdefault(d, []).append(s)
        self._candidate_set = frozenset(self.candidates.tolist())

    def tunnels_at(self, node: int) -> list[int]:
        """Nodes joined to ``node`` by a tunnel edge, in either direction."""
        return self._adjacent.get(node, [])

    def is_candidate(self, node: int) -> bool:
        """A local minimum with no free finger."""
        return node in self._candidate_set

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {
            "minima": self.minima,
            "candidates": self.candidates,
            "tunnel_src": self.tunnel_src,
            "tunnel_dst": self.tunnel_dst,
            "nodes_total": np.array(self.nodes_total),
        }


def free_fingers(space: ContactSpace, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whether finger 1 / finger 2 of each node can move straight toward the other.

    Returns
    -------
    free1, free2 : (m,) bool
    """
    v1, i, v2, j, u, apart = finger_directions(space, nodes)
    free1 = direction_free(space.polygon, v1, i, u)
    free2 = direction_free(space.polygon, v2, j, -u)
    return free1 & apart, free2 & apart


def retraction_targets(space: ContactSpace, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tunnel edges leaving the given local minima (Algorithm 2.2, batched).

    Each free finger retracts along the segment toward the other finger until
    it hits the boundary; the edge ends at the minimum node of the rectangle
    holding the hit configuration, or at an escape node when the finger
    reaches the other one. The opening only decreases along the way, so every
    such edge is a real path in free space.

    Returns
    -------
    src, dst : (t,) int64
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    free1, free2 = free_fingers(space, nodes)
    _, i, j, p1, p2 = node_geometry(space, nodes)
    srcs, dsts = [], []
    for mover, free in ((0, free1), (1, free2)):
        sel = np.flatnonzero(free)
        if sel.size == 0:
            continue
        start, end = (p1[sel], p2[sel]) if mover == 0 else (p2[sel], p1[sel])
        still = j[sel] if mover == 0 else i[sel]  # the fixed finger's vertex or edge index
        t, hit = cast_rays(space.polygon, start, end)
        d = np.linalg.norm(end - start, axis=1)
        escape = (hit < 0) | (t >= 1.0 - space.eps / d)
        a, b = (hit, still) if mover == 0 else (still, hit)
        dst = np.where(
            escape,
            VV * space.nn + still * space.n + still,
            rect_min_nodes(space.polygon, np.where(escape, 0, a), np.where(escape, 0, b)),
        )
        keep = dst != nodes[sel]
        srcs.append(nodes[sel][keep])
        dsts.append(dst[keep])
    if not srcs:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(srcs), np.concatenate(dsts)


def build_minima_table(
    poly: Polygon, space: ContactSpace | None = None, field: DistanceField | None = None
) -> MinimaTable:
    """All local minima and tunnel edges of a polygon.

    Parameters
    ----------
    poly : Polygon
    space : ContactSpace, optional
    field : DistanceField, optional
        The whole field from :func:`field_rows(poly, 0, n)`, if already
        computed; otherwise rows are evaluated in blocks of bounded memory.

    Returns
    -------
    MinimaTable
    """
    space = space or ContactSpace(poly)
    n = poly.n
    blocks = (
        [field]
        if field is not None
        else (
            field_rows(poly, s, min(s + max(1, _BLOCK_CELLS // n), n)) for s in range(0, n, max(1, _BLOCK_CELLS // n))
        )
    )
    found, nodes_total = [], 0
    for f in blocks:
        found.append(block_minima(f, poly.eps))
        nodes_total += block_nodes(f)
    minima = np.concatenate(found)
    minima.sort()
    return minima_table(space, minima, nodes_total)


def minima_table(space: ContactSpace, minima: np.ndarray, nodes_total: int) -> MinimaTable:
    """The table of the given local minima: which are candidates, and the tunnel edges of the others.

    Parameters
    ----------
    space : ContactSpace
    minima : (m,) int64
        Every local minimum off the diagonal, sorted.
    nodes_total : int
        Nodes of the whole caging graph.

    Returns
    -------
    MinimaTable
    """
    free1, free2 = free_fingers(space, minima)
    nonfeasible = minima[free1 | free2]
    src, dst = retraction_targets(space, nonfeasible)
    return MinimaTable(minima, minima[~(free1 | free2)], src, dst, nodes_total)


def table_for(space: ContactSpace) -> MinimaTable:
    """The minima table of a contact space's polygon, built once and kept on the space."""
    table: MinimaTable | None = getattr(space, "minima_table", None)
    if table is None:
        table = build_minima_table(space.polygon, space)
        space.minima_table = table
    return table
