"""One finger inside a hole, the other outside the object (thesis Section 2.11, Fig. 2.19b).

With finger 1 in hole ``K`` and finger 2 outside the outer ring, the object can never
escape (the material between the fingers keeps them apart, so they cannot meet), but it
can turn: the question is from which placements, up to which opening, the object cannot
turn round and round between the fingers.

Contact space is the torus ``U = dH x dO`` of finger 1 on the hole's boundary and finger 2
on the outer boundary, ``d(s1, s2) = |p1 - p2|``; rectangle ``R_ab`` holds finger 1 on
hole edge ``a`` and finger 2 on outer edge ``b``. ``d`` is convex on every rectangle (the
distance between points of two segments), so the nodes and star edges of the one-ring
solver (docs/design.md#planar-graph) carry over: ``VV(i, j)`` both fingers at vertices
(hole vertex ``i``, outer vertex ``j``), ``VE(i, j)`` finger 1 at hole vertex ``i`` and
finger 2 at its foot on outer edge ``j``, ``EV(i, j)`` finger 1 at the foot of outer vertex
``j`` on hole edge ``i``. The hole's ring is taken clockwise (``solver.planar.holes``) and
the outer ring counter-clockwise, so the object lies to the left of every edge of both and
the local predicates (free directions, normal cones, ray casts) apply unchanged. Tunnel
edges (Algorithm 2.2) leave every local minimum where a finger can move straight toward
the other: finger 1 across the hole, finger 2 through the outside.

Turning. The direction ``theta`` of ``p2 - p1`` is continuous on the free configuration
space (the fingers never meet). The hole is a disc, so finger 1 going round the hole
with finger 2 fixed outside does not turn ``theta``; finger 2 going once round the
outer ring with finger 1 fixed in the hole turns it once. The object can turn round
and round exactly when the sublevel component of the grasp holds a loop along which
``theta`` winds (a loop of class ``(a, b)`` in ``U`` with ``b != 0``: ``(1, 0)`` is finger 1
circling the hole, no turn). Every graph edge is a path along which ``p2 - p1`` moves on a
straight segment that misses 0 (inside a rectangle both fingers move along segments;
a tunnel first moves one finger radially, which keeps ``theta``), so its turn is the
principal angle between its end directions. A union-find whose elements carry an integer
turn count relative to their root (``theta`` lifted: ``phi + 2 pi k``) finds, in Kruskal
order, the first edge that closes a loop with a nonzero turn: the rotation opening.

The thesis phrases the test as "the first puncture whose sublevel set covers the entire
outer and inner boundaries ... periodic in both s1 and s2". Covering both boundaries is
not enough (a peninsula in the hole can keep finger 1 from following finger 2 round, see
docs/holes.md); the winding test above is what the free-space reference confirms. The
covering level (every vertex of both rings touched by the component) is reported as
``coverage_opening`` for comparison.

Examples
--------
A square ring (wall 1 thick): the fingers slide along a wall at opening 1 and turn once
finger 2 can go round an outer corner while finger 1 waits in the inner one, at sqrt 2.

>>> outer = [(0, 0), (4, 0), (4, 4), (0, 4)]
>>> tree = build_ring_tree(outer, [[(1, 1), (3, 1), (3, 3), (1, 3)]], 0)
>>> g = tree.immobilizing_grasps()[0]
>>> g["opening"], round(g["rotation_opening"], 6), abs(g["rotation_winding"])
(1.0, 1.414214, 1)
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import GraspError
from ..polygon import NormalizationReport, Polygon, normalize_polygon
from ..tolerance import TOL, Tolerance
from .holes import hole_polygon
from .predicates import cast_rays, direction_free, in_normal_cone

__all__ = ["RING_NOTE", "RingResult", "RingTree", "build_ring_tree", "ring_cage"]

VV, VE, EV = 0, 1, 2
KIND_NAMES = ("VV", "VE", "EV")
_TWO_PI = 2.0 * math.pi

RING_NOTE = (
    "finger 1 inside hole {k}, finger 2 outside: the fingers can never meet, so the object cannot escape; "
    "the caging sets end where it can turn a full turn between the fingers (thesis Fig. 2.19b)"
)


@dataclass
class RingResult:
    """Caging sets of a grasp with one finger in a hole; :meth:`to_dict` gives plain JSON."""

    caged: bool
    start: dict[str, Any] | None
    squeezed: bool
    immobilizing_grasp: dict[str, Any] | None
    rotation_opening: float | None
    rotation_grasp: dict[str, Any] | None
    rotation_winding: int
    coverage_opening: float | None
    caging_sets: list[dict[str, Any]]
    stats: dict[str, Any]
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "caged": self.caged,
            "start": self.start,
            "squeezed": self.squeezed,
            "immobilizing_grasp": self.immobilizing_grasp,
            "rotation_opening": self.rotation_opening,
            "rotation_grasp": self.rotation_grasp,
            "rotation_winding": self.rotation_winding,
            "coverage_opening": self.coverage_opening,
            "caging_sets": self.caging_sets,
            "stats": self.stats,
            "notes": self.notes,
        }


def _principal_turn(w0: np.ndarray, w1: np.ndarray) -> np.ndarray:
    """(k,) float: signed angle from each direction ``w0`` to ``w1``, in (-pi, pi]."""
    cross = w0[:, 0] * w1[:, 1] - w0[:, 1] * w1[:, 0]
    dot = np.einsum("ij,ij->i", w0, w1)
    return np.arctan2(cross, dot)


class RingTree:
    """Join tree of ``d`` on the torus (hole boundary) x (outer boundary), with turn counts.

    Build with :func:`build_ring_tree`. Tree nodes ``0 .. 3 m n - 1`` are the graph nodes
    (leaves, level their opening); joins are appended.

    Attributes
    ----------
    hole, outer : Polygon
        The hole's ring (clockwise) and the outer ring (counter-clockwise).
    value : (3 m n,) float
        Opening of every node (``inf`` where a foot falls outside its edge).
    p1, p2 : (3 m n, 2) float
        Finger positions of every node.
    """

    def __init__(self, hole: Polygon, outer: Polygon, hole_index: int = 0):
        t0 = time.perf_counter()
        self.hole, self.outer, self.hole_index = hole, outer, hole_index
        self.m, self.n = m, n = hole.n, outer.n
        self.mn = m * n
        self.eps = max(hole.eps, outer.eps)
        self.reports: dict[str, NormalizationReport] = {}
        # Built on first use by the queries: leaf order, immobilizing nodes, adjacency.
        self._order: tuple[list[int], list[int]] | None = None
        self._heads: list[int] | None = None
        self._adj: dict[int, list[int]] = {}
        self._nodes()
        self._rectangles()
        self._minima_and_tunnels()
        self._sweep()
        self.elapsed_s = time.perf_counter() - t0

    # -- geometry ----------------------------------------------------------
    def _nodes(self) -> None:
        hole_v, outer_v = self.hole.vertices, self.outer.vertices
        th, to = self.hole.tangents, self.outer.tangents
        lh, lo = self.hole.edge_lengths, self.outer.edge_lengths
        eps = self.eps
        w = hole_v[:, None, :] - outer_v[None, :, :]  # (m, n, 2): hole vertex minus outer vertex
        vv = np.hypot(w[..., 0], w[..., 1])
        # VE(i, j): hole vertex i, its foot on outer edge j.
        t_ve = np.einsum("mnk,nk->mn", w, to)
        ok_ve = (t_ve > eps) & (t_ve < lo[None, :] - eps)
        ve = np.where(ok_ve, np.abs(w[..., 0] * to[None, :, 1] - w[..., 1] * to[None, :, 0]), np.inf)
        foot_ve = outer_v[None, :, :] + t_ve[..., None] * to[None, :, :]
        # EV(i, j): outer vertex j, its foot on hole edge i.
        t_ev = np.einsum("mnk,mk->mn", -w, th)
        ok_ev = (t_ev > eps) & (t_ev < lh[:, None] - eps)
        ev = np.where(ok_ev, np.abs(w[..., 0] * th[:, None, 1] - w[..., 1] * th[:, None, 0]), np.inf)
        foot_ev = hole_v[:, None, :] + t_ev[..., None] * th[:, None, :]
        self.value = np.concatenate([vv.ravel(), ve.ravel(), ev.ravel()])
        hv = np.broadcast_to(hole_v[:, None, :], (self.m, self.n, 2)).reshape(-1, 2)
        ov = np.broadcast_to(outer_v[None, :, :], (self.m, self.n, 2)).reshape(-1, 2)
        self.p1 = np.concatenate([hv, hv, foot_ev.reshape(-1, 2)])
        self.p2 = np.concatenate([ov, foot_ve.reshape(-1, 2), ov])
        self.t_ve, self.t_ev = t_ve, t_ev

    def decode(self, node: int) -> tuple[int, int, int]:
        """``(kind, hole index, outer index)`` of a node."""
        kind, rest = divmod(int(node), self.mn)
        i, j = divmod(rest, self.n)
        return kind, i, j

    def params(self, node: int) -> tuple[float, float]:
        """``(s1, s2)``: arc length along the hole's (clockwise) ring and along the outer ring."""
        kind, i, j = self.decode(node)
        s1 = float(self.hole.arc[i]) + (float(self.t_ev[i, j]) if kind == EV else 0.0)
        s2 = float(self.outer.arc[j]) + (float(self.t_ve[i, j]) if kind == VE else 0.0)
        return s1, s2

    def grasp(self, node: int) -> dict[str, Any]:
        """A node as a ``Grasp2D``-shaped dict (finger 1 on the hole's ring, finger 2 on the outer ring)."""
        kind, i, j = self.decode(node)
        s1, s2 = self.params(node)
        f1 = ("edge", i) if kind == EV else ("vertex", i)
        f2 = ("edge", j) if kind == VE else ("vertex", j)
        out: dict[str, Any] = {}
        for name, p, s, f in (("finger1", self.p1[node], s1, f1), ("finger2", self.p2[node], s2, f2)):
            out[name] = {
                "point": (float(p[0]), float(p[1])),
                "s": s,
                "feature": {"kind": f[0], "index": int(f[1])},
                "ring": "hole" if name == "finger1" else "outer",
            }
        out["opening"] = float(self.value[node])
        out["node_type"] = KIND_NAMES[kind]
        return out

    # -- graph ---------------------------------------------------------------
    def _rectangles(self) -> None:
        """Rectangle nodes, minima, and the star edges (every node to its rectangle's minimum)."""
        m, n, mn = self.m, self.n, self.mn
        a = np.arange(m)[:, None]
        b = np.arange(n)[None, :]
        a1, b1 = (a + 1) % m, (b + 1) % n
        ids = np.stack(
            np.broadcast_arrays(
                a * n + b,
                a1 * n + b,
                a * n + b1,
                a1 * n + b1,
                mn + a * n + b,
                mn + a1 * n + b,
                2 * mn + a * n + b,
                2 * mn + a * n + b1,
            ),
            axis=-1,
        )  # (m, n, 8)
        vals = self.value[ids]
        low = vals.min(axis=-1)
        # Ties broken by node id, as in the one-ring solver.
        self.rect_min = np.where(vals == low[..., None], ids, np.iinfo(np.int64).max).min(axis=-1)  # (m, n)
        self.rect_low = low
        # Lowest rectangle minimum around each node: a node is a local minimum iff it is not above it.
        around = np.full(3 * mn, np.inf)
        np.minimum.at(around, ids.ravel(), np.repeat(low.ravel(), 8))
        self._around = around
        valid = np.isfinite(vals)
        src = ids[valid]
        dst = np.broadcast_to(self.rect_min[..., None], ids.shape)[valid]
        keep = src != dst
        # One edge per (node, minimum) pair; a flat key sorts far faster than rows.
        key = np.unique(src[keep] * (3 * mn) + dst[keep])
        self._star = np.stack(np.divmod(key, 3 * mn), axis=1)

    def _minima_and_tunnels(self) -> None:
        """Local minima, the candidates (no free finger), and tunnel edges at the others."""
        eps = self.eps
        v = self.value
        minima = np.flatnonzero(np.isfinite(v) & (v <= self._around + eps) & (v > eps))
        kind, rest = np.divmod(minima, self.mn)
        i, j = np.divmod(rest, self.n)
        p1, p2 = self.p1[minima], self.p2[minima]
        w = p2 - p1
        u = w / np.maximum(np.linalg.norm(w, axis=1), eps)[:, None]
        free1 = direction_free(self.hole, kind != EV, i, u)
        free2 = direction_free(self.outer, kind != VE, j, -u)
        self.minima = minima
        self.candidates = minima[~(free1 | free2)]
        self._candidate_set = frozenset(self.candidates.tolist())
        srcs, dsts = [], []
        # Finger 1 crosses the hole toward finger 2 and stops where it meets the hole's boundary.
        sel = np.flatnonzero(free1)
        if sel.size:
            _, edge = cast_rays(self.hole, p1[sel], p2[sel])
            ok = edge >= 0
            srcs.append(minima[sel][ok])
            dsts.append(self.rect_min[edge[ok], j[sel][ok]])
        # Finger 2 moves through the outside toward finger 1 until it meets the outer ring.
        sel = np.flatnonzero(free2)
        if sel.size:
            _, edge = cast_rays(self.outer, p2[sel], p1[sel])
            ok = edge >= 0
            srcs.append(minima[sel][ok])
            dsts.append(self.rect_min[i[sel][ok], edge[ok]])
        if srcs:
            src, dst = np.concatenate(srcs), np.concatenate(dsts)
            keep = src != dst
            self.tunnel_src, self.tunnel_dst = src[keep], dst[keep]
        else:
            self.tunnel_src = self.tunnel_dst = np.zeros(0, dtype=np.int64)

    def _sweep(self) -> None:
        """Kruskal over the edges by opening, with a union-find carrying turn counts."""
        src = np.concatenate([self._star[:, 0], self.tunnel_src]).astype(np.int64)
        dst = np.concatenate([self._star[:, 1], self.tunnel_dst]).astype(np.int64)
        weight = np.maximum(self.value[src], self.value[dst])
        w0, w1 = self.p2[src] - self.p1[src], self.p2[dst] - self.p1[dst]
        phi = np.arctan2(self.p2[:, 1] - self.p1[:, 1], self.p2[:, 0] - self.p1[:, 0])
        # Lifted angle of dst = lifted angle of src + principal turn; in whole turns relative
        # to the canonical angles phi of both ends:
        turns = np.rint((phi[src] + _principal_turn(w0, w1) - phi[dst]) / _TWO_PI).astype(np.int64)
        order = np.lexsort((dst, src, weight))
        self.edges_total = int(src.size)

        total = 3 * self.mn
        uf_parent = list(range(total))
        uf_pot = [0] * total  # turns of an element relative to its union-find parent
        top = list(range(total))  # tree node of each root's component
        value = self.value.tolist()
        t_parent = [-1] * total
        t_level = list(value)
        t_saddle = [-1] * total
        t_left = [-1] * total
        t_right = [-1] * total
        sub_min = list(value)
        own_rot = [math.inf] * total  # first level with a turning loop while the node is its component's top
        rot_edge: dict[int, tuple[int, int]] = {}  # tree node -> (saddle node, winding) of that loop
        full_h, full_o = (1 << self.m) - 1, (1 << self.n) - 1
        cov_h: dict[int, int] = {}
        cov_o: dict[int, int] = {}
        t_full = [False] * total
        n, mn = self.n, self.mn

        def leaf_cover(x: int) -> tuple[int, int]:
            kind, rest = divmod(x, mn)
            i, j = divmod(rest, n)
            return (1 << i if kind != EV else 0), (1 << j if kind != VE else 0)

        def find(x: int) -> tuple[int, int]:
            path = []
            while uf_parent[x] != x:
                path.append(x)
                x = uf_parent[x]
            acc = 0
            for y in reversed(path):
                acc += uf_pot[y]
                uf_pot[y] = acc
                uf_parent[y] = x
            return x, (uf_pot[path[0]] if path else 0)

        for e in order.tolist():
            u, v, k = int(src[e]), int(dst[e]), int(turns[e])
            ru, pu = find(u)
            rv, pv = find(v)
            lv = float(weight[e])
            saddle = u if value[u] >= value[v] else v
            if ru == rv:
                wind = pu + k - pv
                if wind and own_rot[top[ru]] == math.inf:
                    own_rot[top[ru]] = lv
                    rot_edge[top[ru]] = (saddle, wind)
                continue
            # Join: rv's tree under ru's root, with n_v = n_u + k.
            uf_parent[rv] = ru
            uf_pot[rv] = pu + k - pv
            ta, tb = top[ru], top[rv]
            j = len(t_level)
            t_level.append(lv)
            t_saddle.append(saddle)
            t_left.append(ta)
            t_right.append(tb)
            t_parent.append(-1)
            sub_min.append(min(sub_min[ta], sub_min[tb]))
            own_rot.append(math.inf)
            t_parent[ta] = t_parent[tb] = j
            top[ru] = j
            ch_a = cov_h.pop(ru, None)
            ch_b = cov_h.pop(rv, None)
            co_a = cov_o.pop(ru, None)
            co_b = cov_o.pop(rv, None)
            if ch_a is None or co_a is None:
                ch_a, co_a = leaf_cover(ru)
            if ch_b is None or co_b is None:
                ch_b, co_b = leaf_cover(rv)
            cov_h[ru], cov_o[ru] = ch_a | ch_b, co_a | co_b
            t_full.append(cov_h[ru] == full_h and cov_o[ru] == full_o)
        sub_rot = list(own_rot)
        for j in range(total, len(t_level)):
            sub_rot[j] = min(own_rot[j], sub_rot[t_left[j]], sub_rot[t_right[j]])
        # Walks only stop where something happens: a turning loop, a join with a lower
        # basin or with a turning component. next_event jumps over the joins in between
        # (mostly single nodes joining at their own level); coverage is the first level
        # at which an ancestor touches every vertex. Parents have larger ids than children.
        eps = self.eps
        next_event = list(range(len(t_level)))
        covered: list[float | None] = [None] * len(t_level)
        for t in range(len(t_level) - 1, -1, -1):
            j = t_parent[t]
            covered[t] = t_level[t] if t_full[t] else (covered[j] if j >= 0 else None)
            if j < 0 or own_rot[t] < math.inf:
                continue
            sib = t_right[j] if t_left[j] == t else t_left[j]
            if not (sub_min[sib] < t_level[j] - eps or sub_rot[sib] < math.inf):
                next_event[t] = next_event[j]
        self._next_event, self._covered = next_event, covered
        self._parent, self._level, self._saddle = t_parent, t_level, t_saddle
        self._left, self._right, self._sub_min = t_left, t_right, sub_min
        self._own_rot, self._sub_rot, self._rot_edge = own_rot, sub_rot, rot_edge

    # -- queries -----------------------------------------------------------
    def _sibling(self, cur: int, j: int) -> int:
        return self._right[j] if self._left[j] == cur else self._left[j]

    def walk(self, node: int) -> dict[str, Any]:
        """Punctures, rotation opening and coverage level of the grasp at ``node``.

        Returns
        -------
        dict
            ``punctures``: ``(level, saddle node, tree node before the join)`` below the
            rotation; ``rotation``: ``(level, saddle node, winding, tree node before it)`` or None;
            ``coverage``: the first level at which the component touches every vertex of
            both rings, or None.
        """
        eps = self.eps
        parent, level = self._parent, self._level
        cur = int(node)
        sets: list[tuple[float, int, int]] = []
        rotation: tuple[float, int, int, int] | None = None
        while True:
            cur = self._next_event[cur]
            j = parent[cur]
            nxt = level[j] if j >= 0 else math.inf
            if self._own_rot[cur] <= nxt:
                saddle, wind = self._rot_edge[cur]
                rotation = (self._own_rot[cur], saddle, wind, cur)
                break
            if j < 0:
                break
            other = self._sibling(cur, j)
            lv = level[j]
            if self._sub_min[other] < lv - eps and not (sets and lv <= sets[-1][0] + eps):
                sets.append((lv, self._saddle[j], cur))
            if self._sub_rot[other] < math.inf:
                rotation = (lv, self._saddle[j], self._first_winding(other), cur)
                break
            cur = j
        coverage = self._covered[int(node)]
        if rotation is not None:
            sets = [s for s in sets if s[0] < rotation[0] - eps]
        return {"punctures": sets, "rotation": rotation, "coverage": coverage}

    def _first_winding(self, t: int) -> int:
        """Winding of the first turning loop recorded in the subtree of tree node ``t``."""
        stack, best = [t], (math.inf, 0)
        while stack:
            x = stack.pop()
            if self._sub_rot[x] == math.inf:
                continue
            if self._own_rot[x] < best[0]:
                best = (self._own_rot[x], self._rot_edge[x][1])
            if self._left[x] >= 0:
                stack.extend((self._left[x], self._right[x]))
        return best[1]

    def _plateau_top(self, node: int) -> tuple[int, bool]:
        """The tree node holding ``node`` after every join at its own level; whether it stays strict."""
        eps = self.eps
        d0 = float(self.value[node])
        cur, strict = int(node), True
        while self._parent[cur] >= 0 and self._level[self._parent[cur]] <= d0 + eps:
            j = self._parent[cur]
            if self._sub_min[self._sibling(cur, j)] < self._level[j] - eps:
                strict = False
            cur = j
        return cur, strict

    def is_immobilizing(self, node: int) -> bool:
        """A local minimum with no finger free and no way down at its own level."""
        if node not in self._candidate_set:
            return False
        return self._plateau_top(node)[1]

    def _leaf_order(self) -> tuple[list[int], list[int]]:
        """``(lo, hi)``: the leaves of tree node ``t``'s subtree are those at positions ``lo[t] .. hi[t] - 1``."""
        if self._order is None:
            total = len(self._level)
            lo, hi = [0] * total, [0] * total
            position = 0
            for root in (t for t in range(total) if self._parent[t] < 0):
                stack = [(root, False)]
                while stack:
                    x, done = stack.pop()
                    if done:
                        hi[x] = position
                        continue
                    lo[x] = position
                    if self._left[x] < 0:
                        position += 1
                        hi[x] = position
                        continue
                    stack.extend(((x, True), (self._right[x], False), (self._left[x], False)))
            self._order = (lo, hi)
        return self._order

    def _in_subtree(self, nodes: list[int], t: int) -> list[int]:
        """The ``nodes`` (graph nodes, tree leaves) in the subtree of tree node ``t``."""
        lo, hi = self._leaf_order()
        return [v for v in nodes if lo[t] <= lo[v] < hi[t]]

    def _below(self, node: int, t: int, level: float) -> int:
        """The subtree holding ``node`` just below ``level``: from ``t`` down past joins at that level (ties)."""
        lo, hi = self._leaf_order()
        while self._left[t] >= 0 and self._level[t] >= level - self.eps:
            left = self._left[t]
            t = left if lo[left] <= lo[node] < hi[left] else self._right[t]
        return t

    def feasibility(self, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Opposing contact normals (feasible) and each finger pushing toward the other (squeezing).

        Parameters
        ----------
        nodes : (k,) int

        Returns
        -------
        feasible, squeezing : (k,) bool
        """
        nodes = np.asarray(nodes, dtype=np.int64)
        kind, rest = np.divmod(nodes, self.mn)
        i, j = np.divmod(rest, self.n)
        w = self.p2[nodes] - self.p1[nodes]
        u = w / np.linalg.norm(w, axis=1)[:, None]
        v1, v2 = kind != EV, kind != VE
        squeezing = in_normal_cone(self.hole, v1, i, u) & in_normal_cone(self.outer, v2, j, -u)
        stretching = in_normal_cone(self.hole, v1, i, -u) & in_normal_cone(self.outer, v2, j, u)
        return squeezing | stretching, squeezing

    def caging_sets(self, node: int, walk: Mapping[str, Any]) -> list[dict[str, Any]]:
        """``CagingSet``-shaped dicts: one per puncture, the last bounded by the rotation opening."""
        limits = list(walk["punctures"])
        rot = walk["rotation"]
        if rot is not None:
            limits.append((rot[0], rot[1], rot[3]))
        heads = self._immobilizing_heads()
        out = []
        for k, (lv, saddle, t) in enumerate(limits):
            kind = "maximal" if k == len(limits) - 1 else ("initial" if k == 0 else "intermediate")
            out.append(
                {
                    "kind": kind,
                    "max_opening": float(lv),
                    "puncture": self.grasp(saddle),
                    "grasps": [self.grasp(g) for g in self._in_subtree(heads, self._below(node, t, lv))],
                    "extent": None,
                }
            )
        return out

    def _immobilizing_heads(self) -> list[int]:
        if self._heads is None:
            self._heads = [v for v in self.candidates.tolist() if self.is_immobilizing(v)]
        return self._heads

    def immobilizing_grasps(self) -> list[dict[str, Any]]:
        """Every immobilizing grasp with finger 1 in the hole, once, with its rotation opening.

        Tied minima joined at their own level (fingers across parallel walls) are one
        degenerate grasp, the other end points listed in ``plateau``.

        Returns
        -------
        list of dict
            ``Grasp2D``-shaped dicts with ``punctures`` (caging set limits below the
            rotation), ``rotation_opening``, ``rotation_winding`` (turns of the loop found),
            ``coverage_opening`` (the thesis's covering reading), ``feasible``,
            ``squeezing``; sorted by opening.
        """
        groups: dict[int, list[int]] = {}
        for v in self._immobilizing_heads():
            groups.setdefault(self._plateau_top(v)[0], []).append(v)
        members_of = [sorted(g, key=self.params) for g in groups.values()]
        if not members_of:
            return []
        heads = np.array([g[0] for g in members_of], dtype=np.int64)
        feasible, squeezing = self.feasibility(heads)
        out = []
        for members, fe, sq in zip(members_of, feasible.tolist(), squeezing.tolist()):
            walk = self.walk(members[0])
            rot = walk["rotation"]
            g = self.grasp(members[0])
            g.update(
                critical="minimum",
                feasible=fe,
                squeezing=sq,
                immobilizing=True,
                punctures=[float(s[0]) for s in walk["punctures"]],
                rotation_opening=None if rot is None else float(rot[0]),
                rotation_winding=0 if rot is None else int(rot[2]),
                coverage_opening=None if walk["coverage"] is None else float(walk["coverage"]),
                plateau=[self.grasp(v) for v in members[1:]],
            )
            out.append(g)
        out.sort(key=lambda g: (g["opening"], g["finger1"]["s"], g["finger2"]["s"]))
        return out

    # -- closing from a placement -------------------------------------------
    def _rects_of(self, feature: tuple[str, int], count: int) -> list[int]:
        kind, idx = feature
        return [idx] if kind == "edge" else [(idx - 1) % count, idx]

    def squeeze_from(
        self, f1: tuple[str, int], f2: tuple[str, int], at: tuple[np.ndarray, np.ndarray] | None = None
    ) -> tuple[int, list[int]]:
        """Close the fingers from a placement (features of finger 1 on the hole, finger 2 outside).

        Parameters
        ----------
        f1, f2 : (str, int)
            Each finger's feature (``"vertex"`` or ``"edge"``, index in its ring).
        at : ((2,) float, (2,) float), optional
            The finger points; when they are a node, the descent starts there (a start on a
            plateau of tied grasps stays where it is).

        Returns
        -------
        node : int
            The local minimum reached (immobilizing unless the descent stalls).
        path : list of int
        """
        eps = self.eps
        rects = [(a, b) for a in self._rects_of(f1, self.m) for b in self._rects_of(f2, self.n)]
        node = int(min((int(self.rect_min[a, b]) for a, b in rects), key=lambda x: (self.value[x], x)))
        if at is not None:
            near = np.flatnonzero(
                (np.hypot(*(self.p1 - at[0]).T) <= eps)
                & (np.hypot(*(self.p2 - at[1]).T) <= eps)
                & np.isfinite(self.value)
            )
            if near.size:
                node = int(near[0])
        path = [node]
        tunnels: dict[int, list[int]] = {}
        for s, d in zip(self.tunnel_src.tolist(), self.tunnel_dst.tolist()):
            tunnels.setdefault(s, []).append(d)
        while not self.is_immobilizing(node):
            d0 = self.value[node]
            kind, i, j = self.decode(node)
            ra = [i] if kind == EV else [(i - 1) % self.m, i]
            rb = [j] if kind == VE else [(j - 1) % self.n, j]
            lower = [int(self.rect_min[a, b]) for a in ra for b in rb] + tunnels.get(node, [])
            lower = [x for x in lower if self.value[x] < d0 - eps]
            if not lower:
                lower = self._plateau_exit(node)
            if not lower:
                break
            node = min(lower, key=lambda x: (self.value[x], x))
            path.append(node)
        return node, path

    def _plateau_exit(self, node: int) -> list[int]:
        """Nodes below ``node`` reachable along edges no higher than it (a flood over its plateau)."""
        eps = self.eps
        d0 = float(self.value[node])
        adj = self._adj
        if not adj:
            for s, d in np.concatenate([self._star, np.stack([self.tunnel_src, self.tunnel_dst], axis=1)]).tolist():
                adj.setdefault(s, []).append(d)
                adj.setdefault(d, []).append(s)
            self._adj = adj
        seen, frontier = {node}, [node]
        while frontier:
            nxt = []
            for x in frontier:
                for y in adj.get(x, []):
                    if y in seen or self.value[y] > d0 + eps:
                        continue
                    if self.value[y] < d0 - eps:
                        return [y]
                    seen.add(y)
                    nxt.append(y)
            frontier = nxt
        return []


def build_ring_tree(outer: Any, holes: Sequence[Any], k: int, tol: Tolerance = TOL) -> RingTree:
    """The join tree for finger 1 in hole ``k`` and finger 2 outside the outer ring.

    Parameters
    ----------
    outer : (n, 2) float
        The object's outer ring, either orientation.
    holes : sequence of (m, 2) float
        Its interior rings.
    k : int
        The hole holding finger 1.

    Returns
    -------
    RingTree

    Raises
    ------
    GeometryError
        As :func:`solver.planar.holes.hole_polygon` (``bad_hole``, ``invalid_hole``...) and
        :func:`solver.polygon.normalize_polygon` for the outer ring.
    """
    hole, hole_report = hole_polygon(outer, holes, k, tol=tol)
    outer_poly, outer_report = normalize_polygon(outer, tol=tol)
    tree = RingTree(hole, outer_poly, k)
    tree.reports = {"hole": hole_report, "outer": outer_report}
    return tree


def _finger(poly: Polygon, spec: Any, name: str, snap: float | None) -> tuple[float, tuple[str, int]]:
    """Arc length and feature of a finger given by ``point`` or ``s`` on one ring."""
    if not isinstance(spec, Mapping):
        raise GraspError("bad_grasp", f"{name} is missing or not an object", {"finger": name})
    given = [key for key in ("point", "s") if spec.get(key) is not None]
    if len(given) != 1:
        raise GraspError("bad_grasp", f"{name}: give exactly one of point, s", {"finger": name})
    if given[0] == "point":
        s_arr, dist, _ = poly.project(np.asarray(spec["point"], dtype=float)[None, :])
        limit = snap if snap is not None else poly.tol.snap_length(poly.scale)
        if float(dist[0]) > limit:
            raise GraspError(
                "grasp_off_boundary",
                f"{name} is {float(dist[0]):.6g} from its ring (snapping tolerance {limit:.6g})",
                {"finger": name, "distance": float(dist[0])},
            )
        s = float(s_arr[0])
    else:
        s = float(np.mod(float(spec["s"]), poly.perimeter))
    edge = int(np.clip(np.searchsorted(poly.arc, s, side="right") - 1, 0, poly.n - 1))
    local = s - float(poly.arc[edge])
    if local <= poly.eps:
        return s, ("vertex", edge)
    if local >= float(poly.edge_lengths[edge]) - poly.eps:
        return s, ("vertex", (edge + 1) % poly.n)
    return s, ("edge", edge)


def ring_cage(tree: RingTree, spec: Mapping[str, Any], snap_tolerance: float | None = None) -> RingResult:
    """Caging sets from a placement with finger 1 on the hole's boundary and finger 2 on the outer ring.

    The fingers close onto an immobilizing grasp; its caging sets run until the object
    can turn round and round (the rotation opening). The start is caged when its own
    opening is below that.

    Parameters
    ----------
    tree : RingTree
    spec : mapping
        ``{"finger1": {"point": (x, y)} or {"s": s1}, "finger2": ...}``; ``s1`` is arc
        length along the hole's ring clockwise from its normalised vertex 0.
    snap_tolerance : float, optional

    Returns
    -------
    RingResult
    """
    t0 = time.perf_counter()
    s1, f1 = _finger(tree.hole, spec.get("finger1"), "finger1", snap_tolerance)
    s2, f2 = _finger(tree.outer, spec.get("finger2"), "finger2", snap_tolerance)
    p1, p2 = tree.hole.point_at(s1), tree.outer.point_at(s2)
    opening = float(np.hypot(*(p1 - p2)))
    start: dict[str, Any] = {
        "finger1": {"point": (float(p1[0]), float(p1[1])), "s": s1, "ring": "hole"},
        "finger2": {"point": (float(p2[0]), float(p2[1])), "s": s2, "ring": "outer"},
        "opening": opening,
    }
    node, path = tree.squeeze_from(f1, f2, (p1, p2))
    moved = float(np.hypot(*(tree.p1[node] - p1)) + np.hypot(*(tree.p2[node] - p2)))
    squeezed = len(path) > 1 or moved > tree.eps
    stats = {
        "nodes_total": int(np.isfinite(tree.value).sum()),
        "edges_total": tree.edges_total,
        "tunnel_edges": int(tree.tunnel_src.size),
        "method": "ring_tree",
    }
    notes = [RING_NOTE.format(k=tree.hole_index)]
    if not tree.is_immobilizing(node):
        stats["elapsed_s"] = time.perf_counter() - t0 + tree.elapsed_s
        notes.append("closing from this placement reaches no immobilizing grasp")
        return RingResult(False, start, squeezed, None, None, None, 0, None, [], stats, notes)
    walk = tree.walk(node)
    rot = walk["rotation"]
    rot_level = None if rot is None else float(rot[0])
    caged = rot_level is not None and rot_level > opening + tree.eps
    if rot_level is not None and not caged:
        notes.append(
            f"the start's opening {start['opening']:.6g} is not below the rotation opening {rot_level:.6g}: "
            "the object can already turn a full turn between the fingers"
        )
    stats["elapsed_s"] = time.perf_counter() - t0 + tree.elapsed_s
    return RingResult(
        caged=caged,
        start=start,
        squeezed=squeezed,
        immobilizing_grasp=tree.grasp(node),
        rotation_opening=rot_level,
        rotation_grasp=None if rot is None else tree.grasp(rot[1]),
        rotation_winding=0 if rot is None else int(rot[2]),
        coverage_opening=None if walk["coverage"] is None else float(walk["coverage"]),
        caging_sets=tree.caging_sets(node, walk),
        stats=stats,
        notes=notes,
    )
