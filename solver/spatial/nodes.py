"""Nodes of the 4D contact space and the polychora face x face (Section 3.4.1).

A node is a pair of features ``(a, b)`` (finger 1 on ``a``, finger 2 on
``b``), not both faces, whose closest pair of points lies in the relative
interiors of both: vertex-vertex (always), vertex-edge and edge-vertex (foot
strictly inside the edge), vertex-face and face-vertex (foot strictly inside
the triangle), edge-edge (non-parallel lines, both parameters strictly
inside). Parallel edges and faces give segments or polygons of tied minima
whose extreme points are already vertex-edge or vertex-face nodes, so
leaving such pairs out loses nothing (docs/design.md#spatial-nodes).

A node's key is ``a * n_features + b`` (a Python int). The boundary nodes
of polychoron ``P_ij`` are the valid pairs of the 7 features of face ``i``
and the 7 of face ``j``: 9 VV + 9 VE + 9 EV + 3 VF + 3 FV + 9 EE = 42
candidates, computed for many polychora at once with numpy.
"""

from __future__ import annotations

import numpy as np

from ..tolerance import TOL
from .features import EDGE, FACE, VERTEX, Features

__all__ = ["polychoron_nodes", "node_points", "cross", "edge_edge_params"]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (``np.cross`` is slow on small arrays)."""
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


_cross = cross


def _vertex_edge(p: np.ndarray, e0: np.ndarray, e1: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Distance from points to edges and whether the foot is strictly inside.

    Parameters
    ----------
    p, e0, e1 : (..., 3) float

    Returns
    -------
    d : (...,) float
    ok : (...,) bool
    """
    u = e1 - e0
    length2 = np.einsum("...k,...k->...", u, u)
    t = np.einsum("...k,...k->...", p - e0, u) / length2
    length = np.sqrt(length2)
    ok = (t * length > eps) & ((1.0 - t) * length > eps)
    foot = e0 + t[..., None] * u
    return np.linalg.norm(p - foot, axis=-1), ok


def _vertex_face(
    p: np.ndarray, tri: np.ndarray, n: np.ndarray, inward: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray]:
    """Distance from points to face planes and whether the foot is strictly inside.

    Parameters
    ----------
    p : (..., 3) float
    tri : (..., 3, 3) float
    n : (..., 3) float
        Unit normals.
    inward : (..., 3, 3) float
        Unit in-plane inward normals of the sides (``Features.inward``).
    """
    h = np.einsum("...k,...k->...", p - tri[..., 0, :], n)
    foot = p - h[..., None] * n
    dist = np.einsum("...sk,...sk->...s", foot[..., None, :] - tri, inward)
    return np.abs(h), np.all(dist > eps, axis=-1)


