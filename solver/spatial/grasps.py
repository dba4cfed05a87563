"""Immobilizing grasps of a mesh: near a point, or all of them.

A node is immobilizing when both medial regions are empty (Theorem 3.7.7).
A cheap necessary condition prunes the pairs first: no surface direction at
either contact may approach the other finger (``M'_i`` empty), i.e. every
direction of each feature's link has ``v . w <= tol``. The scan runs over all
vertex-vertex, vertex-edge, vertex-face and edge-edge pairs (each unordered
pair once, reported with finger 1 on the first feature) as blocks of matrix
products (:mod:`solver.spatial.receding`); survivors get the exact
classification.

Degenerate geometry (parallel faces, parallel edges) gives plateaus of tied
immobilizing nodes; nodes of equal opening that share a polychoron belong
to one plateau and are reported once, with the plateau's size.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import trimesh
from numpy.typing import ArrayLike

from ..errors import LimitError
from ..unionfind import UnionFind
from .contact import ContactSpace3D
from .features import Features
from .graph import CagingGraph3D
from .nodes import edge_edge_params
from .receding import Receding, receding_keys
from .report import node_grasp

__all__ = [
    "surface_directions",
    "scan_pairs",
    "count_nodes",
    "surface_minima",
    "immobilizing_nodes",
    "immobilizing_grasps",
    "MAX_FACES_ALL",
]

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


def scan_pairs(space: ContactSpace3D, A: np.ndarray, kind: str, after: bool) -> tuple[np.ndarray, ...]:
    """Nodes with finger 1 on features ``A`` (one kind) and finger 2 on every feature of ``kind``.

    Parameters
    ----------
    A : (k,) int
        Global feature ids, all vertices, all edges or all faces.
    kind : {"V", "E", "F"}
    after : bool
        Keep only partners with a larger id (each unordered pair once).

    Returns
    -------
    fa, fb : (m,) int
        Feature ids of the pairs forming nodes.
    p1, p2 : (m, 3) float
        Finger positions.
    """
    feat = space.feat
    V, E = feat.n_vertices, feat.n_edges
    X = feat.vertices
    eps = space.eps
    ea, eb = X[feat.edges[:, 0]], X[feat.edges[:, 1]]
    ka, _ = feat.kind(int(A[0]))
    ia = A - (0, V, V + E)[ka]
    if kind == "V":
        fb = np.arange(V)
        q = X[None, :, :]
        if ka == 0:
            p1 = np.broadcast_to(X[ia][:, None, :], (len(A), V, 3))
            p2 = np.broadcast_to(q, p1.shape)
            ok = np.ones(p1.shape[:2], dtype=bool)
        elif ka == 1:
            a0, u = ea[ia][:, None, :], (eb - ea)[ia][:, None, :]
            t = np.einsum("kmj,kmj->km", q - a0, np.broadcast_to(u, (len(A), V, 3))) / np.einsum("kmj,kmj->km", u, u)
            length = np.linalg.norm(u, axis=2)
            ok = (t * length > eps) & ((1 - t) * length > eps)
            p1 = a0 + t[:, :, None] * u
            p2 = np.broadcast_to(q, p1.shape)
        else:
            tri, n = X[feat.faces[ia]], feat.normals[ia][:, None, :]
            h = np.einsum("kmj,kmj->km", q - tri[:, None, 0, :], np.broadcast_to(n, (len(A), V, 3)))
            p1 = q - h[:, :, None] * n
            dist = np.einsum("kmsj,ksj->kms", p1[:, :, None, :] - tri[:, None], feat.inward[ia])
            ok = np.all(dist > eps, axis=2)
            p2 = np.broadcast_to(q, p1.shape)
    elif kind == "E":
        fb = V + np.arange(E)
        b0, v = ea[None], (eb - ea)[None]
        if ka == 0:
            pa = X[ia][:, None, :]
            t = np.einsum("kmj,kmj->km", pa - b0, np.broadcast_to(v, (len(A), E, 3))) / np.einsum("kmj,kmj->km", v, v)
            length = np.linalg.norm(v, axis=2)
            ok = (t * length > eps) & ((1 - t) * length > eps)
            p1 = np.broadcast_to(pa, (len(A), E, 3))
            p2 = b0 + t[:, :, None] * v
        else:
            a0, u = ea[ia][:, None, :], (eb - ea)[ia][:, None, :]
            s, t, ok = edge_edge_params(a0, a0 + u, b0, b0 + v, eps)
            p1 = a0 + s[:, :, None] * u
            p2 = b0 + t[:, :, None] * v
    else:  # faces, finger 1 at vertices
        fb = V + E + np.arange(feat.n_faces)
        tri, n = X[feat.faces], feat.normals
        pa = X[ia][:, None, :]
        h = np.einsum("kmj,mj->km", pa - tri[None, :, 0, :], n)
        p2 = pa - h[:, :, None] * n[None]
        dist = np.einsum("kmsj,msj->kms", p2[:, :, None, :] - tri[None], feat.inward)
        ok = np.all(dist > eps, axis=2)
        p1 = np.broadcast_to(pa, p2.shape)
    if after:
        ok &= fb[None, :] > A[:, None]
    rows, cols = np.nonzero(ok)
    return A[rows], fb[cols], p1[rows, cols], p2[rows, cols]


_CHUNK = 2_000_000
"""Pairs evaluated per vectorised block of :func:`count_nodes` (bounds its memory)."""


def count_nodes(space: ContactSpace3D) -> int:
    """Nodes of the whole caging graph (ordered pairs), counted without building it.

    ``V**2`` vertex-vertex nodes (escape nodes included) plus twice the
    unordered vertex-edge, vertex-face and edge-edge nodes.
    """
    feat = space.feat
    V, E = feat.n_vertices, feat.n_edges
    total = 0
    for A, kind in ((np.arange(V), "E"), (np.arange(V), "F"), (V + np.arange(E), "E")):
        m = {"E": E, "F": feat.n_faces}[kind]
        step = max(1, _CHUNK // max(m, 1))
        for i in range(0, len(A), step):
            total += len(scan_pairs(space, A[i : i + step], kind, after=True)[0])
    return V * V + 2 * total


_PARTNERS = {0: ("V", "E", "F"), 1: ("V", "E"), 2: ("V",)}


def surface_minima(space: ContactSpace3D, first: ArrayLike | None = None, prune: bool = True) -> list[int]:
    """Keys of nodes where neither finger's surface approaches the other (both ``M'`` empty).

    These are the nodes that can be local minima of the opening in contact
    space: immobilizing grasps and false immobilizing grasps.

    Parameters
    ----------
    space : ContactSpace3D
    first : sequence of int, optional
        Global feature ids allowed for finger 1 (all pairs with finger 1 on
        one of them). Without it every unordered pair is scanned once
        (vertex-vertex, vertex-edge, vertex-face, edge-edge).
    prune : bool, optional
        Skip the pairs spatial pruning rules out (:class:`~solver.spatial.receding.Receding`);
        the same keys in the same order either way.
    """
    feat = space.feat
    V, E = feat.n_vertices, feat.n_edges
    S = surface_directions(feat)
    scan = Receding(feat, S, prune=prune)
    cands: list[int] = []
    if first is None:
        verts = np.arange(V)
        for kind in ("V", "E", "F"):
            cands += receding_keys(feat, S, verts, kind, True, scan)
        cands += receding_keys(feat, S, V + np.arange(E), "E", True, scan)
    else:
        keys = np.asarray(first, dtype=np.int64)
        bounds = (0, V, V + E, feat.n_features)
        for k in range(3):
            group = keys[(keys >= bounds[k]) & (keys < bounds[k + 1])]
            for kind in _PARTNERS[k]:
                cands += receding_keys(feat, S, group, kind, False, scan)
    return cands


def immobilizing_nodes(space: ContactSpace3D, first: ArrayLike | None = None) -> list[int]:
    """Keys of immobilizing nodes (see :func:`surface_minima` for ``first``)."""
    graph = CagingGraph3D(space)
    return [k for k in surface_minima(space, first) if graph.is_immobilizing(k)]


def group_plateaus(space: ContactSpace3D, keys: list[int]) -> list[list[int]]:
    """Split immobilizing nodes into plateaus (equal opening, sharing a polychoron)."""
    feat = space.feat
    order = sorted(keys, key=space.value)
    sets = UnionFind(len(order))
    faces = [tuple(set(feat.incident_faces(f).tolist()) for f in space.features_of(k)) for k in order]
    for i, k in enumerate(order):
        for j in range(i + 1, len(order)):
            if space.value(order[j]) > space.value(k) + space.eps:
                break
            a, b = faces[i], faces[j]
            if (a[0] & b[0] and a[1] & b[1]) or (a[0] & b[1] and a[1] & b[0]):
                sets.union(i, j)
    return [[order[i] for i in group] for group in sets.groups()]


def immobilizing_grasps(
    space: ContactSpace3D, near: Sequence[float] | None = None, radius: float | None = None, with_keys: bool = False
) -> dict[str, Any]:
    """Immobilizing grasps, one per plateau, sorted by opening.

    Parameters
    ----------
    space : ContactSpace3D
    near : (3,) float, optional
        Only grasps with a finger (its contact point) within ``radius`` of this point.
    radius : float, optional
        Default: 5 % of the mesh's size.
    with_keys : bool, optional
        Add ``"keys"``: the node key of each listed grasp (same order).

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
            raise LimitError(
                "too_many_faces",
                f"listing all immobilizing grasps is limited to {MAX_FACES_ALL} faces "
                f"(this mesh has {feat.n_faces}); give a point to list grasps near it",
                {"faces": feat.n_faces},
            )
        keys = immobilizing_nodes(space)
    else:
        p = np.asarray(near, dtype=float).reshape(3)
        r = 0.05 * feat.scale if radius is None else float(radius)
        # The feature prefilter is a superset (a finger on a feature is never nearer than the feature);
        # the listing promises a finger within r, so keep exactly those nodes.
        keys = [
            k
            for k in immobilizing_nodes(space, _features_near(feat, p, r))
            if min(float(np.linalg.norm(x - p)) for x in space.points(k)) <= r
        ]
    groups = group_plateaus(space, keys)
    out = []
    for g in groups:
        item = node_grasp(space, g[0])
        item["plateau_size"] = len(g)
        out.append((item, g[0]))
    out.sort(key=lambda x: x[0]["opening"])
    result: dict[str, Any] = {
        "grasps": [item for item, _ in out],
        "stats": {"candidates_kept": len(keys), "elapsed_s": time.perf_counter() - t0},
    }
    if with_keys:
        result["keys"] = [k for _, k in out]
    return result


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
