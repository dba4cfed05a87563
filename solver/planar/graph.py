"""The augmented caging graph, generated lazily as a search expands it.

Edges (docs/design.md#planar-graph): every node of a rectangle is joined to the
rectangle's minimum node (a star; for bottleneck paths it is equivalent to
the thesis's complete graph), and the tunnel (retraction) edges of the
per-object :class:`~.minima.MinimaTable` join non-immobilizing local minima
to lower nodes (Algorithm 2.2); they are followed in both directions.
"""

from __future__ import annotations

from .contact import ContactSpace
from .minima import MinimaTable

__all__ = ["CagingGraph2D"]


class CagingGraph2D:
    """Lazy augmented caging graph of a polygon (implements ``search.CagingGraph``).

    Parameters
    ----------
    space : ContactSpace
    table : MinimaTable
        Local minima and tunnel edges of the polygon (one per object).
    tunnels : bool, optional
        Add tunnel edges (default). Off only to demonstrate their necessity.
    """

    def __init__(self, space: ContactSpace, table: MinimaTable, tunnels: bool = True):
        self.space = space
        self.table = table
        self.tunnels = tunnels
        self.tunnel_edges = 0
        self.value = space.value
        self.is_escape = space.is_escape
        self._immobilizing: dict[int, bool] = {}

    def neighbours(self, node: int) -> list[int]:
        """Star neighbours on every rectangle of the node, plus its tunnel edges (both directions)."""
        entry = self.space.rectangle_entry
        out: list[int] = []
        for key in self.space.rectangle_keys(node):
            m, nodes = entry(key)
            if m != node:
                out.append(m)
            else:
                out.extend(nodes)
        if self.tunnels:
            tunnels = self.table.tunnels_at(node)
            if tunnels:
                self.tunnel_edges += len(tunnels)
                out.extend(tunnels)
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
                self.value(node) > self.space.eps and self.table.is_candidate(node) and self.plateau_exit(node) is None
            )
            self._immobilizing[node] = cached
        return cached

    def plateau_exit(self, node: int) -> int | None:
        """A node below ``d(node)`` reachable without exceeding ``d(node)`` (ties within tolerance), if any.

        A flood over the plateau of nodes tied with ``node``; returns the
        first strictly lower node it meets.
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
