"""Stretching cages (thesis Section 2.11): the fingers open outward and the object escapes when they close.

Two point fingers outside the polygon push apart. The object is caged at
opening sigma when the component of ``{P in F x F : |P| >= sigma}`` holding the
grasp is bounded; it escapes when the fingers can be carried arbitrarily far
from the object with the opening never below sigma. The escape opening of a
grasp is the largest such sigma (a max-min bottleneck); the grasp is caged for
openings from its own down to just above it.

What the graph is (docs/stretch.md)
-----------------------------------
* **Immobilizing grasps** are the strict local maxima of ``d`` on contact
  space where neither finger can move straight away from the other: both
  fingers at concave vertices (thesis Fig. 2.4d). ``d`` is convex on each
  rectangle, so a vertex-vertex node is a strict local maximum exactly when
  ``d`` falls along all four axis rays (the one-sided derivative is sublinear
  in the direction).
* **Edges** (:class:`StretchGraph`, ``edges="skeleton"``): consecutive nodes
  along each side of each rectangle. Inside a rectangle ``{d >= c}`` is the
  rectangle minus a convex set; each of its pieces contains a corner, and two
  boundary points are in one piece exactly when they are joined along the
  boundary (a path between them cuts the rectangle in two and the convex set
  lies on one side). Along a side ``d`` is convex with its minimum at the foot
  node, so between consecutive nodes it is monotone. Hence the grid of sides,
  cut at the feet, is superlevel equivalent to contact space.
  ``edges="thesis"`` is the thesis's modified graph (all pairs of a
  rectangle's nodes but diagonal corners and corners of a side holding a
  foot); it keeps edges from a foot or corner to the far side that are not
  superlevel paths, and docs/stretch.md shows a polygon where that gives a
  wrong escape opening.
* **Tunnel edges** at the non-feasible local maxima: a finger that can move
  straight away from the other does so until it hits the boundary at a larger
  opening (then it slides along that side, away from the side's minimum, to a
  corner: ``d`` never falls on the way) or never hits it (the escape). Every
  such edge is a real path in free space along which the opening never falls
  below the start's.
* **Search** is Algorithm 2.1 on ``-d``: pop the open node of largest ``d``;
  the running minimum is the bottleneck; the escape is a virtual node of
  opening ``+inf`` reached through a tunnel edge.
"""

from __future__ import annotations

import math
import time
import weakref
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np

from ..polygon import NormalizationReport, Polygon
from ..search import Interpretation, best_first, interpret
from .contact import EV, VE, VV, ContactSpace
from .extent import _union
from .grasp import Placement, place_grasp
from .predicates import cast_rays, direction_free
from .report import holes_ignored_notes, node_grasp, placement_grasp, polygon_report

__all__ = [
    "ESCAPE",
    "StretchResult",
    "StretchTable",
    "StretchGraph",
    "build_stretch_table",
    "stretch_table_for",
    "stretch_open",
    "cage2d_stretch",
    "stretching_grasps",
    "stretch_extent",
]

ESCAPE = -1
"""The virtual escape node: the fingers are carried off to infinity."""

Edges = Literal["skeleton", "thesis"]

_BLOCK_PAIRS = 2_000_000


