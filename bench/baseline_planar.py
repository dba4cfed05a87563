"""The thesis's algorithm taken literally, as a benchmark baseline.

The whole caging graph is built before the search: every node, and every
pair of nodes on each rectangle joined by an edge (Definition 2.6.1), plus
the tunnel edges; then Algorithm 2.1 runs on it. It shares nothing with the
lazy graph but the node numbering and the table of tunnel edges, so it also
cross-checks the lazy search's escape openings.
"""

from __future__ import annotations

import heapq
import itertools

import numpy as np
from scipy.sparse import coo_matrix

from solver.planar.contact import ContactSpace, node_geometry
from solver.planar.minima import MinimaTable
from solver.polygon import Polygon

__all__ = ["FullGraph"]


class FullGraph:
    """The complete caging graph of a polygon in CSR form.

    Parameters
    ----------
    poly : Polygon
    table : MinimaTable
        Tunnel edges to add.
    """

    def __init__(self, poly: Polygon, table: MinimaTable):
        n, nn = poly.n, poly.n * poly.n
        v, t, length, eps = poly.vertices, poly.tangents, poly.edge_lengths, poly.eps
        a, b = np.divmod(np.arange(nn, dtype=np.int64), n)
        a1, b1 = (a + 1) % n, (b + 1) % n
        cand = [a * n + b, a1 * n + b, a * n + b1, a1 * n + b1,
                nn + a * n + b, nn + a1 * n + b, 2 * nn + a * n + b, 2 * nn + a * n + b1]
        valid = [np.ones(nn, dtype=bool)] * 4
        for vert, edge in ((a, b), (a1, b), (b, a), (b1, a)):
            along = np.einsum("ij,ij->i", v[vert] - v[edge], t[edge])
            valid.append((along > eps) & (along < length[edge] - eps))
        rows, cols = [], []
        for p, q in itertools.combinations(range(8), 2):
            ok = valid[p] & valid[q]
            rows.append(cand[p][ok])
            cols.append(cand[q][ok])
        rows.append(table.tunnel_src)
        cols.append(table.tunnel_dst)
        r, c = np.concatenate(rows), np.concatenate(cols)
        ids, inv = np.unique(np.concatenate([r, c]), return_inverse=True)
        m = ids.size
        ri, ci = inv[: r.size], inv[r.size:]
        adj = coo_matrix((np.ones(2 * r.size, dtype=np.int8), (np.concatenate([ri, ci]), np.concatenate([ci, ri]))),
                         shape=(m, m)).tocsr()
        _, _, _, p1, p2 = node_geometry(ContactSpace(poly), ids)
        self.ids = ids
        self.values = np.linalg.norm(p1 - p2, axis=1)
        self.indptr, self.indices = adj.indptr, adj.indices
        self.edges = int(adj.nnz // 2)
        self._index = {int(x): k for k, x in enumerate(ids.tolist())}
        self._escape = (ids < nn) & (ids % (n + 1) == 0)

    def escape_opening(self, start: int) -> tuple[float, int]:
        """Algorithm 2.1 from node ``start``: (largest opening closed before the escape, nodes closed)."""
        s = self._index[start]
        values, indptr, indices, escape = self.values.tolist(), self.indptr, self.indices, self._escape
        heap = [(values[s], s)]
        opened = {s}
        running, closed = 0.0, 0
        while heap:
            d, k = heapq.heappop(heap)
            closed += 1
            if escape[k]:
                return running, closed
            running = max(running, d)
            for nb in indices[indptr[k]:indptr[k + 1]].tolist():
                if nb not in opened:
                    opened.add(nb)
                    heapq.heappush(heap, (values[nb], nb))
        return float("nan"), closed
