"""The tunnel table: every tunnel edge of a mesh, so that a search can cross one backward.

A lazy search generates a tunnel edge when it expands the edge's start, a
false immobilizing grasp (a local minimum of the opening in contact space
where a finger can leave the surface toward the other). Tunnel edges are
undirected, though: a search may reach the low end first and need to climb
back to the false minimum. The table finds every candidate start once per
mesh (the pairs whose surfaces both recede from the other finger, see
:func:`solver.spatial.grasps.surface_minima`, in both finger orders), casts
their retraction rays, and gives the graph the reverse edges. It is plain
arrays (cacheable as ``.npz``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import ContactSpace3D
from .graph import CagingGraph3D
from .grasps import surface_minima

__all__ = ["TunnelTable", "build_tunnel_table"]


@dataclass
class TunnelTable:
    """Tunnel edges of one mesh.

    Attributes
    ----------
    sources, targets : (k,) int64
        Node keys: the false minimum and the node its retraction reaches.
    """

    sources: np.ndarray
    targets: np.ndarray

    def reverse(self) -> dict[int, list[int]]:
        """Sources by target (the edges a search may cross from the low end)."""
        out: dict[int, list[int]] = {}
        for s, t in zip(self.sources.tolist(), self.targets.tolist()):
            out.setdefault(t, []).append(s)
        return out

    def to_arrays(self) -> dict[str, np.ndarray]:
        """For an ``.npz`` cache."""
        return {"sources": self.sources, "targets": self.targets}

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> "TunnelTable":
        return cls(np.asarray(arrays["sources"], dtype=np.int64), np.asarray(arrays["targets"], dtype=np.int64))


def build_tunnel_table(space: ContactSpace3D) -> TunnelTable:
    """Every tunnel edge of the mesh (both finger orders of every candidate).

    Cost: the pair scan of :func:`surface_minima` (``O(V E + E**2)`` pairs,
    vectorised) plus two ray casts per candidate with a free finger.
    """
    graph = CagingGraph3D(space)
    nf = space.nf
    keys = surface_minima(space)
    ordered = set(keys) | {(k % nf) * nf + k // nf for k in keys}
    src: list[int] = []
    dst: list[int] = []
    for key in sorted(ordered):
        if space.is_escape(key):
            continue
        for t in graph.tunnel_targets(key):
            src.append(key)
            dst.append(t)
    return TunnelTable(np.asarray(src, dtype=np.int64), np.asarray(dst, dtype=np.int64))
