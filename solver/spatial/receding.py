"""Feature pairs whose surfaces both recede from the other finger, found by matrix products.

A node ``(a, b)`` can be a local minimum of the opening only if no surface
direction at either contact approaches the other finger: with
``r = p_b - p_a`` and ``S_x`` the link directions of feature ``x``
(:func:`solver.spatial.grasps.surface_directions`),

    max_k S_a[k] . r <= tol |r|   and   max_k S_b[k] . (-r) <= tol |r|.

Every quantity in that test, and in the test that the closest pair lies in
both relative interiors, is an affine function of dot products between a
row feature's vectors and a column feature's vectors (positions, directions,
normals). So a block of rows against all columns is a handful of matrix
products (BLAS) instead of per-pair geometry; the few pairs that pass, with a
small slack for rounding, are then confirmed by the exact per-pair test of
:func:`confirm`. The scan stays ``O(n**2)`` pairs but costs nanoseconds per
pair, not microseconds.

Coordinates are centred on the mesh's bounding box first so that the
expanded products lose no precision to a far-away origin.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..tolerance import TOL
from .features import Features
from .nodes import edge_edge_params
from .pruning import FeatureGroups, pruned_pairs

__all__ = ["Receding", "receding_keys", "confirm", "pair_points", "link_sizes"]

_BLOCK = 3_000_000
"""Entries (rows x columns x link directions) per block of matrix products."""


class Receding:
    """Cheap necessary conditions on whole blocks of pairs, from matrix products.

    Each method returns candidate pairs: a superset (up to a rounding slack)
    of the pairs passing the exact test, which :func:`confirm` then applies.
    One place where the slack does not cover rounding: the edge-edge
    interior test for lines within about ``1e-4`` rad of parallel, whose
    closest-point parameters are ill-conditioned in any formula; there a pair
    whose closest point lies within rounding of an edge's end may be judged
    differently from the exact test (none did on the meshes of the tests).
    It tests, per kind, what is cheap and selective as a matrix:

    * vertex-vertex: the row vertex's surface recedes from the column vertex;
    * vertex-edge: the foot lies inside the edge and the edge's surface recedes;
    * vertex-face: the foot lies inside the triangle;
    * edge-edge: lines not parallel and both surfaces recede from the common
      perpendicular (the test depends on the positions only through the
      perpendicular's sign).

    With ``prune`` (the default) each kind's scan first skips, group by
    group, the pairs that :mod:`solver.spatial.pruning` proves
    :func:`confirm` rejects; the candidates that reach :func:`confirm` are
    fewer, the pairs it accepts the same, in the same order.

    Parameters
    ----------
    feat : Features
    S : (n_features, k, 3) float
        Link directions, zero-padded (``surface_directions``).
    prune : bool, optional
        Spatial pruning (off: every pair of the two kinds is tested, the
        reference the pruned scan is tested against).
    """

    def __init__(self, feat: Features, S: np.ndarray, prune: bool = True):
        self.feat = feat
        self.prune = prune
        V, E = feat.n_vertices, feat.n_edges
        centre = 0.5 * (feat.vertices.max(axis=0) + feat.vertices.min(axis=0))
        X = feat.vertices - centre
        self.X = X
        self.sq = np.einsum("ij,ij->i", X, X)
        self.b0 = X[feat.edges[:, 0]]
        u = X[feat.edges[:, 1]] - self.b0
        self.length = np.linalg.norm(u, axis=1)
        self.u = u / self.length[:, None]
        self.b0u = np.einsum("ij,ij->i", self.b0, self.u)
        self.sizes = link_sizes(S)
        self.deg = self.sizes[:V]
        self.SV = S[:V]
        SE = S[V : V + E, :2]  # the two in-face perpendiculars of each edge
        self.SE = SE
        self.SEb0 = np.einsum("ejk,ek->ej", SE, self.b0)
        # S_a . (u_a x v) = v . (S_a x u_a) and S_b . (u x v_b) = u . (v_b x S_b): one product each.
        self.SxU = np.cross(SE, self.u[:, None, :])
        self.UxS = np.cross(self.u[:, None, :], SE)
        self.a0xu = np.cross(self.b0, self.u)
        self.n = feat.normals
        self.q0n = np.einsum("ij,ij->i", X[feat.faces[:, 0]], self.n)
        self.inward = feat.inward
        self.inward_c = np.einsum("fsk,fsk->fs", X[feat.faces], feat.inward)
        self.tol = TOL.mesh_angle
        self.eps = feat.eps
        self.slack = 1e-2 * feat.eps  # rounding of the expanded products, far below the length tolerance
        self.slack_dir = 1e-9  # the same for dot products of unit vectors
        # Pruning's margin: the slack, plus the rounding of a few dozen operations on coordinates
        # as large as the mesh's (confirm works uncentred).
        self.margin = self.slack + 64 * np.finfo(float).eps * float(np.abs(feat.vertices).max())
        self._groups: tuple[FeatureGroups, FeatureGroups, FeatureGroups] | None = None

    @property
    def groups(self) -> tuple[FeatureGroups, FeatureGroups, FeatureGroups]:
        """Vertices, edges and faces grouped for pruning (built on first use)."""
        if self._groups is None:
            feat, X = self.feat, self.X
            common = (self.tol, self.eps, self.margin)
            # A vertex's sum of link directions first, then the directions (zero-padded).
            HV = np.concatenate([self.SV.sum(axis=1, keepdims=True), self.SV], axis=1)
            wV = np.concatenate([self.deg[:, None].astype(float), np.ones(self.SV.shape[:2])], axis=1)
            cV = np.einsum("vjk,vk->vj", HV, X)
            vertices = FeatureGroups(X[:, None, :], HV, cV, wV, 1 + self.deg, False, *common)
            HE = np.concatenate([self.SE.sum(axis=1, keepdims=True), self.SE], axis=1)
            E = len(self.b0)
            edges = FeatureGroups(
                np.stack([self.b0, X[feat.edges[:, 1]]], axis=1),
                HE,
                np.einsum("ejk,ek->ej", HE, self.b0),
                np.tile([2.0, 1.0, 1.0], (E, 1)),
                np.full(E, 3),
                False,
                *common,
            )
            F = len(self.n)
            faces = FeatureGroups(
                X[feat.faces], -self.inward, -self.inward_c, np.ones((F, 3)), np.full(F, 3), True, *common
            )
            self._groups = (vertices, edges, faces)
        return self._groups

    def _pruned(self, rows: np.ndarray, cols: np.ndarray | None) -> bool:
        """Whether to prune this call: asked for, and rows without repeats (the order is restored by position)."""
        return (
            self.prune
            and len(rows) > 0
            and len(np.unique(rows)) == len(rows)
            and (cols is None or len(np.unique(cols)) == len(cols))
        )

    def _by_groups(
        self,
        rows: np.ndarray,
        cols: np.ndarray | None,
        kinds: tuple[int, int],
        scan: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
        first_key: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``scan(rows, cols)`` over the pairs pruning keeps, in the unpruned scan's order.

        The unpruned scans emit pairs by row position, then column position
        (vertex-vertex first by the row's link size ``first_key``).
        """
        n_cols = (len(self.X), len(self.b0), len(self.n))[kinds[1]]
        cols = np.arange(n_cols) if cols is None else cols
        a, b = pruned_pairs(self.groups[kinds[0]], rows, self.groups[kinds[1]], cols, scan)
        row_pos = np.empty((len(self.X), len(self.b0), len(self.n))[kinds[0]], dtype=np.int64)
        row_pos[rows] = np.arange(len(rows))
        col_pos = np.empty(n_cols, dtype=np.int64)
        col_pos[cols] = np.arange(len(cols))
        keys = (col_pos[b], row_pos[a]) if first_key is None else (col_pos[b], row_pos[a], first_key[a])
        order = np.lexsort(keys)
        return a[order], b[order]

    def vertex_vertex(
        self, rows: np.ndarray, after: bool, cols: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Candidate pairs (vertex row, vertex column); ``after``: column id > row id; ``cols``: only these."""
        if self._pruned(rows, cols):
            return self._by_groups(rows, cols, (0, 0), lambda r, c: self._vertex_vertex(r, after, c), self.deg)
        return self._vertex_vertex(rows, after, cols)

    def _vertex_vertex(self, rows: np.ndarray, after: bool, cols: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        cols = np.arange(len(self.X)) if cols is None else cols
        X, V, sq = self.X[cols], len(cols), self.sq[cols]
        out_a, out_b = [], []
        deg = self.deg[rows]
        for k in np.unique(deg).tolist():
            group = rows[deg == k]
            k = max(k, 1)
            step = max(1, _BLOCK // (V * k))
            for i in range(0, len(group), step):
                block = group[i : i + step]
                Sa, Xa = self.SV[block, :k], self.X[block]
                lift = (Sa.reshape(-1, 3) @ X.T).reshape(len(block), k, V) - np.einsum("pjk,pk->pj", Sa, Xa)[:, :, None]
                d = np.sqrt(np.maximum(self.sq[block][:, None] + sq[None] - 2 * Xa @ X.T, 0.0))
                ok = (d > 0.5 * self.eps) & (lift.max(axis=1) <= self.tol * d + self.slack)
                if after:
                    ok &= cols[None] > block[:, None]
                r, c = np.nonzero(ok)
                out_a.append(block[r])
                out_b.append(cols[c])
        return _cat(out_a), _cat(out_b)

    def vertex_edge(self, rows: np.ndarray, cols: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Candidate pairs (vertex row, local edge column); ``cols``: only these edges."""
        if self._pruned(rows, cols):
            return self._by_groups(rows, cols, (0, 1), self._vertex_edge)
        return self._vertex_edge(rows, cols)

    def _vertex_edge(self, rows: np.ndarray, cols: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        cols = np.arange(len(self.b0)) if cols is None else cols
        X, b0, u, length = self.X, self.b0[cols], self.u[cols], self.length[cols]
        b0u, SE, SEb0 = self.b0u[cols], self.SE[cols].reshape(-1, 3), self.SEb0[cols]
        sq_b0 = np.einsum("ij,ij->i", b0, b0)
        out_a, out_b = [], []
        step = max(1, _BLOCK // (4 * len(cols)))
        lo = self.eps - self.slack
        for i in range(0, len(rows), step):
            block = rows[i : i + step]
            Xa = X[block]
            tau = Xa @ u.T - b0u[None]
            d = np.sqrt(np.maximum(self.sq[block][:, None] + sq_b0[None] - 2 * Xa @ b0.T - tau**2, 0.0))
            # The edge's side: S_b . (x - foot) = S_b . (x - b0), as S_b is perpendicular to the edge.
            lift = (Xa @ SE.T).reshape(len(block), len(cols), 2) - SEb0[None]
            ok = (tau > lo) & (length[None] - tau > lo) & (d > 0.5 * self.eps)
            ok &= np.maximum(lift[..., 0], lift[..., 1]) <= self.tol * d + self.slack
            r, c = np.nonzero(ok)
            out_a.append(block[r])
            out_b.append(cols[c])
        return _cat(out_a), _cat(out_b)

    def vertex_face(self, rows: np.ndarray, cols: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Candidate pairs (vertex row, local face column); ``cols``: only these faces."""
        if self._pruned(rows, cols):
            return self._by_groups(rows, cols, (0, 2), self._vertex_face)
        return self._vertex_face(rows, cols)

    def _vertex_face(self, rows: np.ndarray, cols: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        cols = np.arange(len(self.n)) if cols is None else cols
        X, inward, inward_c = self.X, self.inward[cols], self.inward_c[cols]
        out_a, out_b = [], []
        step = max(1, _BLOCK // (2 * len(cols)))
        lo = self.eps - self.slack
        for i in range(0, len(rows), step):
            block = rows[i : i + step]
            Xa = X[block]
            ok = Xa @ inward[:, 0].T - inward_c[None, :, 0] > lo
            for side in (1, 2):
                ok &= Xa @ inward[:, side].T - inward_c[None, :, side] > lo
            r, c = np.nonzero(ok)
            out_a.append(block[r])
            out_b.append(cols[c])
        return _cat(out_a), _cat(out_b)

    def edge_edge(self, rows: np.ndarray, after: bool, cols: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Candidate pairs (local edge row, local edge column); ``after``: column > row; ``cols``: only these.

        At the closest pair of two lines ``r = p_b - p_a = -sign(T) |r| c``,
        with ``c`` the unit common perpendicular ``u x v / |u x v|`` and
        ``T = (a0 - b0) . (u x v)``; so ``S_a . w <= tol`` reads
        ``-sign(T) S_a . (u x v) <= tol |u x v|``, a matrix of products.
        """
        if self._pruned(rows, cols):
            return self._by_groups(rows, cols, (1, 1), lambda r, c: self._edge_edge(r, after, c))
        return self._edge_edge(rows, after, cols)

    def _edge_edge(self, rows: np.ndarray, after: bool, given: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        u, E = self.u, len(self.u) if given is None else len(given)
        ub0 = np.cross(u, self.b0)
        out_a, out_b = [], []
        step = max(1, _BLOCK // (8 * E))
        for i in range(0, len(rows), step):
            block = rows[i : i + step]
            if given is None:
                cols = np.arange(int(block.min()) + 1, E) if after else np.arange(E)
            else:
                cols = given[given > int(block.min())] if after else given
            v = u[cols]
            ua = u[block]
            cos = ua @ v.T
            sin = np.sqrt(np.maximum(1.0 - cos**2, 0.0))
            triple = self.a0xu[block] @ v.T - ua @ ub0[cols].T
            sigma = -np.sign(triple)
            bound = self.tol * sin + self.slack_dir
            ok = (sin > self.tol) & (np.abs(triple) > 0.5 * self.eps * sin)
            for j in (0, 1):
                ok &= sigma * (self.SxU[block, j] @ v.T) <= bound
                ok &= -sigma * (ua @ self.UxS[cols, j].T) <= bound
            if after:
                ok &= cols[None] > block[:, None]
            r, c = np.nonzero(ok)
            a, b = block[r], cols[c]
            keep = self._inside_both(a, b, cos[r, c])
            out_a.append(a[keep])
            out_b.append(b[keep])
        return _cat(out_a), _cat(out_b)

    def _inside_both(self, a: np.ndarray, b: np.ndarray, cos: np.ndarray) -> np.ndarray:
        """Closest pair of the lines of edges ``a``, ``b`` (unit directions, angle ``cos``) inside both."""
        u, b0 = self.u, self.b0
        w0 = b0[a] - b0[b]
        D = np.einsum("ij,ij->i", u[a], w0)
        Ep = np.einsum("ij,ij->i", u[b], w0)
        den = 1.0 - cos**2
        s = (cos * Ep - D) / den
        t = (Ep - cos * D) / den
        lo = self.eps - self.slack
        return (s > lo) & (self.length[a] - s > lo) & (t > lo) & (self.length[b] - t > lo)


def _cat(parts: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, dtype=np.int64)


def link_sizes(S: np.ndarray) -> np.ndarray:
    """Number of link directions of each feature (the rest of its row of ``S`` is zero padding)."""
    return np.count_nonzero(np.abs(S).sum(axis=2) > 0, axis=1)


def _recedes(S: np.ndarray, sizes: np.ndarray, f: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``max_k S[f, k] . w <= tol`` per pair, each group of equal link size at its own width."""
    ok = np.ones(len(f), dtype=bool)
    k_of = sizes[f]
    for k in np.unique(k_of).tolist():
        sel = np.flatnonzero(k_of == k)
        if k:
            ok[sel] = np.einsum("mkj,mj->mk", S[f[sel], :k], w[sel]).max(axis=1) <= TOL.mesh_angle
    return ok


def confirm(
    feat: Features, S: np.ndarray, fa: np.ndarray, fb: np.ndarray, sizes: np.ndarray | None = None
) -> np.ndarray:
    """The exact test on candidate pairs: node in both relative interiors, surfaces receding.

    Parameters
    ----------
    fa, fb : (m,) int
        Global feature ids of one kind combination each (any mix is fine).
    sizes : (n_features,) int, optional
        :func:`link_sizes` of ``S``.

    Returns
    -------
    (m,) bool
    """
    if len(fa) == 0:
        return np.zeros(0, dtype=bool)
    sizes = link_sizes(S) if sizes is None else sizes
    p1, p2, ok = pair_points(feat, fa, fb)
    r = p2 - p1
    d = np.linalg.norm(r, axis=1)
    ok &= d > feat.eps
    w = r / np.where(d > 0, d, 1.0)[:, None]
    return ok & _recedes(S, sizes, fa, w) & _recedes(S, sizes, fb, -w)


def pair_points(feat: Features, fa: np.ndarray, fb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of many feature pairs and whether each is a node.

    Parameters
    ----------
    fa, fb : (m,) int
        Global feature ids; each pair vertex-vertex, vertex-edge, edge-vertex,
        vertex-face, face-vertex or edge-edge.

    Returns
    -------
    p1, p2 : (m, 3) float
    ok : (m,) bool
        Closest pair in both relative interiors (as ``nodes.polychoron_nodes``).
    """
    V, E = feat.n_vertices, feat.n_edges
    ka = np.searchsorted([V, V + E], fa, side="right")
    kb = np.searchsorted([V, V + E], fb, side="right")
    swap = ka > kb
    a = np.where(swap, fb, fa)
    b = np.where(swap, fa, fb)
    ka, kb = np.minimum(ka, kb), np.maximum(ka, kb)
    m = len(a)
    X, eps = feat.vertices, feat.eps
    p = np.zeros((m, 3))
    q = np.zeros((m, 3))
    ok = np.zeros(m, dtype=bool)
    vv = (ka == 0) & (kb == 0)
    p[vv], q[vv], ok[vv] = X[a[vv]], X[b[vv]], True
    ve = (ka == 0) & (kb == 1)
    if ve.any():
        x, e = X[a[ve]], feat.edges[b[ve] - V]
        e0, e1 = X[e[:, 0]], X[e[:, 1]]
        uu = e1 - e0
        t = np.einsum("ij,ij->i", x - e0, uu) / np.einsum("ij,ij->i", uu, uu)
        length = np.linalg.norm(uu, axis=1)
        p[ve], q[ve] = x, e0 + t[:, None] * uu
        ok[ve] = (t * length > eps) & ((1 - t) * length > eps)
    vf = (ka == 0) & (kb == 2)
    if vf.any():
        x, f = X[a[vf]], b[vf] - V - E
        tri, n = X[feat.faces[f]], feat.normals[f]
        h = np.einsum("ij,ij->i", x - tri[:, 0], n)
        foot = x - h[:, None] * n
        dist = np.einsum("msk,msk->ms", foot[:, None, :] - tri, feat.inward[f])
        p[vf], q[vf], ok[vf] = x, foot, np.all(dist > eps, axis=1)
    ee = (ka == 1) & (kb == 1)
    if ee.any():
        ea, eb = feat.edges[a[ee] - V], feat.edges[b[ee] - V]
        a0, a1, b0, b1 = X[ea[:, 0]], X[ea[:, 1]], X[eb[:, 0]], X[eb[:, 1]]
        s, t, good = edge_edge_params(a0, a1, b0, b1, eps)
        p[ee], q[ee], ok[ee] = a0 + s[:, None] * (a1 - a0), b0 + t[:, None] * (b1 - b0), good
    p1 = np.where(swap[:, None], q, p)
    p2 = np.where(swap[:, None], p, q)
    return p1, p2, ok


def receding_keys(
    feat: Features, S: np.ndarray, A: np.ndarray, kind: str, after: bool, scan: Receding | None = None
) -> list[int]:
    """Keys of nodes (finger 1 on ``A``, finger 2 on every feature of ``kind``) whose surfaces recede.

    Parameters
    ----------
    A : (k,) int
        Global feature ids, all of one kind (vertices, edges or faces).
    kind : {"V", "E", "F"}
        The partners' kind: vertex rows take any, edge rows ``V`` or ``E``,
        face rows ``V``.
    after : bool
        Each unordered pair once (partner id larger), for rows and partners of one kind.
    scan : Receding, optional
        Reuse the centred arrays.

    Returns
    -------
    list of int
        ``a * n_features + b``, exactly the pairs passing :func:`confirm`.
    """
    if len(A) == 0:
        return []
    scan = scan or Receding(feat, S)
    V, E = feat.n_vertices, feat.n_edges
    row_kind = int(np.searchsorted([V, V + E], A[0], side="right"))
    local = A - (0, V, V + E)[row_kind]
    if row_kind == 0 and kind == "V":
        fa, fb = scan.vertex_vertex(local, after)
    elif row_kind == 0 and kind == "E":
        fa, fb = scan.vertex_edge(local)
        fb = fb + V
    elif row_kind == 0 and kind == "F":
        fa, fb = scan.vertex_face(local)
        fb = fb + V + E
    elif row_kind == 1 and kind == "E":
        fa, fb = scan.edge_edge(local, after)
        fa, fb = fa + V, fb + V
    elif row_kind == 1 and kind == "V":
        fb, fa = scan.vertex_edge(np.arange(V), local)
        fa = fa + V
    elif row_kind == 2 and kind == "V":
        fb, fa = scan.vertex_face(np.arange(V), local)
        fa = fa + V + E
    else:
        raise ValueError(f"no nodes pair features of kind {row_kind} with kind {kind}")
    good = confirm(feat, S, fa, fb, scan.sizes)
    return (fa[good] * feat.n_features + fb[good]).tolist()
