"""All grasps in one pass: the merge tree of ``d`` on contact space.

Sublevel connectivity of the augmented caging graph is that of a simpler
graph whose vertices are the n^2 rectangles (weight: the rectangle's minimum)
and whose edges join rectangles sharing a side (weight: the side's minimum,
attained at one of its nodes) plus the tunnel edges (weight: the opening at
their start). Every rectangle is first merged with the neighbour across the
side holding its minimum — this merge happens at the rectangle's own level,
so it changes no sublevel set — which leaves one component per basin of a
local minimum; Kruskal's algorithm over the remaining edges builds the join
tree. A query walks from an immobilizing grasp's leaf to the join with the
escape component: each join with a lower component is a puncture.

Building is vectorised with numpy and scipy; the Python loop runs over the
edges between basins only.
"""

from __future__ import annotations

import functools
import math
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, minimum_spanning_tree

from ..jit import jit_enabled
from ..polygon import NormalizationReport, Polygon
from ..result import judge_start
from ..unionfind import UnionFind
from .cage import CageResult, caging_sets_from
from .classify import feasibility
from .contact import ContactSpace, first_rectangle, node_geometry
from .fields import field_rows
from .graph import CagingGraph2D
from .grasp import place_grasp, squeeze
from .minima import MinimaTable, build_minima_table, minima_table
from .report import holes_ignored_notes, node_grasp, placement_grasp, polygon_report

__all__ = ["MergeTree", "build_merge_tree"]

COMPILED_BUILD_MIN = 1000
"""Polygons of at least this many vertices build their tree compiled (``kernels.py``): loading the
kernels from numba's disk cache (about a second) then costs no more than the Python build (0.9 s at
n = 1000, growing with n^2); a process that has loaded them builds every tree with them."""

COMPILED_WALK_MIN = 10_000
"""A listing of at least this many grasps walks the tree compiled: loading the kernel (about a
second) then costs less than the Python walks (about 0.1 ms per grasp on a rough outline)."""

_ARRAY_FIELDS = (
    "vertices",
    "labels",
    "rect",
    "leaf_min",
    "leaf_escape",
    "parent",
    "level",
    "saddle",
    "left",
    "right",
    "leaf_lo",
    "leaf_hi",
    "leaf_pos",
    "immobilizing",
    "nodes_total",
)


@dataclass
class _Tree:
    """Join tree arrays; tree nodes ``0..K-1`` are the basins (leaves)."""

    labels: np.ndarray  # (n*n,) int: basin of each rectangle
    rect: np.ndarray  # (n*n,) float: rectangle minima
    leaf_min: np.ndarray  # (K,) float
    leaf_escape: np.ndarray  # (K,) bool
    parent: np.ndarray  # (T,) int, -1 at the root
    level: np.ndarray  # (T,) float, join level (leaf: its minimum)
    saddle: np.ndarray  # (T,) int, saddle node of a join (-1 at leaves)
    left: np.ndarray  # (T,) int children of joins (-1 at leaves)
    right: np.ndarray
    leaf_lo: np.ndarray  # (T,) int: leaves of the subtree are leaf_pos in [lo, hi)
    leaf_hi: np.ndarray
    leaf_pos: np.ndarray  # (K,) int: position of each basin in the leaf order
    immobilizing: np.ndarray  # (g,) int node ids, sorted by leaf position
    nodes_total: np.ndarray  # () int


def _basins(n: int, rect_arg: np.ndarray) -> np.ndarray:
    """Label rectangles by following each one's pointer to the neighbour across its minimum side.

    Returns
    -------
    (n * n,) int32
        Basin of each rectangle (flat index ``a * n + b``).
    """
    idx = _index_dtype(n)
    code = rect_arg.reshape(n, n)
    da = (code == 1).astype(np.int8) - (code == 0).astype(np.int8)
    db = (code == 3).astype(np.int8) - (code == 2).astype(np.int8)
    rows = (np.arange(n, dtype=idx)[:, None] + da) % n
    cols = (np.arange(n, dtype=idx)[None, :] + db) % n
    del da, db
    target = (rows * idx(n) + cols).ravel()
    del rows, cols
    graph = coo_matrix((np.ones(n * n, dtype=np.int8), (np.arange(n * n, dtype=idx), target)), shape=(n * n, n * n))
    del target
    _, labels = connected_components(graph, directed=True, connection="weak")
    return labels.astype(np.int32, copy=False)