def edge_edge_params(a0, a1, b0, b1, eps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest-pair parameters of edge lines, and whether the pair is interior to both edges.

    Parameters
    ----------
    a0, a1, b0, b1 : (..., 3) float
        End points of the edges (broadcast together).
    eps : float
        Length tolerance: parameters within ``eps`` of an end are not interior.

    Returns
    -------
    s, t : (...,) float
        Closest points ``a0 + s (a1 - a0)`` and ``b0 + t (b1 - b0)``.
    ok : (...,) bool
        Non-parallel lines (beyond ``TOL.mesh_angle``), both parameters
        strictly inside, and a computed pair that is perpendicular to both
        edges (within ``TOL.mesh_angle``): for nearly parallel lines the
        parameters are ill-conditioned, and a pair that rounding has left
        off the common perpendicular is not a trustworthy node.
    """
    u, v, w0 = a1 - a0, b1 - b0, a0 - b0
    u, v, w0 = np.broadcast_arrays(u, v, w0)
    A = np.einsum("...k,...k->...", u, u)
    B = np.einsum("...k,...k->...", u, v)
    C = np.einsum("...k,...k->...", v, v)
    D = np.einsum("...k,...k->...", u, w0)
    E = np.einsum("...k,...k->...", v, w0)
    den = A * C - B * B
    parallel = den <= TOL.mesh_angle**2 * A * C
    den = np.where(parallel, 1.0, den)
    s = (B * E - C * D) / den
    t = (A * E - B * D) / den
    la, lb = np.sqrt(A), np.sqrt(C)
    ok = ~parallel & (s * la > eps) & ((1 - s) * la > eps) & (t * lb > eps) & ((1 - t) * lb > eps)
    r = w0 + s[..., None] * u - t[..., None] * v
    r_len = np.sqrt(np.einsum("...k,...k->...", r, r))
    slack = TOL.mesh_angle * r_len
    ok &= np.abs(np.einsum("...k,...k->...", r, u)) <= slack * la
    ok &= np.abs(np.einsum("...k,...k->...", r, v)) <= slack * lb
    return s, t, ok


def _edge_edge(a0, a1, b0, b1, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Distance between edge lines and whether the closest pair is interior to both."""
    s, t, ok = edge_edge_params(a0, a1, b0, b1, eps)
    d = np.linalg.norm(a0 + s[..., None] * (a1 - a0) - b0 - t[..., None] * (b1 - b0), axis=-1)
    return d, ok


def polychoron_nodes(feat: Features, fi: np.ndarray, fj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boundary nodes of polychora ``P_ij`` for many face pairs at once.

    Parameters
    ----------
    feat : Features
    fi, fj : (m,) int
        Face of finger 1 and face of finger 2 of each polychoron.

    Returns
    -------
    keys : (m, 42) int64
        Node keys of the candidates (meaningless where ``values`` is inf).
    values : (m, 42) float
        Opening at each node; ``inf`` where the pair is not a node.
    """
    V, E, nf = feat.n_vertices, feat.n_edges, feat.n_features
    X = feat.vertices
    vi, vj = feat.faces[fi], feat.faces[fj]  # (m, 3)
    ei, ej = feat.face_edges[fi], feat.face_edges[fj]
    pi, pj = X[vi], X[vj]  # (m, 3, 3)
    ea_i, eb_i = X[feat.edges[ei, 0]], X[feat.edges[ei, 1]]  # (m, 3, 3)
    ea_j, eb_j = X[feat.edges[ej, 0]], X[feat.edges[ej, 1]]
    eps = feat.eps
    m = len(fi)
    # VV
    diff = pi[:, :, None, :] - pj[:, None, :, :]
    d_vv = np.sqrt(np.einsum("...k,...k->...", diff, diff)).reshape(m, 9)
    k_vv = (vi[:, :, None] * nf + vj[:, None, :]).reshape(m, 9)
    # VE: vertex of i, edge of j
    d_ve, ok_ve = _vertex_edge(pi[:, :, None, :], ea_j[:, None], eb_j[:, None], eps)
    k_ve = vi[:, :, None] * nf + (V + ej)[:, None, :]
    # EV: edge of i, vertex of j
    d_ev, ok_ev = _vertex_edge(pj[:, None, :, :], ea_i[:, :, None], eb_i[:, :, None], eps)
    k_ev = (V + ei)[:, :, None] * nf + vj[:, None, :]
    # VF / FV
    d_vf, ok_vf = _vertex_face(pi, pj[:, None], feat.normals[fj][:, None], feat.inward[fj][:, None], eps)
    k_vf = vi * nf + (V + E + fj)[:, None]
    d_fv, ok_fv = _vertex_face(pj, pi[:, None], feat.normals[fi][:, None], feat.inward[fi][:, None], eps)
    k_fv = (V + E + fi)[:, None] * nf + vj
    # EE
    d_ee, ok_ee = _edge_edge(ea_i[:, :, None], eb_i[:, :, None], ea_j[:, None], eb_j[:, None], eps)
    k_ee = (V + ei)[:, :, None] * nf + (V + ej)[:, None, :]
    keys = np.concatenate([k_vv, k_ve.reshape(m, 9), k_ev.reshape(m, 9), k_vf, k_fv, k_ee.reshape(m, 9)], axis=1)
    vals = np.concatenate(
        [
            d_vv,
            np.where(ok_ve, d_ve, np.inf).reshape(m, 9),
            np.where(ok_ev, d_ev, np.inf).reshape(m, 9),
            np.where(ok_vf, d_vf, np.inf),
            np.where(ok_fv, d_fv, np.inf),
            np.where(ok_ee, d_ee, np.inf).reshape(m, 9),
        ],
        axis=1,
    )
    return keys.astype(np.int64), vals


def node_points(feat: Features, key: int) -> tuple[np.ndarray, np.ndarray]:
    """Finger positions of a node: two (3,) float arrays."""
    nf = feat.n_features
    p1, p2, _ = _closest(feat, key // nf, key % nf)
    return p1, p2


def _closest(feat: Features, fa: int, fb: int) -> tuple[np.ndarray, np.ndarray, bool]:
    ka, ia = feat.kind(fa)
    kb, ib = feat.kind(fb)
    X, eps = feat.vertices, feat.eps
    if ka == FACE and kb != FACE:
        q, p, ok = _closest(feat, fb, fa)
        return p, q, ok
    if ka == EDGE and kb == VERTEX:
        q, p, ok = _closest(feat, fb, fa)
        return p, q, ok
    if ka == VERTEX and kb == VERTEX:
        return X[ia].copy(), X[ib].copy(), True
    if ka == VERTEX and kb == EDGE:
        p, e0, e1 = X[ia], X[feat.edges[ib, 0]], X[feat.edges[ib, 1]]
        _, hit = _vertex_edge(p, e0, e1, eps)
        u = e1 - e0
        t = float(np.dot(p - e0, u) / np.dot(u, u))
        return p.copy(), e0 + t * u, bool(hit)
    if ka == VERTEX and kb == FACE:
        p, tri, n = X[ia], X[feat.faces[ib]], feat.normals[ib]
        _, hit = _vertex_face(p, tri, n, feat.inward[ib], eps)
        return p.copy(), p - np.dot(p - tri[0], n) * n, bool(hit)
    if ka == EDGE and kb == EDGE:
        a0, a1 = X[feat.edges[ia, 0]], X[feat.edges[ia, 1]]
        b0, b1 = X[feat.edges[ib, 0]], X[feat.edges[ib, 1]]
        _, hit = _edge_edge(a0, a1, b0, b1, eps)
        u, v, w0 = a1 - a0, b1 - b0, a0 - b0
        A, B, C, D, E = u @ u, u @ v, v @ v, u @ w0, v @ w0
        den = A * C - B * B
        if den <= 0:
            return a0.copy(), b0.copy(), False
        s, t = (B * E - C * D) / den, (A * E - B * D) / den
        return a0 + s * u, b0 + t * v, bool(hit)
    raise ValueError(f"features {fa}, {fb} do not form a node kind")
