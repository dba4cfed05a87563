"""The augmented caging graph of a mesh, generated lazily as the search expands it.

Edges: every boundary node of a polychoron is joined to the polychoron's
minimum node (a star: for bottleneck paths equivalent to the thesis's
complete graph on the polychoron's nodes, since ``d`` is convex there), and
every local minimum of ``d`` in contact space gets a tunnel (retraction)
edge per finger that can leave the surface straight toward the other finger
(Section 3.9.5, :mod:`.retraction`). Tunnel edges are found from the node
the search expands; to cross one from its low end, give the graph the
reverse edges of a :class:`~solver.spatial.tunnels.TunnelTable` (all
tunnels of the mesh).
"""

from __future__ import annotations

import numpy as np

from .contact import ContactSpace3D
from .medial import classify_contact_pair, surface_approaches
from .retraction import RayCaster, retraction_targets

__all__ = ["CagingGraph3D"]


class CagingGraph3D:
    """Lazy augmented caging graph of a mesh (implements ``search.CagingGraph``).

    Parameters
    ----------
    space : ContactSpace3D
    tunnels : bool, optional
        Add tunnel edges (default); off only to show they are needed.
    reverse_tunnels : dict, optional
        ``{target: [sources]}`` from a :class:`~solver.spatial.tunnels.TunnelTable`:
        lets the search cross tunnel edges from their low end too.
    """

    def __init__(
        self, space: ContactSpace3D, tunnels: bool = True, reverse_tunnels: dict[int, list[int]] | None = None
    ):
        self.space = space
        self.tunnels = tunnels
        self.reverse_tunnels = reverse_tunnels if tunnels else None
        self.tunnel_edges = 0
        self._rays: RayCaster | None = None
        self._tunnels: dict[int, list[int]] = {}
        self._classes: dict[int, dict] = {}

    def value(self, node: int) -> float:
        """Opening at the node."""
        return self.space.value(node)

    def is_escape(self, node: int) -> bool:
        """Fingers coincide."""
        return self.space.is_escape(node)

    def neighbours(self, node: int) -> list[int]:
        """Star neighbours on every polychoron of the node, plus its tunnel targets.

        All polychora of the node are evaluated in one vectorised call: the
        minimum of each, and every node of those whose minimum the node is.
        """
        sp = self.space
        fi, fj = sp.polychora(node)
        keys, vals = sp.candidates(fi, fj)
        d = sp.value(node)
        arg = np.argmin(vals, axis=1)
        rows = np.arange(len(fi))
        mins = vals[rows, arg]
        out = [m for m in keys[rows, arg].tolist() if m != node]
        at_min = mins >= d - sp.eps
        if at_min.any():
            sub_k, sub_v = keys[at_min], vals[at_min]
            out.extend(sub_k[np.isfinite(sub_v)].tolist())
        if self.tunnels and at_min.all() and d > sp.eps:
            out.extend(self.tunnel_targets(node))
        if self.reverse_tunnels:
            out.extend(self.reverse_tunnels.get(node, ()))
        return out

    def is_local_min(self, node: int) -> bool:
        """The node is a minimum of every polychoron it lies on (ties included)."""
        sp = self.space
        _, vals = sp.minima(*sp.polychora(node))
        return min(vals) >= sp.value(node) - sp.eps

    def classify(self, node: int) -> dict:
        """Theorem 3.7.7 at the node (see :func:`medial.classify_contact_pair`), cached."""
        c = self._classes.get(node)
        if c is None:
            a, b = self.space.features_of(node)
            p1, p2 = self.space.points(node)
            c = classify_contact_pair(self.space.links, a, b, p1, p2)
            self._classes[node] = c
        return c

    def is_immobilizing(self, node: int) -> bool:
        """Both medial regions empty (and ``d > 0``)."""
        sp = self.space
        if sp.is_escape(node):
            return False
        a, b = sp.features_of(node)
        p1, p2 = sp.points(node)
        w = (p2 - p1) / np.linalg.norm(p2 - p1)
        # Cheap necessary condition first: no surface direction approaches the other finger.
        if surface_approaches(sp.links(a), w) or surface_approaches(sp.links(b), -w):
            return False
        return self.classify(node)["type"] == "immobilizing"

    def tunnel_targets(self, node: int) -> list[int]:
        """End nodes of the retraction edges leaving the node (cached; see :mod:`.retraction`)."""
        cached = self._tunnels.get(node)
        if cached is None:
            if self._rays is None:
                self._rays = RayCaster(self.space.mesh, self.space.feat.scale)
            cached = retraction_targets(self.space, self._rays, np.array([node]))[0]
            self.tunnel_edges += len(cached)
            self._tunnels[node] = cached
        return cached
