"""Immobilizing grasps of a mesh: near a point, or all of them.

A node is immobilizing when both medial regions are empty (Theorem 3.7.7).
A cheap necessary condition prunes the pairs first: no surface direction at
either contact may approach the other finger (``M'_i`` empty), i.e. every
direction of each feature's link has ``v . w <= tol``. The scan runs over all
vertex-vertex, vertex-edge, vertex-face and edge-edge pairs (each unordered
pair once, reported with finger 1 on the first feature), vectorised per
first feature; survivors get the exact classification.

Degenerate geometry (parallel faces, parallel edges) gives plateaus of tied
immobilizing nodes; nodes of equal opening that share a polychoron belong
to one plateau and are reported once, with the plateau's size.
"""

from __future__ import annotations

import time
from typing import Any, Sequence

import numpy as np
import trimesh

from ..errors import LimitError
from ..tolerance import TOL
from .contact import ContactSpace3D
from .features import Features
from .graph import CagingGraph3D
from .report import node_grasp

__all__ = ["surface_directions", "immobilizing_nodes", "immobilizing_grasps", "MAX_FACES_ALL"]

MAX_FACES_ALL = 12000
"""Largest mesh (faces) for which :func:`immobilizing_grasps` lists all grasps."""


def surface_directions(feat: Features) -> np.ndarray:
    """Unit surface directions of every feature's link, zero-padded.

    Returns
    -------
    (n_features, k, 3) float
        Vertices: directions of the incident edges. Edges: the two in-face
        perpendiculars (the edge's own direction is perpendicular to ``w`` at
        every edge node). Faces: four in-plane directions.
    """
    V, E, F = feat.n_vertices, feat.n_edges, feat.n_faces
    X = feat.vertices
    a, b = feat.edges[:, 0], feat.edges[:, 1]
    u = X[b] - X[a]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    owner = np.concatenate([a, b])
    dirs = np.concatenate([u, -u])
    order = np.argsort(owner, kind="stable")
    owner, dirs = owner[order], dirs[order]
    deg = np.bincount(owner, minlength=V)
    k = max(int(deg.max()), 4)
    out = np.zeros((V + E + F, k, 3))
    slot = np.arange(len(owner)) - np.repeat(np.cumsum(deg) - deg, deg)
    out[owner, slot] = dirs
    f_idx = np.repeat(np.arange(F), 3)
    side = np.tile(np.arange(3), F)
    e_idx = feat.face_edges.reshape(-1)
    # Each edge appears on two face sides: the first gets column 0, the second column 1.
    order = np.argsort(e_idx, kind="stable")
    col = np.empty(len(e_idx), dtype=np.int64)
    col[order] = np.tile([0, 1], E)
    out[V + e_idx, col] = feat.inward[f_idx, side]
    tri = X[feat.faces]
    t1 = tri[:, 1] - tri[:, 0]
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = feat.inward[:, 0]
    out[V + E + np.arange(F), 0] = t1
    out[V + E + np.arange(F), 1] = t2
    out[V + E + np.arange(F), 2] = -t1
    out[V + E + np.arange(F), 3] = -t2
    return out


