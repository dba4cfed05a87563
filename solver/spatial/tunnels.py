"""The tunnel table: every tunnel edge of a mesh, so that a search can cross one backward.

A lazy search generates a tunnel edge when it expands the edge's start, a
false immobilizing grasp (a local minimum of the opening in contact space
where a finger can leave the surface toward the other). Tunnel edges are
undirected, though: a search may reach the low end first and need to climb
back to the false minimum. The table finds every candidate start once per
mesh (the pairs whose surfaces both recede from the other finger, see
:func:`solver.spatial.grasps.surface_minima`, in both finger orders), casts
their retraction rays, and gives the graph the reverse edges. It is plain
arrays (cacheable as ``.npz``); :func:`solver.spatial.cage.cage3d` uses it
by default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import ContactSpace3D
from .grasps import surface_minima
from .retraction import RayCaster, retraction_targets

__all__ = ["TunnelTable", "build_tunnel_table", "table_for", "wants_table", "AUTO_TABLE_MAX_FACES"]

AUTO_TABLE_MAX_FACES = 10000
"""Largest mesh (faces) for which a query builds the tunnel table unless told not to.

The table's cost grows faster than the mesh even with the pair scan's
spatial pruning (about 100 s at 45,056 faces on this project's 2-core
machine, docs/performance.md); above this size a query generates tunnels
forward unless ``complete_tunnels=True``.
"""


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
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> TunnelTable:
        return cls(np.asarray(arrays["sources"], dtype=np.int64), np.asarray(arrays["targets"], dtype=np.int64))


def build_tunnel_table(space: ContactSpace3D, reference: bool = False) -> TunnelTable:
    """Every tunnel edge of the mesh (both finger orders of every candidate).

    Cost: the pair scan of :func:`surface_minima` (blocks of matrix
    products over the pairs spatial pruning leaves), then one batched ray
    cast for the candidates' free fingers (each ray only as far as the other
    finger) and one vectorised evaluation of the polychora they land in.

    Parameters
    ----------
    space : ContactSpace3D
    reference : bool, optional
        Scan every pair and cast whole rays (the code before pruning, kept
        to test and benchmark against): the same table.
    """
    nf = space.nf
    keys = np.asarray(surface_minima(space, prune=not reference), dtype=np.int64)
    ordered = np.unique(np.r_[keys, (keys % nf) * nf + keys // nf])
    targets = retraction_targets(space, RayCaster(space.mesh, space.feat.scale), ordered, whole_rays=reference)
    src = np.repeat(ordered, [len(t) for t in targets])
    dst = np.fromiter((x for t in targets for x in t), dtype=np.int64, count=len(src))
    return TunnelTable(src.astype(np.int64), dst)


def table_for(space: ContactSpace3D) -> TunnelTable:
    """The tunnel table of a contact space's mesh, built once and kept on the space."""
    if space.tunnel_table is None:
        space.tunnel_table = build_tunnel_table(space)
    return space.tunnel_table


def wants_table(n_faces: int, complete_tunnels: bool | None) -> bool:
    """Whether a query uses the tunnel table: as asked, or (``None``) up to :data:`AUTO_TABLE_MAX_FACES`."""
    return n_faces <= AUTO_TABLE_MAX_FACES if complete_tunnels is None else bool(complete_tunnels)
