"""The augmented caging graph, generated lazily as a search expands it.

Edges (DESIGN.md section 3): every node of a rectangle is joined to the
rectangle's minimum node (a star; for bottleneck paths it is equivalent to
the thesis's complete graph), and every non-immobilizing local minimum gets
a tunnel (retraction) edge per finger that can leave the boundary toward the
other finger (Algorithm 2.2).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Sequence

import numpy as np

from .contact import VV, ContactSpace
from .predicates import cast_rays, direction_free

__all__ = ["CagingGraph2D", "free_fingers", "retraction_targets"]


class CagingGraph2D:
    """Lazy augmented caging graph of a polygon (implements ``search.CagingGraph``).

    Parameters
    ----------
    space : ContactSpace
    tunnels : bool, optional
        Add tunnel edges (default). Off only to demonstrate their necessity.
    """

    def __init__(self, space: ContactSpace, tunnels: bool = True):
        self.space = space
        self.poly = space.polygon
        self.tunnels = tunnels
        self.tunnel_edges = 0
        self.value = lru_cache(maxsize=None)(space.value)
        self.is_escape = space.is_escape
        self._tunnel_cache: dict[int, tuple[int, ...]] = {}
        self._immobilizing: dict[int, bool] = {}

    def neighbours(self, node: int) -> list[int]:
        """Star neighbours on every rectangle of the node, plus its tunnel targets."""
        sp = self.space
        out: list[int] = []
        for a, b in sp.rectangles(node):
            m = sp.rectangle_min(a, b)
            if m != node:
                out.append(m)
            else:
                out.extend(v for v in sp.rectangle_nodes(a, b) if v != node)
        if self.tunnels and sp.is_local_min(node):
            out.extend(self.tunnel_targets(node))
        return out

    def is_immobilizing(self, node: int) -> bool:
        """A local minimum with ``d > 0``, no finger free, and no way down at its own level.

        The last condition matters with ties: on parallel walls a local
        minimum can lie on a plateau of equal openings that leads to lower
        ones (fingers sliding along a bar to its end); such a node closes
        onto nothing and is not an immobilizing grasp.
        """
        cached = self._immobilizing.get(node)
        if cached is None:
            cached = (
                self.value(node) > self.space.eps
                and self.space.is_local_min(node)
                and not any(free_fingers(self.space, node))
                and self.plateau_exit(node) is None
            )
            self._immobilizing[node] = cached
        return cached

    def plateau_exit(self, node: int) -> int | None:
        """A node below ``d(node)`` reachable without exceeding ``d(node)`` (ties within tolerance), if any.

        Returns the lowest neighbour found by a flood over the plateau.
        """
        eps = self.space.eps
        d0 = self.value(node)
        seen = {node}
        frontier = [node]
        while frontier:
            nxt = []
            for v in frontier:
                for w in self.neighbours(v):
                    if w in seen:
                        continue
                    seen.add(w)
                    dw = self.value(w)
                    if dw < d0 - eps:
                        return w
                    if dw <= d0 + eps:
                        nxt.append(w)
            frontier = nxt
        return None

    def tunnel_targets(self, node: int) -> tuple[int, ...]:
        """End nodes of the retraction edges leaving a local minimum (cached)."""
        cached = self._tunnel_cache.get(node)
        if cached is None:
            cached = retraction_targets(self.space, [node])[0]
            self.tunnel_edges += len(cached)
            self._tunnel_cache[node] = cached
        return cached


def free_fingers(space: ContactSpace, node: int) -> tuple[bool, bool]:
    """Whether finger 1 / finger 2 of a node can move straight toward the other."""
    x1, y1, x2, y2 = space.points(node)
    d = math.hypot(x2 - x1, y2 - y1)
    if d <= space.eps:
        return False, False
    ux, uy = (x2 - x1) / d, (y2 - y1) / d
    f1, f2 = space.finger_features(node)
    return direction_free(space.polygon, f1, ux, uy), direction_free(space.polygon, f2, -ux, -uy)


def retraction_targets(space: ContactSpace, nodes: Sequence[int]) -> list[tuple[int, ...]]:
    """Tunnel-edge end nodes for each of ``nodes`` (Algorithm 2.2, batched).

    Each finger that is free retracts along the segment toward the other
    finger until it hits the boundary; the edge ends at the minimum node of
    the rectangle holding the hit configuration, or at an escape node when
    the finger reaches the other one. Along the way the opening only
    decreases, so every such edge is a real path in free space.

    Parameters
    ----------
    space : ContactSpace
    nodes : sequence of int

    Returns
    -------
    list of tuple of int
        Per node, its tunnel targets (empty when no finger is free).
    """
    movers: list[tuple[int, int]] = []
    origins: list[tuple[float, float]] = []
    ends: list[tuple[float, float]] = []
    for k, node in enumerate(nodes):
        if space.value(node) <= space.eps:
            continue
        x1, y1, x2, y2 = space.points(node)
        for f, free in enumerate(free_fingers(space, node)):
            if free:
                movers.append((k, f))
                origins.append((x1, y1) if f == 0 else (x2, y2))
                ends.append((x2, y2) if f == 0 else (x1, y1))
    out: list[list[int]] = [[] for _ in nodes]
    if movers:
        t, edge = cast_rays(space.polygon, np.array(origins), np.array(ends))
        for (k, f), tf, ef in zip(movers, t.tolist(), edge.tolist()):
            node = nodes[k]
            still_edge = space.finger_features(node)[1 - f][1]
            if ef < 0 or tf >= 1.0 - space.eps / space.value(node):
                target = space.node(VV, still_edge, still_edge)
            else:
                target = space.rectangle_min(*((ef, still_edge) if f == 0 else (still_edge, ef)))
            if target != node:
                out[k].append(target)
    return [tuple(v) for v in out]
