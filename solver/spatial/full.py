"""Baseline: the whole caging graph built first, then searched.

This is what the lazy graph avoids: every polychoron ``P_ij`` of the mesh
(``F**2`` of them) is evaluated, the star edges and the tunnel edges of all
local minima (both directions) are stored in CSR arrays, and the same
best-first search runs on the result. It exists for the benchmark (time and memory side by side
with the lazy search) and as an independent check that laziness changes
nothing: its tunnel sources are the local minima of the whole graph, found
without the pair scan of :mod:`.tunnels`, so the lazy search with the
mesh's tunnel table must reach the same escape openings.
"""

from __future__ import annotations

import numpy as np

from .contact import ContactSpace3D
from .graph import CagingGraph3D

__all__ = ["FullGraph3D"]


class FullGraph3D:
    """The complete augmented caging graph (implements ``search.CagingGraph``).

    Parameters
    ----------
    space : ContactSpace3D
    tunnels : bool, optional
        Add the tunnel edges of every local minimum (as the lazy graph does).
    chunk : int, optional
        Polychora evaluated per vectorised block.

    Attributes
    ----------
    keys : (n,) int64
        Sorted node keys.
    values : (n,) float
    indptr, indices : CSR adjacency over node indices.
    """

    def __init__(self, space: ContactSpace3D, tunnels: bool = True, chunk: int = 20000):
        self.space = space
        F = space.feat.n_faces
        all_keys, all_vals, edge_src, edge_dst = [], [], [], []
        pairs = np.arange(F * F, dtype=np.int64)
        node_poly_min_k, node_poly_min_v = [], []
        for start in range(0, len(pairs), chunk):
            p = pairs[start : start + chunk]
            keys, vals = space.candidates(p // F, p % F)
            arg = np.argmin(vals, axis=1)
            rows = np.arange(len(p))
            mkey, mval = keys[rows, arg], vals[rows, arg]
            ok = np.isfinite(vals)
            rr = np.nonzero(ok)[0]
            k = keys[ok]
            all_keys.append(k)
            all_vals.append(vals[ok])
            edge_src.append(k)
            edge_dst.append(mkey[rr])
            node_poly_min_k.append(k)
            node_poly_min_v.append(mval[rr])
        keys = np.concatenate(all_keys)
        vals = np.concatenate(all_vals)
        self.keys, first = np.unique(keys, return_index=True)
        self.values = vals[first]
        n = len(self.keys)
        src = np.searchsorted(self.keys, np.concatenate(edge_src))
        dst = np.searchsorted(self.keys, np.concatenate(edge_dst))
        poly_min = np.full(n, np.inf)
        np.minimum.at(
            poly_min, np.searchsorted(self.keys, np.concatenate(node_poly_min_k)), np.concatenate(node_poly_min_v)
        )
        self.local_min = poly_min >= self.values - space.eps
        self._lazy = CagingGraph3D(space, tunnels=tunnels)
        t_src: list[int] = []
        t_dst: list[int] = []
        if tunnels:
            for i in np.flatnonzero(self.local_min & (self.values > space.eps)).tolist():
                for t in self._lazy.tunnel_targets(int(self.keys[i])):
                    t_src.append(i)
                    t_dst.append(int(np.searchsorted(self.keys, t)))
        self.tunnel_edges = len(t_src)
        tun_src, tun_dst = np.asarray(t_src, dtype=np.int64), np.asarray(t_dst, dtype=np.int64)
        a = np.concatenate([src, dst, tun_src, tun_dst])
        b = np.concatenate([dst, src, tun_dst, tun_src])
        keep = a != b
        a, b = a[keep], b[keep]
        order = np.lexsort((b, a))
        a, b = a[order], b[order]
        uniq = np.ones(len(a), dtype=bool)
        uniq[1:] = (a[1:] != a[:-1]) | (b[1:] != b[:-1])
        a, b = a[uniq], b[uniq]
        self.indptr = np.concatenate([[0], np.cumsum(np.bincount(a, minlength=n))])
        self.indices = b
        self.edges = len(b)

    @property
    def n_nodes(self) -> int:
        return len(self.keys)

    def _index(self, key: int) -> int:
        return int(np.searchsorted(self.keys, key))

    def value(self, node: int) -> float:
        return float(self.values[self._index(node)])

    def neighbours(self, node: int) -> list[int]:
        i = self._index(node)
        return self.keys[self.indices[self.indptr[i] : self.indptr[i + 1]]].tolist()

    def is_escape(self, node: int) -> bool:
        return self.value(node) <= self.space.eps

    def is_immobilizing(self, node: int) -> bool:
        return self._lazy.is_immobilizing(node)

    def nbytes(self) -> int:
        """Memory held by the graph's arrays."""
        return int(
            self.keys.nbytes + self.values.nbytes + self.indptr.nbytes + self.indices.nbytes + self.local_min.nbytes
        )