@dataclass
class StretchResult:
    """Answer of a stretching query; :meth:`to_dict` has the ``schemas.stretch2d.Stretch2DResult`` shape.

    Attributes
    ----------
    caged : bool
        The start is caged at its own opening (above the escape opening).
    grasp_caged : bool
        The grasp the start opens onto has a stretching cage.
    caged_above : float or None
        That grasp's escape opening, when it is caged.
    opened : bool
        The start was not a stretching grasp and was opened onto one.
    caging_sets : list of dict
        ``StretchCagingSet`` dicts, initial to maximal, ``min_opening`` decreasing.
    """

    caged: bool
    grasp_caged: bool
    caged_above: float | None
    start: dict[str, Any]
    opened: bool
    immobilizing_grasp: dict[str, Any] | None
    escape_opening: float | None
    caging_sets: list[dict[str, Any]]
    trace: list[dict[str, Any]]
    stats: dict[str, Any]
    polygon: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready result (a deep copy)."""
        return asdict(self)


@dataclass
class StretchTable:
    """Local maxima of ``d`` on contact space and the stretching tunnel edges.

    Attributes
    ----------
    maxima : (m,) int64
        Vertex-vertex nodes that are strict local maxima of ``d``.
    candidates : (k,) int64
        The maxima where neither finger can move straight away from the
        other: the stretching immobilizing grasps (both finger orders).
    tunnel_src, tunnel_dst : (t,) int64
        Tunnel edges from non-feasible maxima; ``tunnel_dst`` is a
        vertex-vertex node or :data:`ESCAPE`.
    nodes_total : int
        Nodes of the whole graph.
    """

    maxima: np.ndarray
    candidates: np.ndarray
    tunnel_src: np.ndarray
    tunnel_dst: np.ndarray
    nodes_total: int
    _adjacent: dict[int, list[int]] = field(default_factory=dict, repr=False)
    _candidate_set: frozenset = field(default_factory=frozenset, repr=False)
    _maximum_set: frozenset = field(default_factory=frozenset, repr=False)

    def __post_init__(self) -> None:
        for s, d in zip(self.tunnel_src.tolist(), self.tunnel_dst.tolist()):
            self._adjacent.setdefault(s, []).append(d)
            if d != ESCAPE:
                self._adjacent.setdefault(d, []).append(s)
        self._candidate_set = frozenset(self.candidates.tolist())
        self._maximum_set = frozenset(self.maxima.tolist())

    def is_maximum(self, node: int) -> bool:
        """A strict local maximum of ``d``."""
        return node in self._maximum_set

    def tunnels_at(self, node: int) -> list[int]:
        """Nodes joined to ``node`` by a tunnel edge (either direction; the escape only from its source)."""
        return self._adjacent.get(node, [])

    def is_candidate(self, node: int) -> bool:
        """A strict local maximum at which no finger can move away from the other."""
        return node in self._candidate_set

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays for an npz cache entry."""
        return {
            "maxima": self.maxima,
            "candidates": self.candidates,
            "tunnel_src": self.tunnel_src,
            "tunnel_dst": self.tunnel_dst,
            "nodes_total": np.array(self.nodes_total),
        }

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> StretchTable:
        """Rebuild from :meth:`to_arrays` output."""
        return cls(
            np.asarray(arrays["maxima"], dtype=np.int64),
            np.asarray(arrays["candidates"], dtype=np.int64),
            np.asarray(arrays["tunnel_src"], dtype=np.int64),
            np.asarray(arrays["tunnel_dst"], dtype=np.int64),
            int(arrays["nodes_total"]),
        )


