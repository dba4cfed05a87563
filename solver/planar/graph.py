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

import numpy as np

from .contact import VE, VV, ContactSpace
from .predicates import cast_rays, direction_free

__all__ = ["CagingGraph2D"]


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

    def free_fingers(self, node: int) -> tuple[bool, bool]:
        """Whether finger 1 / finger 2 can move straight toward the other."""
        x1, y1, x2, y2 = self.space.points(node)
        d = math.hypot(x2 - x1, y2 - y1)
        if d <= self.space.eps:
            return False, False
        ux, uy = (x2 - x1) / d, (y2 - y1) / d
        f1, f2 = self.space.finger_features(node)
        return direction_free(self.poly, f1, ux, uy), direction_free(self.poly, f2, -ux, -uy)

    def is_immobilizing(self, node: int) -> bool:
        """A local minimum with ``d > 0`` where neither finger is free."""
        if self.value(node) <= self.space.eps or not self.space.is_local_min(node):
            return False
        return not any(self.free_fingers(node))

    def tunnel_targets(self, node: int) -> tuple[int, ...]:
        """End nodes of the retraction edges leaving a local minimum.

        Each free finger retracts along the segment toward the other finger
        until it hits the boundary; the edge ends at the minimum node of the
        rectangle holding the hit configuration, or at an escape node when the
        finger reaches the other one.
        """
        cached = self._tunnel_cache.get(node)
        if cached is not None:
            return cached
        sp = self.space
        if self.value(node) <= sp.eps:
            self._tunnel_cache[node] = ()
            return ()
        free = self.free_fingers(node)
        x1, y1, x2, y2 = sp.points(node)
        feats = sp.finger_features(node)
        movers = [f for f in (0, 1) if free[f]]
        targets: list[int] = []
        if movers:
            pts = np.array([[x1, y1], [x2, y2]])
            origins = np.array([pts[f] for f in movers])
            ends = np.array([pts[1 - f] for f in movers])
            t, edge = cast_rays(self.poly, origins, ends)
            d = math.hypot(x2 - x1, y2 - y1)
            for f, tf, ef in zip(movers, t.tolist(), edge.tolist()):
                still = feats[1 - f]
                still_edge = still[1]
                if ef < 0 or tf >= 1.0 - sp.eps / d:
                    targets.append(sp.node(VV, still_edge, still_edge))
                    continue
                rect = (ef, still_edge) if f == 0 else (still_edge, ef)
                targets.append(sp.rectangle_min(*rect))
        out = tuple(v for v in targets if v != node)
        self.tunnel_edges += len(out)
        self._tunnel_cache[node] = out
        return out