def _scan(space: ContactSpace3D, a: int, kind: str, after: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes with finger 1 on feature ``a`` and finger 2 on every feature of ``kind``.

    Returns
    -------
    fb : (m,) int
        Global ids of the partner features forming nodes.
    p1, p2 : (m, 3) float
        Finger positions.
    """
    feat = space.feat
    V, E = feat.n_vertices, feat.n_edges
    X = feat.vertices
    eps = space.eps
    ea, eb = X[feat.edges[:, 0]], X[feat.edges[:, 1]]
    ka, ia = feat.kind(a)
    if kind == "V":
        bs = np.arange(ia + 1 if (after and ka == 0) else 0, V)
        p2 = X[bs]
        fb = bs
        if ka == 0:
            p1 = np.broadcast_to(X[ia], p2.shape)
            ok = bs != ia
        elif ka == 1:
            a0, a1 = ea[ia], eb[ia]
            u = a1 - a0
            t = (p2 - a0) @ u / float(u @ u)
            length = float(np.linalg.norm(u))
            ok = (t * length > eps) & ((1 - t) * length > eps)
            p1 = a0 + t[:, None] * u
        else:
            tri, n = X[feat.faces[ia]], feat.normals[ia]
            h = (p2 - tri[0]) @ n
            p1 = p2 - h[:, None] * n
            dist = np.einsum("msk,sk->ms", p1[:, None, :] - tri[None], feat.inward[ia])
            ok = np.all(dist > eps, axis=1)
    elif kind == "E":
        bs = np.arange(ia + 1 if (after and ka == 1) else 0, E)
        b0, b1 = ea[bs], eb[bs]
        fb = V + bs
        if ka == 0:
            u = b1 - b0
            t = np.einsum("ij,ij->i", X[ia] - b0, u) / np.einsum("ij,ij->i", u, u)
            length = np.linalg.norm(u, axis=1)
            ok = (t * length > eps) & ((1 - t) * length > eps)
            p1 = np.broadcast_to(X[ia], b0.shape)
            p2 = b0 + t[:, None] * u
        else:
            a0, a1 = ea[ia], eb[ia]
            uu, vv, w0 = a1 - a0, b1 - b0, a0 - b0
            A = float(uu @ uu)
            B = vv @ uu
            C = np.einsum("ij,ij->i", vv, vv)
            D = w0 @ uu
            Ee = np.einsum("ij,ij->i", vv, w0)
            den = A * C - B * B
            par = den <= TOL.mesh_angle**2 * A * C
            den = np.where(par, 1.0, den)
            s = (B * Ee - C * D) / den
            t = (A * Ee - B * D) / den
            la, lb = np.sqrt(A), np.sqrt(C)
            ok = ~par & (s * la > eps) & ((1 - s) * la > eps) & (t * lb > eps) & ((1 - t) * lb > eps)
            p1 = a0 + s[:, None] * uu
            p2 = b0 + t[:, None] * vv
    else:  # faces, finger 1 at vertex a
        bs = np.arange(feat.n_faces)
        tri, n = X[feat.faces], feat.normals
        h = np.einsum("ij,ij->i", X[ia] - tri[:, 0], n)
        p2 = X[ia] - h[:, None] * n
        dist = np.einsum("isk,isk->is", p2[:, None, :] - tri, feat.inward)
        ok = np.all(dist > eps, axis=1)
        p1 = np.broadcast_to(X[ia], p2.shape)
        fb = V + E + bs
    return fb[ok], p1[ok], p2[ok]


def _passing(space: ContactSpace3D, S: np.ndarray, a: int, kind: str, after: bool) -> list[int]:
    """Keys of nodes (finger 1 on ``a``) passing the ``M'``-empty test at both fingers."""
    fb, p1, p2 = _scan(space, a, kind, after)
    d = p2 - p1
    norm = np.linalg.norm(d, axis=1)
    big = norm > space.eps
    if not big.any():
        return []
    w = d[big] / norm[big, None]
    fb = fb[big]
    tol = TOL.mesh_angle
    keep = (np.einsum("kj,mj->mk", S[a], w).max(axis=1) <= tol) & (
        np.einsum("mkj,mj->mk", S[fb], -w).max(axis=1) <= tol)
    return [space.key(a, b) for b in fb[keep].tolist()]


_PARTNERS = {0: ("V", "E", "F"), 1: ("V", "E"), 2: ("V",)}


def immobilizing_nodes(space: ContactSpace3D, first: Sequence[int] | None = None) -> list[int]:
    """Keys of immobilizing nodes.

    Parameters
    ----------
    space : ContactSpace3D
    first : sequence of int, optional
        Global feature ids allowed for finger 1 (all pairs with finger 1 on
        one of them). Without it every unordered pair is scanned once
        (vertex-vertex, vertex-edge, vertex-face, edge-edge).
    """
    feat = space.feat
    V, E = feat.n_vertices, feat.n_edges
    S = surface_directions(feat)
    graph = CagingGraph3D(space)
    cands: list[int] = []
    if first is None:
        for a in range(V):
            for kind in ("V", "E", "F"):
                cands += _passing(space, S, a, kind, after=True)
        for a in range(V, V + E):
            cands += _passing(space, S, a, "E", after=True)
    else:
        for a in np.asarray(first).tolist():
            for kind in _PARTNERS[feat.kind(a)[0]]:
                cands += _passing(space, S, a, kind, after=False)
    return [k for k in cands if graph.is_immobilizing(k)]


def group_plateaus(space: ContactSpace3D, keys: list[int]) -> list[list[int]]:
    """Split immobilizing nodes into plateaus (equal opening, sharing a polychoron)."""
    feat = space.feat
    order = sorted(keys, key=space.value)
    parent = {k: k for k in order}

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    faces = {k: tuple(set(feat.incident_faces(f).tolist()) for f in space.features_of(k)) for k in order}
    for i, k in enumerate(order):
        for m in order[i + 1:]:
            if space.value(m) > space.value(k) + space.eps:
                break
            if faces[k][0] & faces[m][0] and faces[k][1] & faces[m][1]:
                parent[find(m)] = find(k)
            elif faces[k][0] & faces[m][1] and faces[k][1] & faces[m][0]:
                parent[find(m)] = find(k)
    groups: dict[int, list[int]] = {}
    for k in order:
        groups.setdefault(find(k), []).append(k)
    return list(groups.values())


def immobilizing_grasps(space: ContactSpace3D, near: Sequence[float] | None = None,
                        radius: float | None = None) -> dict[str, Any]:
    """Immobilizing grasps, one per plateau, sorted by opening.

    Parameters
    ----------
    space : ContactSpace3D
    near : (3,) float, optional
        Only grasps with a finger on a feature within ``radius`` of this point.
    radius : float, optional
        Default: 5 % of the mesh's size.

    Returns
    -------
    dict
        ``{"grasps": [Grasp3D dict + "plateau_size"], "stats": {...}}``.

    Raises
    ------
    LimitError
        Listing all grasps of a mesh larger than :data:`MAX_FACES_ALL` faces.
    """
    t0 = time.perf_counter()
    feat = space.feat
    if near is None:
        if feat.n_faces > MAX_FACES_ALL:
            raise LimitError("too_many_faces",
                             f"listing all immobilizing grasps is limited to {MAX_FACES_ALL} faces "
                             f"(this mesh has {feat.n_faces}); give a point to list grasps near it",
                             {"faces": feat.n_faces})
        keys = immobilizing_nodes(space)
    else:
        p = np.asarray(near, dtype=float).reshape(3)
        r = 0.05 * feat.scale if radius is None else float(radius)
        keys = immobilizing_nodes(space, _features_near(feat, p, r))
    groups = group_plateaus(space, keys)
    out = []
    for g in groups:
        item = node_grasp(space, g[0])
        item["plateau_size"] = len(g)
        out.append(item)
    out.sort(key=lambda x: x["opening"])
    return {"grasps": out, "stats": {"candidates_kept": len(keys), "elapsed_s": time.perf_counter() - t0}}


def _features_near(feat: Features, p: np.ndarray, r: float) -> np.ndarray:
    """Vertices, edges and faces within ``r`` of ``p``."""
    X = feat.vertices
    verts = np.flatnonzero(np.linalg.norm(X - p, axis=1) <= r)
    a, b = X[feat.edges[:, 0]], X[feat.edges[:, 1]]
    u = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, u) / np.einsum("ij,ij->i", u, u), 0, 1)
    edges = np.flatnonzero(np.linalg.norm(a + t[:, None] * u - p, axis=1) <= r)
    tri = X[feat.faces]
    close = trimesh.triangles.closest_point(tri, np.broadcast_to(p, (len(tri), 3)))
    faces = np.flatnonzero(np.linalg.norm(close - p, axis=1) <= r)
    return np.concatenate([verts, feat.n_vertices + edges, feat.n_vertices + feat.n_edges + faces])