def _block_maxima(poly: Polygon, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Strict local maxima ``VV(i, j)`` for finger-1 vertices ``rows``.

    Returns
    -------
    i, j : (m,) int
    """
    v, t, n = poly.vertices, poly.tangents, poly.n
    w = v[rows, None, :] - v[None, :, :]  # (r, n, 2): p1 - p2
    d = np.hypot(w[..., 0], w[..., 1])
    apart = d > poly.eps
    w = w / np.where(apart, d, 1.0)[..., None]
    tol = poly.tol.angle
    t1f, t1b = t[rows], t[(rows - 1) % n]
    # Slopes of d along finger 1 forward / back and finger 2 forward / back.
    fall = (
        (np.einsum("rjk,rk->rj", w, t1f) < -tol)
        & (np.einsum("rjk,rk->rj", w, t1b) > tol)
        & (np.einsum("rjk,jk->rj", w, t) > tol)
        & (np.einsum("rjk,jk->rj", w, t[(np.arange(n) - 1) % n]) < -tol)
        & apart
    )
    li, j = np.nonzero(fall)
    return rows[li], j


def _away_free(poly: Polygon, i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Can finger 1 (at vertex i) / finger 2 (at vertex j) move straight away from the other?

    Returns
    -------
    free1, free2 : (m,) bool
    w : (m, 2) float
        Unit direction from finger 2 to finger 1.
    """
    w = poly.vertices[i] - poly.vertices[j]
    w = w / np.linalg.norm(w, axis=1)[:, None]
    at = np.ones(i.size, dtype=bool)
    return direction_free(poly, at, i, w), direction_free(poly, at, j, -w), w


def _tunnel_targets(poly: Polygon, mover: np.ndarray, still: np.ndarray, away: np.ndarray, first: bool) -> np.ndarray:
    """Where a finger moving straight away from the other lands, as a node (or :data:`ESCAPE`).

    Parameters
    ----------
    mover, still : (m,) int
        Vertex of the moving finger and of the waiting one.
    away : (m, 2) float
        Unit direction of the move.
    first : bool
        The moving finger is finger 1.
    """
    n = poly.n
    origin = poly.vertices[mover]
    reach = 2.0 * poly.scale + 1.0
    t, hit = cast_rays(poly, origin, origin + reach * away)
    out = np.full(mover.size, ESCAPE, dtype=np.int64)
    ok = hit >= 0
    if not ok.any():
        return out
    e = hit[ok]
    h = origin[ok] + (t[ok] * reach)[:, None] * away[ok]
    along = np.einsum("ij,ij->i", h - poly.vertices[e], poly.tangents[e])
    # The side of the hit (waiting finger at its vertex, moving finger on edge e) is convex in the
    # moving finger's position with its minimum at the foot of the waiting vertex: slide away from it.
    foot = np.clip(np.einsum("ij,ij->i", poly.vertices[still[ok]] - poly.vertices[e], poly.tangents[e]), 0.0, None)
    corner = np.where(along >= foot, (e + 1) % n, e)
    out[ok] = corner * n + still[ok] if first else still[ok] * n + corner
    return out


def build_stretch_table(poly: Polygon) -> StretchTable:
    """All strict local maxima of ``d`` and the stretching tunnel edges of a polygon.

    Parameters
    ----------
    poly : Polygon

    Returns
    -------
    StretchTable
    """
    n = poly.n
    step = max(1, _BLOCK_PAIRS // n)
    found_i, found_j = [], []
    for s in range(0, n, step):
        bi, bj = _block_maxima(poly, np.arange(s, min(s + step, n)))
        found_i.append(bi)
        found_j.append(bj)
    i = np.concatenate(found_i).astype(np.int64)
    j = np.concatenate(found_j).astype(np.int64)
    maxima = i * n + j
    free1, free2, w = _away_free(poly, i, j)
    stuck = ~(free1 | free2)
    srcs, dsts = [], []
    for free, mover, still, away, first in ((free1, i, j, w, True), (free2, j, i, -w, False)):
        sel = np.flatnonzero(free)
        srcs.append(maxima[sel])
        dsts.append(_tunnel_targets(poly, mover[sel], still[sel], away[sel], first))
    feet = _count_feet(poly)
    return StretchTable(maxima, maxima[stuck], np.concatenate(srcs), np.concatenate(dsts), n * n + feet)


def _count_feet(poly: Polygon) -> int:
    """Number of vertex-edge and edge-vertex nodes (feet strictly inside edges), by row blocks."""
    v, t, length, eps, n = poly.vertices, poly.tangents, poly.edge_lengths, poly.eps, poly.n
    step = max(1, _BLOCK_PAIRS // n)
    total = 0
    for s in range(0, n, step):
        rows = np.arange(s, min(s + step, n))
        along = np.einsum("rek,ek->re", v[rows, None, :] - v[None, :, :], t)
        total += int(((along > eps) & (along < length[None, :] - eps)).sum())
    return 2 * total


_TABLES: weakref.WeakKeyDictionary[ContactSpace, StretchTable] = weakref.WeakKeyDictionary()


def stretch_table_for(space: ContactSpace) -> StretchTable:
    """The stretch table of a contact space's polygon, built once per space."""
    table = _TABLES.get(space)
    if table is None:
        table = build_stretch_table(space.polygon)
        _TABLES[space] = table
    return table


class StretchGraph:
    """Lazy superlevel caging graph (implements ``search.CagingGraph`` on ``-d``).

    Parameters
    ----------
    space : ContactSpace
    table : StretchTable
    edges : {"skeleton", "thesis"}
        The sides of the rectangles cut at their feet (exact), or the thesis's
        modified graph (Section 2.11; kept to show where it fails).
    tunnels : bool
        Follow tunnel edges between contact configurations (the escape edges
        are always followed: without them nothing escapes).
    """

    def __init__(self, space: ContactSpace, table: StretchTable, edges: Edges = "skeleton", tunnels: bool = True):
        self.space = space
        self.table = table
        self.edges = edges
        self.tunnels = tunnels
        self.tunnel_edges = 0

    def value(self, node: int) -> float:
        """``-d``: the search pops the largest opening first."""
        return -math.inf if node == ESCAPE else -self.space.value(node)

    def opening(self, node: int) -> float:
        """``d`` (``+inf`` at the escape)."""
        return math.inf if node == ESCAPE else self.space.value(node)

    def is_escape(self, node: int) -> bool:
        return node == ESCAPE

    def is_immobilizing(self, node: int) -> bool:
        """A stretching immobilizing grasp: strict local maximum, no finger free to move away."""
        return node != ESCAPE and self.table.is_candidate(node)

    def neighbours(self, node: int) -> list[int]:
        """Graph neighbours, tunnel edges included."""
        if node == ESCAPE:
            return []
        out = self._skeleton(node) if self.edges == "skeleton" else self._thesis(node)
        tunnels = self.table.tunnels_at(node)
        if tunnels:
            kept = tunnels if self.tunnels else [d for d in tunnels if d == ESCAPE]
            self.tunnel_edges += len(kept)
            out.extend(kept)
        return out

    def _skeleton(self, node: int) -> list[int]:
        sp = self.space
        n, nn = sp.n, sp.nn
        kind, i, j = sp.decode(node)
        if kind == VE:
            return [i * n + j, i * n + (j + 1) % n]
        if kind == EV:
            return [i * n + j, (i + 1) % n * n + j]
        ip, jp = (i - 1) % n, (j - 1) % n
        foot = sp.foot
        return [
            nn + i * n + j if foot(i, j) is not None else i * n + (j + 1) % n,
            nn + i * n + jp if foot(i, jp) is not None else i * n + jp,
            2 * nn + i * n + j if foot(j, i) is not None else (i + 1) % n * n + j,
            2 * nn + ip * n + j if foot(j, ip) is not None else ip * n + j,
        ]

    def _thesis(self, node: int) -> list[int]:
        sp = self.space
        n, nn = sp.n, sp.nn
        out: list[int] = []
        for key in sp.rectangle_keys(node):
            a, b = divmod(key, n)
            a1, b1 = (a + 1) % n, (b + 1) % n
            c00, c10, c01, c11 = a * n + b, a1 * n + b, a * n + b1, a1 * n + b1
            nodes = sp.rectangle_entry(key)[1]
            # Corner pairs dropped: the diagonals, and the two corners of a side holding a foot.
            dropped = {frozenset((c00, c11)), frozenset((c10, c01))}
            for foot, pair in (
                (2 * nn + a * n + b, (c00, c10)),
                (2 * nn + a * n + b1, (c01, c11)),
                (nn + a * n + b, (c00, c01)),
                (nn + a1 * n + b, (c10, c11)),
            ):
                if foot in nodes:
                    dropped.add(frozenset(pair))
            for other in nodes:
                if other != node and frozenset((node, other)) not in dropped:
                    out.append(other)
        return out


def _ascend_edge(space: ContactSpace, edge: int, other: np.ndarray) -> int:
    """Vertex at the end of ``edge`` reached by moving away from ``other`` (``d`` rises all the way)."""
    poly = space.polygon
    foot = float((other - poly.vertices[edge]) @ poly.tangents[edge])
    return (edge + 1) % poly.n if foot <= 0.5 * poly.edge_lengths[edge] else edge


def stretch_open(graph: StretchGraph, placement: Placement) -> tuple[int, list[int]]:
    """Open the fingers from a placement until a stretching immobilizing grasp or the escape.

    A finger inside an edge slides away from the foot of the other finger
    (``d`` is convex along the edge) to a vertex; at vertex pairs the fingers
    climb along the side of steepest rise until ``d`` falls in all four
    directions, and a non-feasible maximum follows its tunnel edge. The
    opening never falls on the way.

    Returns
    -------
    node : int
        The immobilizing grasp reached, or :data:`ESCAPE`.
    path : list of int
    """
    sp = graph.space
    poly = sp.polygon
    (k1, f1), (k2, f2) = placement.features
    p1, p2 = poly.point_at([placement.s1, placement.s2])
    if k1 == "edge":
        f1 = _ascend_edge(sp, f1, p2)
        p1 = poly.vertices[f1]
    if k2 == "edge":
        f2 = _ascend_edge(sp, f2, p1)
    node = sp.node(VV, f1, f2)
    path = [node]
    seen = {node}
    while node != ESCAPE and not graph.is_immobilizing(node):
        if graph.table.is_maximum(node):
            nxt = max(graph.table.tunnels_at(node), key=graph.opening)
        else:
            nxt = _rise(sp, node)
        if nxt in seen:
            break
        node = nxt
        seen.add(node)
        path.append(node)
    return node, path


def _rise(space: ContactSpace, node: int) -> int:
    """The far corner of the side of steepest rise from a vertex-vertex node that is no strict maximum.

    ``d`` is convex along a side, so a side that does not fall at its start
    rises all the way to its far corner.
    """
    poly = space.polygon
    n = poly.n
    _, i, j = space.decode(node)
    w = poly.vertices[i] - poly.vertices[j]
    d = float(np.hypot(*w))
    if d <= space.eps:
        return i * n + (j + 1) % n
    w = w / d
    t = poly.tangents
    rays = (
        (float(w @ t[i]), (i + 1) % n * n + j),
        (float(-w @ t[(i - 1) % n]), (i - 1) % n * n + j),
        (float(-w @ t[j]), i * n + (j + 1) % n),
        (float(w @ t[(j - 1) % n]), i * n + (j - 1) % n),
    )
    return max(rays)[1]


def stretch_extent(space: ContactSpace, members: set[int], sigma: float) -> dict[str, list[tuple[float, float]]]:
    """Intervals of ``s1`` and ``s2`` covered by the component of ``{d > sigma}`` with the given corners.

    In rectangle ``R_ab`` the finger-1 points ``u`` of edge ``a`` that the
    component reaches are those with some finger-2 point at distance above
    sigma in a piece holding a member corner. At fixed ``u`` such finger-2
    points form runs touching an end of edge ``b``, and along that side (finger 2
    at a vertex of ``b``) the points farther than sigma split into a run from
    each corner: the projection is two closed-form pieces per side.

    Parameters
    ----------
    space : ContactSpace
    members : set of int
        Vertex-vertex nodes of the component (with ``d > sigma``).
    sigma : float

    Returns
    -------
    dict
        ``{"finger1": [(lo, hi), ...], "finger2": [...]}``.
    """
    poly = space.polygon
    n = poly.n
    corners = np.array(sorted(members), dtype=np.int64)
    out: dict[str, list[tuple[float, float]]] = {"finger1": [], "finger2": []}
    if corners.size == 0:
        return out
    ci, cj = np.divmod(corners, n)
    a = np.concatenate([ci, (ci - 1) % n, ci, (ci - 1) % n])
    b = np.concatenate([cj, cj, (cj - 1) % n, (cj - 1) % n])
    key = np.unique(a * n + b)
    a, b = np.divmod(key, n)
    member = np.isin
    for name, e1, e2, flip in (("finger1", a, b, False), ("finger2", b, a, True)):
        starts, ends = [], []
        for end in (0, 1):
            q = (e2 + end) % n  # the waiting finger's vertex (finger 2 for "finger1")
            lo_corner = q * n + e1 if flip else e1 * n + q
            hi_corner = q * n + (e1 + 1) % n if flip else (e1 + 1) % n * n + q
            w = poly.vertices[e1] - poly.vertices[q]
            half = np.einsum("ij,ij->i", w, poly.tangents[e1])
            disc = half * half - np.einsum("ij,ij->i", w, w) + sigma * sigma
            root = np.sqrt(np.maximum(disc, 0.0))
            length = poly.edge_lengths[e1]
            cut = disc > 0.0
            u_lo = np.where(cut, -half - root, length)
            u_hi = np.where(cut, -half + root, length)
            in_lo, in_hi = member(lo_corner, corners), member(hi_corner, corners)
            whole = ~cut & (in_lo | in_hi)
            base = poly.arc[e1]
            sel = cut & in_lo & (u_lo > 0.0)
            starts.append(base[sel])
            ends.append(base[sel] + np.minimum(u_lo[sel], length[sel]))
            sel = cut & in_hi & (u_hi < length)
            starts.append(base[sel] + np.maximum(u_hi[sel], 0.0))
            ends.append(base[sel] + length[sel])
            starts.append(base[whole])
            ends.append(base[whole] + length[whole])
        out[name] = _union(np.concatenate(starts), np.concatenate(ends), poly.eps)
    return out


def _members_before(space: ContactSpace, closed, stop: int, sigma: float) -> set[int]:
    """Vertex-vertex nodes closed before ``stop`` above ``sigma``."""
    eps = space.eps
    return {
        v
        for v, val in zip(closed.nodes[:stop], closed.values[:stop])
        if v != ESCAPE and v < space.nn and -val > sigma + eps
    }


def _judge(
    start_opening: float, grasp_caged: bool, esc: float | None, eps: float
) -> tuple[bool, float | None, str | None]:
    """Caged at the start's own opening: the escape opening lies below it (mirror of ``judge_start``)."""
    if not grasp_caged or esc is None:
        return False, None, None
    if esc < start_opening - eps:
        return True, float(esc), None
    note = (
        f"the start's opening {start_opening:.6g} is not above the escape opening {esc:.6g}: the fingers can "
        f"escape from the start; stretching enters the cage once the opening rises above {esc:.6g}"
    )
    return False, float(esc), note


def _sets(space: ContactSpace, closed, interp: Interpretation, extent: bool) -> list[dict[str, Any]]:
    out = []
    last = len(interp.punctures) - 1
    for k, p in enumerate(interp.punctures):
        level = -p.level
        kind = "maximal" if k == last else ("initial" if k == 0 else "intermediate")
        members = _members_before(space, closed, p.descent, level)
        out.append(
            {
                "kind": kind,
                "min_opening": float(level),
                "puncture": node_grasp(space, closed.nodes[p.saddle]),
                "grasps": [node_grasp(space, closed.nodes[i]) for i in interp.grasps_before(p.descent)],
                "extent": stretch_extent(space, members, level) if extent else None,
            }
        )
    return out


def _trace(space: ContactSpace, closed, interp: Interpretation) -> list[dict[str, Any]]:
    roles = ["explored"] * len(closed.nodes)
    for i in interp.immobilizing:
        roles[i] = "immobilizing"
    for p in interp.punctures:
        roles[p.saddle] = "puncture"
    roles[0] = "start"
    out = []
    for node, val, role in zip(closed.nodes, closed.values, roles):
        if node == ESCAPE:
            continue
        g = node_grasp(space, node)
        out.append(
            {
                "finger1": g["finger1"]["point"],
                "finger2": g["finger2"]["point"],
                "s1": g["finger1"]["s"],
                "s2": g["finger2"]["s"],
                "opening": float(-val),
                "role": role,
                "node_type": g["node_type"],
            }
        )
    return out


def cage2d_stretch(
    poly: Polygon,
    grasp: Mapping[str, Any],
    *,
    edges: Edges = "skeleton",
    tunnels: bool = True,
    trace: bool = True,
    extent: bool = True,
    report: NormalizationReport | None = None,
    space: ContactSpace | None = None,
    table: StretchTable | None = None,
) -> StretchResult:
    """Stretching caging sets of a polygon around a target grasp, by lazy best-first search on ``-d``.

    Parameters
    ----------
    poly : Polygon
    grasp : mapping
        As for :func:`~solver.planar.cage.cage2d`. A finger given by an edge
        is placed where the opening is smallest (as for squeezing) and then
        opens along its edge.
    edges : {"skeleton", "thesis"}
        See :class:`StretchGraph`.
    tunnels : bool
        Follow tunnel edges between contact configurations.
    trace, extent : bool
        Include the closed list; compute the caging sets' extents.
    report, space, table
        As for ``cage2d``.

    Returns
    -------
    StretchResult
        ``caging_sets`` ordered from initial to maximal with decreasing
        ``min_opening`` (each set holds for openings strictly above it);
        ``escape_opening`` is the largest opening at which the fingers can
        close and carry the object off.

    Examples
    --------
    A cup whose inner walls lean in; finger 2 slides up the right wall past the
    foot of finger 1 (at ``6 / sqrt 5``) and leaves over the lip:

    >>> from solver.polygon import normalize_polygon
    >>> cup = [(0, 0), (5, 0), (5, 3), (3, 3), (4, 1), (1, 1), (2, 3), (0, 3)]
    >>> poly, _ = normalize_polygon(cup)
    >>> res = cage2d_stretch(poly, {"finger1": {"point": (1, 1)}, "finger2": {"point": (4, 1)}})
    >>> res.grasp_caged, res.immobilizing_grasp["opening"], round(res.escape_opening, 6)
    (True, 3.0, 2.683282)
    """
    t0 = time.perf_counter()
    space = space or ContactSpace(poly)
    table = table if table is not None else stretch_table_for(space)
    graph = StretchGraph(space, table, edges=edges, tunnels=tunnels)
    placement = place_grasp(space, grasp)
    start = placement_grasp(space, placement)
    node, path = stretch_open(graph, placement)
    moved = placement.node != node
    notes = holes_ignored_notes(report)
    stats = {
        "nodes_explored": len(path),
        "nodes_total": table.nodes_total,
        "tunnel_edges": 0,
        "elapsed_s": 0.0,
        "method": "search",
    }
    poly_out = polygon_report(poly, report)
    if node == ESCAPE or not graph.is_immobilizing(node):
        notes.append("opening the fingers from this placement carries them off: the object is not caged there")
        stats["elapsed_s"] = time.perf_counter() - t0
        return StretchResult(
            caged=False,
            grasp_caged=False,
            caged_above=None,
            start=start,
            opened=moved,
            immobilizing_grasp=None,
            escape_opening=None,
            caging_sets=[],
            trace=[],
            stats=stats,
            polygon=poly_out,
            notes=notes,
        )
    if moved:
        notes.append(
            "the start is not a stretching immobilizing grasp; the fingers were opened onto the one they reach"
        )
    closed = best_first(graph, node)
    interp = interpret(closed, graph, space.eps)
    sets = _sets(space, closed, interp, extent)
    esc = None if interp.escape_opening is None else -interp.escape_opening
    grasp_caged = (
        interp.escape_index is not None and bool(sets) and esc is not None and esc < space.value(node) - space.eps
    )
    caged, caged_above, note = _judge(start["opening"], grasp_caged, esc, space.eps)
    if note:
        notes.append(note)
    stats.update(nodes_explored=len(closed.nodes), tunnel_edges=graph.tunnel_edges, elapsed_s=time.perf_counter() - t0)
    return StretchResult(
        caged=caged,
        grasp_caged=grasp_caged,
        caged_above=caged_above,
        start=start,
        opened=moved,
        immobilizing_grasp=node_grasp(space, node),
        escape_opening=esc,
        caging_sets=sets,
        trace=_trace(space, closed, interp) if trace else [],
        stats=stats,
        polygon=poly_out,
        notes=notes,
    )


def stretching_grasps(
    poly: Polygon,
    *,
    edges: Edges = "skeleton",
    space: ContactSpace | None = None,
    table: StretchTable | None = None,
) -> list[dict[str, Any]]:
    """Every stretching immobilizing grasp, once, with its punctures and escape opening.

    Parameters
    ----------
    poly : Polygon
    edges : {"skeleton", "thesis"}
    space : ContactSpace, optional
    table : StretchTable, optional
        The polygon's table (e.g. from a cache); built when not given.

    Returns
    -------
    list of dict
        ``CriticalGrasp2D``-shaped dicts (``critical="maximum"``), sorted by
        decreasing opening; ``punctures`` decrease.
    """
    space = space or ContactSpace(poly)
    table = table if table is not None else stretch_table_for(space)
    out = []
    for v in table.candidates.tolist():
        if space.swapped(v) < v and table.is_candidate(space.swapped(v)):
            continue
        graph = StretchGraph(space, table, edges=edges)
        closed = best_first(graph, v)
        interp = interpret(closed, graph, space.eps)
        g = node_grasp(space, v)
        g.update(
            critical="maximum",
            feasible=True,
            squeezing=False,
            immobilizing=True,
            escape_opening=None if interp.escape_opening is None else -interp.escape_opening,
            punctures=[-p.level for p in interp.punctures],
            plateau=[],
        )
        out.append(g)
    out.sort(key=lambda g: (-g["opening"], g["finger1"]["s"], g["finger2"]["s"]))
    return out