def _index_dtype(n: int) -> type:
    """The smallest integer type that holds every flat rectangle index ``a * n + b``."""
    return np.int32 if n * n < 2**31 else np.int64


def _compiled(n: int) -> bool:
    """Whether a tree of an n-vertex polygon is built and derived by the compiled kernels."""
    return jit_enabled() and (n >= COMPILED_BUILD_MIN or f"{__package__}.kernels" in sys.modules)


def _cross_edges(space: ContactSpace, field, labels: np.ndarray, table: MinimaTable):
    """Edges between different basins, reduced to the lightest per basin pair.

    The neighbours of every rectangle are the flat label array rolled by a
    row or a column, so no n^2 index arrays are built.
    """
    n = field.n
    grid = labels.reshape(n, n)
    lows, highs, weights, saddles = [], [], [], []
    # side1[k, b] joins rectangles (k-1, b) and (k, b); side2[a, k] joins (a, k-1) and (a, k).
    for side, shifted, node_of in (
        (field.side1, np.roll(grid, 1, axis=0), field.side1_node),
        (field.side2, np.roll(grid, 1, axis=1), field.side2_node),
    ):
        cut = np.flatnonzero(shifted.ravel() != labels)
        l1, l2 = shifted.ravel()[cut], labels[cut]
        del shifted
        lows.append(np.minimum(l1, l2))
        highs.append(np.maximum(l1, l2))
        weights.append(side.ravel()[cut])
        k, b = np.divmod(cut, n)
        saddles.append(node_of(k, b))
        del cut, l1, l2, k, b
    if table.tunnel_src.size:
        ls = labels[first_rectangle(space, table.tunnel_src)]
        lt = labels[first_rectangle(space, table.tunnel_dst)]
        _, _, _, p1, p2 = node_geometry(space, table.tunnel_src)
        keep = ls != lt
        lows.append(np.minimum(ls, lt)[keep])
        highs.append(np.maximum(ls, lt)[keep])
        weights.append(np.linalg.norm(p1 - p2, axis=1)[keep])
        saddles.append(table.tunnel_src[keep])
    lo = np.concatenate(lows).astype(np.int64)
    hi = np.concatenate(highs).astype(np.int64)
    w, s = np.concatenate(weights), np.concatenate(saddles)
    del lows, highs, weights, saddles
    # Lightest edge per basin pair (ties: the earlier edge), then all by weight (stable).
    key = lo * (int(labels.max()) + 1) + hi
    order = np.lexsort((w, key))
    key = key[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = key[1:] != key[:-1]
    del key
    order = order[first]
    order = order[np.argsort(w[order], kind="stable")]
    return lo[order], hi[order], w[order], s[order]


def _spanning_edges(num_leaves: int, lo, hi, w, s):
    """Keep the edges of a minimum spanning forest (the only ones that join components)."""
    if lo.size <= num_leaves:
        return lo, hi, w, s
    # Edges arrive sorted by weight; their positions serve as exact positive weights.
    rank = np.arange(1, lo.size + 1, dtype=np.float64)
    graph = coo_matrix((rank, (lo, hi)), shape=(num_leaves, num_leaves)).tocsr()
    forest = minimum_spanning_tree(graph).tocoo()
    keep = np.sort(forest.data).astype(np.int64) - 1
    return lo[keep], hi[keep], w[keep], s[keep]


def _tunnel_ends(space: ContactSpace, labels: np.ndarray, table: MinimaTable):
    """Basins of every tunnel edge's two ends and its weight (the opening at its start)."""
    if not table.tunnel_src.size:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
    ls = labels[first_rectangle(space, table.tunnel_src)].astype(np.int64)
    lt = labels[first_rectangle(space, table.tunnel_dst)].astype(np.int64)
    _, _, _, p1, p2 = node_geometry(space, table.tunnel_src)
    return ls, lt, np.linalg.norm(p1 - p2, axis=1)


def _compiled_build(poly: Polygon, space: ContactSpace):
    """Rectangle minima, minima table, basins and the spanning edges Kruskal takes, compiled.

    Equal to ``field_rows``, ``build_minima_table``, ``_basins``, ``_cross_edges`` then
    ``_spanning_edges``, without any n^2 array but the rectangle minima and the basins: the
    distance field is evaluated row by row, twice. The forest is the unique minimum spanning
    forest under the order (weight, basin pair, position) the reference uses, sorted by
    (weight, basin pair) as its lightest-per-pair list is.
    """
    from . import kernels

    v, t, length, eps = poly.vertices, poly.tangents, poly.edge_lengths, float(poly.eps)
    rect, rect_arg, minima, nodes_total = kernels.field_minima(v, t, length, eps)
    minima.sort()
    table = minima_table(space, minima, nodes_total)
    labels = kernels.basin_labels(rect_arg)
    del rect_arg
    num_leaves = int(labels.max()) + 1
    ls, lt, tw = _tunnel_ends(space, labels, table)
    lo, hi, w, ids, sad = kernels.cross_edges(v, t, length, eps, labels, ls, lt, tw, table.tunnel_src.astype(np.int64))
    lo, hi, w, sad = kernels.spanning_forest(num_leaves, lo, hi, w, ids, sad)
    del ids
    order = np.lexsort((lo * num_leaves + hi, w))
    return rect.ravel(), table, labels, num_leaves, lo[order], hi[order], w[order], sad[order]


def _kruskal(num_leaves: int, leaf_min: np.ndarray, leaf_escape: np.ndarray, lo, hi, w, s):
    """Join tree from edges sorted by weight: one tree node per union."""
    sets = UnionFind(num_leaves)
    find = sets.find
    top = list(range(num_leaves))

    level = leaf_min.tolist()
    saddle = [-1] * num_leaves
    left = [-1] * num_leaves
    right = [-1] * num_leaves
    parent = [-1] * num_leaves
    for a, b, weight, node in zip(lo.tolist(), hi.tolist(), w.tolist(), s.tolist()):
        ra, rb = find(a), find(b)
        if ra == rb:
            continue
        ta, tb = top[ra], top[rb]
        j = len(level)
        level.append(weight)
        saddle.append(node)
        left.append(ta)
        right.append(tb)
        parent.append(-1)
        parent[ta] = parent[tb] = j
        top[sets.union(ra, rb)] = j
    return np.array(parent), np.array(level), np.array(saddle), np.array(left), np.array(right)


def _leaf_order(num_leaves: int, parent, left, right) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leaf positions such that every subtree's leaves are contiguous.

    Children always have smaller ids than their parent (joins are appended),
    so sizes go up in id order and offsets come down in reverse order.
    """
    par, lf, rt = parent.tolist(), left.tolist(), right.tolist()
    total = len(par)
    size = [1] * num_leaves + [0] * (total - num_leaves)
    for j in range(num_leaves, total):
        size[j] = size[lf[j]] + size[rt[j]]
    lo = [0] * total
    offset = 0
    for j in range(total - 1, -1, -1):
        if par[j] < 0:
            lo[j] = offset
            offset += size[j]
        if j >= num_leaves:
            lo[lf[j]] = lo[j]
            lo[rt[j]] = lo[j] + size[lf[j]]
    lo_arr = np.array(lo, dtype=np.int64)
    hi_arr = lo_arr + np.array(size, dtype=np.int64)
    return lo_arr, hi_arr, lo_arr[:num_leaves].copy()


class MergeTree:
    """Join tree of ``d`` with tunnel edges: every immobilizing grasp's cages.

    Build with :func:`build_merge_tree`; store with :meth:`to_arrays` and
    :meth:`from_arrays` (plain arrays, for npz caches).
    """

    def __init__(self, poly: Polygon, tree: _Tree, table: MinimaTable, elapsed_s: float = 0.0):
        self.poly = poly
        self.space = ContactSpace(poly)
        self.table = table
        self._t = tree
        self.elapsed_s = elapsed_s
        self._derive()

    def _derive(self) -> None:
        """Per tree node: minimum and escape of its subtree."""
        t = self._t
        if _compiled(self.space.n):
            from .kernels import subtree_min_escape

            self._sub_min_a, self._escape_a = subtree_min_escape(
                np.asarray(t.leaf_min, dtype=float),
                np.asarray(t.leaf_escape, dtype=bool),
                np.asarray(t.left, dtype=np.int64),
                np.asarray(t.right, dtype=np.int64),
            )
        else:
            k = t.leaf_min.size
            left, right = t.left.tolist(), t.right.tolist()
            sub_min = t.leaf_min.tolist() + [0.0] * (t.parent.size - k)
            escape = t.leaf_escape.tolist() + [False] * (t.parent.size - k)
            for j in range(k, t.parent.size):
                sub_min[j] = min(sub_min[left[j]], sub_min[right[j]])
                escape[j] = escape[left[j]] or escape[right[j]]
            self._sub_min_a, self._escape_a = np.array(sub_min, dtype=float), np.array(escape, dtype=bool)
        self._set_immobilizing(t.immobilizing)

    # Python lists of the tree's arrays for the walks of the Python path, made on first use: a
    # compiled tree walks the arrays and may never need them (tens of bytes per tree node).
    @functools.cached_property
    def _parent(self) -> list[int]:
        return self._t.parent.tolist()

    @functools.cached_property
    def _level(self) -> list[float]:
        return self._t.level.tolist()

    @functools.cached_property
    def _left(self) -> list[int]:
        return self._t.left.tolist()

    @functools.cached_property
    def _right(self) -> list[int]:
        return self._t.right.tolist()

    @functools.cached_property
    def _saddle(self) -> list[int]:
        return self._t.saddle.tolist()

    @functools.cached_property
    def _sub_min(self) -> list[float]:
        return self._sub_min_a.tolist()

    @functools.cached_property
    def _escape(self) -> list[bool]:
        return self._escape_a.tolist()

    @functools.cached_property
    def _walk_arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays :func:`.kernels.walk_many` walks, after the escape opening's ``eps``."""
        t = self._t
        return (
            np.asarray(t.parent, dtype=np.int64),
            np.asarray(t.level, dtype=float),
            np.asarray(t.left, dtype=np.int64),
            np.asarray(t.right, dtype=np.int64),
            self._sub_min_a,
            self._escape_a,
            np.asarray(t.saddle, dtype=np.int64),
        )

    def _leaf_of(self, node: int) -> int:
        return int(self._t.labels[int(first_rectangle(self.space, np.array([node]))[0])])

    def _set_immobilizing(self, nodes: np.ndarray) -> None:
        """Store immobilizing nodes sorted by leaf position (contiguous per subtree)."""
        t = self._t
        nodes = np.asarray(nodes, dtype=np.int64)
        pos = t.leaf_pos[t.labels[first_rectangle(self.space, nodes)]]
        order = np.argsort(pos, kind="stable")
        t.immobilizing = nodes[order]
        self._imm_pos = pos[order]

    def _keep_strict(self) -> None:
        """Drop minima whose plateau reaches lower openings at their own level (see ``CagingGraph2D.is_immobilizing``)."""
        eps = self.space.eps
        nodes = self._t.immobilizing
        leaves = self._t.labels[first_rectangle(self.space, nodes)].tolist()
        _, _, _, p1, p2 = node_geometry(self.space, nodes)
        if _compiled(self.space.n):
            from .kernels import strict_minima

            mask = strict_minima(
                np.asarray(leaves, dtype=np.int64),
                np.linalg.norm(p1 - p2, axis=1),
                float(eps),
                *self._walk_arrays[:4],
                self._sub_min_a,
            )
            self._set_immobilizing(nodes[mask])
            return
        keep = []
        for v, leaf, d0 in zip(nodes.tolist(), leaves, np.linalg.norm(p1 - p2, axis=1).tolist()):
            if self._sub_min[leaf] < d0 - eps:
                continue
            cur, low = leaf, False
            while self._parent[cur] >= 0 and self._level[self._parent[cur]] <= d0 + eps:
                j = self._parent[cur]
                other = self._right[j] if self._left[j] == cur else self._left[j]
                if self._sub_min[other] < self._level[j] - eps:
                    low = True
                    break
                cur = j
            if not low:
                keep.append(v)
        self._set_immobilizing(np.array(keep, dtype=np.int64))

    @property
    def nodes_total(self) -> int:
        """Nodes of the whole caging graph."""
        return int(self._t.nodes_total)

    # -- storage ---------------------------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays for an npz cache entry (no pickle needed)."""
        out = {name: getattr(self._t, name) for name in _ARRAY_FIELDS if name != "vertices"}
        out["vertices"] = self.poly.vertices
        out.update({f"table_{k}": v for k, v in self.table.to_arrays().items()})
        return out

    @classmethod
    def from_arrays(cls, poly: Polygon, arrays: Mapping[str, np.ndarray]) -> MergeTree:
        """Rebuild from :meth:`to_arrays` output; the polygon must be the same."""
        if arrays["vertices"].shape != poly.vertices.shape or not np.array_equal(arrays["vertices"], poly.vertices):
            raise ValueError("cached merge tree belongs to another polygon")
        fields = {name: np.asarray(arrays[name]) for name in _ARRAY_FIELDS if name != "vertices"}
        table = MinimaTable(
            minima=np.asarray(arrays["table_minima"]),
            candidates=np.asarray(arrays["table_candidates"]),
            tunnel_src=np.asarray(arrays["table_tunnel_src"]),
            tunnel_dst=np.asarray(arrays["table_tunnel_dst"]),
            nodes_total=int(arrays["table_nodes_total"]),
        )
        return cls(poly, _Tree(**fields), table)

    # -- queries -------------------------------------------------------------
    def _walk(self, node: int, leaf: int | None = None) -> tuple[list[tuple[float, int, int]], float | None]:
        """Punctures ``(level, saddle node, subtree before the join)`` and the escape opening.

        ``leaf``: the node's leaf, when the caller has looked it up already.
        """
        cur = self._leaf_of(node) if leaf is None else leaf
        if not _compiled(self.space.n):
            return self._walk_python(node, cur)
        from .kernels import walk_many

        _, lv, sad, sub, esc = walk_many(
            np.array([node], dtype=np.int64),
            np.array([cur], dtype=np.int64),
            np.array([self.space.value(node)], dtype=float),
            float(self.space.eps),
            *self._walk_arrays,
        )
        e = float(esc[0])
        return list(zip(lv.tolist(), sad.tolist(), sub.tolist())), None if math.isnan(e) else e

    def _walk_python(self, node: int, leaf: int) -> tuple[list[tuple[float, int, int]], float | None]:
        """:meth:`_walk` in Python: the reference of the compiled walk."""
        eps = self.space.eps
        cur = leaf
        d0 = self.space.value(node)
        parent, level, left, right = self._parent, self._level, self._left, self._right
        sub_min, escape = self._sub_min, self._escape
        sets: list[tuple[float, int, int]] = []
        if sub_min[cur] < d0 - eps:
            # The node's own basin already goes lower: a puncture at its level.
            sets.append((d0, node, cur))
            if escape[cur]:
                return sets, d0
        while True:
            j = parent[cur]
            if j < 0:
                return sets, None
            other = right[j] if left[j] == cur else left[j]
            lv = level[j]
            if sub_min[other] < lv - eps and not (sets and lv <= sets[-1][0] + eps):
                sets.append((lv, self._saddle[j], cur))
            if escape[other]:
                return sets, (sets[-1][0] if sets else lv)
            cur = j

    def _puncture_levels(self, heads: list[int], leaves: list[int]) -> list[tuple[list[float], float | None]]:
        """Puncture levels and escape opening of many grasps (:meth:`_walk`); compiled for long listings."""
        if len(heads) < COMPILED_WALK_MIN or not jit_enabled():
            out = []
            for h, leaf in zip(heads, leaves):
                sets, esc = self._walk_python(h, leaf)
                out.append(([s[0] for s in sets], esc))
            return out
        from .kernels import walk_many

        start, levels, _, _, esc = walk_many(
            np.asarray(heads, dtype=np.int64),
            np.asarray(leaves, dtype=np.int64),
            np.array([self.space.value(h) for h in heads], dtype=float),
            float(self.space.eps),
            *self._walk_arrays,
        )
        bounds = start.tolist()
        return [
            (levels[bounds[i] : bounds[i + 1]].tolist(), None if math.isnan(e) else e)
            for i, e in enumerate(esc.tolist())
        ]

    def _grasps_in(self, subtree: int) -> list[int]:
        lo, hi = int(self._t.leaf_lo[subtree]), int(self._t.leaf_hi[subtree])
        mask = (self._imm_pos >= lo) & (self._imm_pos < hi)
        return [int(v) for v in self._t.immobilizing[mask]]

    def _rects_in(self, subtree: int, level: float) -> np.ndarray:
        t = self._t
        lo, hi = int(t.leaf_lo[subtree]), int(t.leaf_hi[subtree])
        pos = t.leaf_pos[t.labels]
        idx = np.flatnonzero((pos >= lo) & (pos < hi) & (t.rect < level - self.space.eps))
        return np.stack(np.divmod(idx, self.space.n), axis=1)

    def escape_opening(self, node: int) -> float | None:
        """sigma_esc of an immobilizing grasp node."""
        return self._walk(node)[1]

    def query(
        self, grasp: Mapping[str, Any], report: NormalizationReport | None = None, extent: bool = True
    ) -> CageResult:
        """Caging sets around a grasp, read from the tree (same shape as ``cage2d``)."""
        t0 = time.perf_counter()
        space = self.space
        graph = CagingGraph2D(space, self.table)
        placement = place_grasp(space, grasp)
        start = placement_grasp(space, placement)
        node, _ = squeeze(graph, placement)
        squeezed = placement.node != node
        stats = {
            "nodes_explored": 0,
            "nodes_total": self.nodes_total,
            "tunnel_edges": graph.tunnel_edges,
            "elapsed_s": 0.0,
            "method": "merge_tree",
        }
        notes = holes_ignored_notes(report)
        if space.is_escape(node) or not graph.is_immobilizing(node):
            notes.append("squeezing from this placement lets the fingers meet: the object is not caged there")
            stats["elapsed_s"] = time.perf_counter() - t0
            return CageResult(
                False,
                start,
                squeezed,
                None,
                None,
                node_grasp(space, node) if space.is_escape(node) else None,
                [],
                [],
                stats,
                polygon=polygon_report(self.poly, report),
                notes=notes,
            )
        if squeezed:
            notes.append("the start is not an immobilizing grasp; it was squeezed onto the one it closes to")
        sets, esc = self._walk(node)
        levels = [s[0] for s in sets]
        saddles = [s[1] for s in sets]
        grasps = [self._grasps_in(s[2]) for s in sets]
        rects = [self._rects_in(s[2], s[0]) if extent else np.zeros((0, 2), dtype=np.int64) for s in sets]
        caging = caging_sets_from(space, levels, saddles, grasps, rects)
        if not extent:
            for c in caging:
                c["extent"] = None
        stats["elapsed_s"] = time.perf_counter() - t0
        grasp_caged = esc is not None and bool(caging)
        caged, caged_below, note = judge_start(start["opening"], grasp_caged, esc, space.eps)
        if note:
            notes.append(note)
        return CageResult(
            caged=caged,
            grasp_caged=grasp_caged,
            caged_below=caged_below,
            start=start,
            squeezed=squeezed,
            immobilizing_grasp=node_grasp(space, node),
            escape_opening=esc,
            escape_point=None,
            caging_sets=caging,
            trace=[],
            stats=stats,
            polygon=polygon_report(self.poly, report),
            notes=notes,
        )

    def immobilizing_nodes(self) -> np.ndarray:
        """(g,) int: node ids of every immobilizing grasp (both finger orders)."""
        return self._t.immobilizing.copy()

    def node_of(self, grasp: Mapping[str, Any]) -> int:
        """The node of a ``Grasp2D`` dict produced by this tree."""
        placement = place_grasp(
            self.space, {"finger1": {"s": grasp["finger1"]["s"]}, "finger2": {"s": grasp["finger2"]["s"]}}
        )
        if placement.node is None:
            raise ValueError("the grasp is not a node of the caging graph")
        return placement.node

    def _plateau_key(self, node: int, leaf: int) -> int:
        """The tree node holding ``node`` (in tree leaf ``leaf``) once every join at its own level is made."""
        eps = self.space.eps
        cur, d0 = leaf, self.space.value(node)
        while self._parent[cur] >= 0 and self._level[self._parent[cur]] <= d0 + eps:
            cur = self._parent[cur]
        return cur

    def immobilizing_grasps(self) -> list[dict[str, Any]]:
        """Every immobilizing grasp, once, with its puncture levels and escape opening.

        A grasp and its finger-swapped twin are one grasp (the one whose
        first node has the smaller ``(s1, s2)`` is kept); tied minima joined at their own level (fingers
        on parallel edges) are one degenerate grasp, reported with the other
        end points in ``plateau``.

        Returns
        -------
        list of dict
            ``CriticalGrasp2D`` dicts sorted by opening.
        """
        sp = self.space
        imm = self._t.immobilizing
        # Every grasp's leaf in one vectorised lookup (as _leaf_of, node by node).
        leaf_of = dict(zip(imm.tolist(), self._t.labels[first_rectangle(sp, imm)].tolist()))
        groups: dict[int, list[int]] = {}
        # Two strict minima joined at their own level have equal openings
        # (otherwise the higher one would reach lower ground), so the plateau
        # alone identifies the grasp.
        for v in imm.tolist():
            groups.setdefault(self._plateau_key(v, leaf_of[v]), []).append(v)
        # A plateau and its finger-swapped twin are one grasp: keep one of them.
        chosen: dict[int, list[int]] = {}
        for members in groups.values():
            members.sort(key=sp.params)
            key = min(min(v, sp.swapped(v)) for v in members)
            if key not in chosen or sp.params(members[0]) < sp.params(chosen[key][0]):
                chosen[key] = members
        members_of = list(chosen.values())
        heads = np.array([m[0] for m in members_of], dtype=np.int64)
        feasible, squeezing = feasibility(sp, heads)
        walks = self._puncture_levels(heads.tolist(), [leaf_of[h] for h in heads.tolist()])
        out = []
        for members, fe, sq, (punctures, esc) in zip(members_of, feasible.tolist(), squeezing.tolist(), walks):
            head = members[0]
            g = node_grasp(sp, head)
            g.update(
                critical="minimum",
                feasible=fe,
                squeezing=sq,
                immobilizing=True,
                escape_opening=esc,
                punctures=punctures,
                plateau=[node_grasp(sp, v) for v in members[1:]],
            )
            out.append(g)
        out.sort(key=lambda g: (g["opening"], g["finger1"]["s"], g["finger2"]["s"]))
        return out

    def band_escape(self, node: int, band: float) -> tuple[float | None, int | None]:
        """Escape opening of a node when every node with ``d <= band`` escapes (disc fingers), and its saddle.

        The tree's components are sublevel components, so this is :meth:`escape_opening` with
        another escape set: walking up from the node's leaf, the first join with a subtree whose
        minimum is at most ``band`` is where the fingers reach the band, as the search with the
        band as escape set (``solver.planar.discs``) finds it. A node at or below the band, or in a
        basin that reaches it, escapes at its own opening.

        Parameters
        ----------
        node : int
            A node of the caging graph (normally the immobilizing grasp a squeeze ends at).
        band : float
            Escape level (tolerance included by the caller).

        Returns
        -------
        opening : float or None
            The escape opening (at least the node's own), None if no node is at or below the band.
        saddle : int or None
            The node the escape passes at that opening (the join's saddle, or ``node`` itself).
        """
        cur = self._leaf_of(node)
        d0 = self.space.value(node)
        if d0 <= band or self._sub_min[cur] <= band:
            return d0, node
        parent, level, left, right, sub_min = self._parent, self._level, self._left, self._right, self._sub_min
        while True:
            j = parent[cur]
            if j < 0:
                return None, None
            other = right[j] if left[j] == cur else left[j]
            if sub_min[other] <= band:
                return max(d0, level[j]), self._saddle[j]
            cur = j


def build_merge_tree(poly: Polygon) -> MergeTree:
    """Build the merge tree of a polygon's augmented caging graph.

    Parameters
    ----------
    poly : Polygon

    Returns
    -------
    MergeTree
    """
    t0 = time.perf_counter()
    n = poly.n
    space = ContactSpace(poly)
    compiled = _compiled(n)
    if compiled:
        rect, table, labels, num_leaves, lo, hi, w, s = _compiled_build(poly, space)
    else:
        ext = field_rows(poly, 0, n)
        table = build_minima_table(poly, space, field=ext)
        field = ext.core()
        # The node openings are no longer needed; free them before the graph work.
        ext.vv = ext.ve = ext.ev = field.vv = field.ve = field.ev = np.empty(0)
        del ext
        labels = _basins(n, field.rect_arg)
        lo, hi, w, s = _cross_edges(space, field, labels, table)
        num_leaves = int(labels.max()) + 1
        rect = field.rect.ravel()
    if compiled:
        from .kernels import join_tree, leaf_minima, leaf_order

        leaf_min, leaf_escape = leaf_minima(labels, rect, num_leaves, float(poly.eps))
        parent, level, saddle, left, right = join_tree(num_leaves, leaf_min, lo, hi, w, s)
        leaf_lo, leaf_hi, leaf_pos = leaf_order(num_leaves, parent, left, right)
    else:
        leaf_min = np.full(num_leaves, np.inf)
        np.minimum.at(leaf_min, labels, rect)
        leaf_escape = np.zeros(num_leaves, dtype=bool)
        leaf_escape[labels[rect <= poly.eps]] = True
        lo, hi, w, s = _spanning_edges(num_leaves, lo, hi, w, s)
        parent, level, saddle, left, right = _kruskal(num_leaves, leaf_min, leaf_escape, lo, hi, w, s)
        leaf_lo, leaf_hi, leaf_pos = _leaf_order(num_leaves, parent, left, right)
    nodes_total = np.array(table.nodes_total)
    tree = _Tree(
        labels,
        rect,
        leaf_min,
        leaf_escape,
        parent,
        level,
        saddle,
        left,
        right,
        leaf_lo,
        leaf_hi,
        leaf_pos,
        table.candidates.copy(),
        nodes_total,
    )
    merge_tree = MergeTree(poly, tree, table)
    merge_tree._keep_strict()
    merge_tree.elapsed_s = time.perf_counter() - t0
    return merge_tree
