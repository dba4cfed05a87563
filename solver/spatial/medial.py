"""The medial regions M1, M2 of a double contact (Sections 3.7-3.8, Theorem 3.7.7).

Near a boundary point the surface is a cone from that point; its trace on the
unit sphere of directions is the *link*: a closed curve of great-circle arcs
(a face point: one great circle; an edge point: two half circles meeting at
the edge direction; a vertex: one arc per incident face, in fan order). The
medial region of finger ``i`` is the free space near ``p_i`` on the side of
the other finger: the free directions ``v`` with ``v . w > 0``, where ``w``
points toward the other finger.

* ``M_i`` is empty iff the link stays in the closed half ``v . w <= 0``
  (no surface direction approaches the other finger: ``M'_i`` empty) and
  ``w`` itself points into the body.
* Otherwise its connectivity is read exactly from the arcs of the link that
  lie in the open hemisphere ``v . w > 0``: each is a chord of that disc,
  chords do not cross, and two arcs of the rim circle belong to one region
  iff walking the region's boundary (rim, chord, rim) joins them.

:func:`direction_state` decides whether a direction points into the body,
out of it, or along the surface, with the spherical form of the
angle-weighted pseudonormal test (the nearest point of the link decides).
Theorem 3.7.7 then classifies a node: both empty -> immobilizing; one empty
and the other disconnected -> puncture; both ``M'`` empty while some ``M``
is not -> a *false* immobilizing grasp (Section 3.9.3), where a tunnel is
needed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..tolerance import TOL
from ..unionfind import UnionFind
from .features import EDGE, FACE, VERTEX, Features
from .nodes import cross as _cross

__all__ = [
    "Link",
    "LinkCache",
    "direction_state",
    "direction_states",
    "surface_approaches",
    "medial_class",
    "classify_contact_pair",
]

_RIM_LIFT = 1e-3
"""Largest angle (radians) by which a rim arc's test direction is lifted off the rim."""


@dataclass(frozen=True)
class Link:
    """Link of the surface at a feature's relative interior.

    Attributes
    ----------
    loops : list of ((k, 3) float, (k, 3) float)
        Per closed loop: directions ``U`` and the unit normal of the face
        holding the arc from ``U[k]`` to ``U[k + 1]`` (cyclic).
    arcs : list of tuple of arrays
        Per loop, derived once: next directions, edge pseudonormals
        (sum of the two faces' normals at ``U[k]``) and ``U[k] x U[k+1]``.
    apex_normal : (3,) float
        Angle-weighted pseudonormal at the apex.
    """

    loops: list[tuple[np.ndarray, np.ndarray]]
    apex_normal: np.ndarray

    @property
    def arcs(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        cached = self.__dict__.get("_arcs")
        if cached is None:
            cached = []
            for U, N in self.loops:
                nxt = np.roll(U, -1, axis=0)
                cached.append((U, N, nxt, N + np.roll(N, 1, axis=0), _cross(U, nxt)))
            object.__setattr__(self, "_arcs", cached)
        return cached


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _face_link(feat: Features, f: int) -> Link:
    n = feat.normals[f]
    tri = feat.vertices[feat.faces[f]]
    t1 = _unit(tri[1] - tri[0])
    t2 = _cross(n, t1)
    U = np.stack([t1, t2, -t1, -t2])
    return Link([(U, np.tile(n, (4, 1)))], n.copy())


def _edge_link(feat: Features, e: int) -> Link:
    a, b = feat.edges[e]
    X = feat.vertices
    u = _unit(X[b] - X[a])
    dirs, normals = [], []
    for f in feat.edge_faces[e]:
        c = next(v for v in feat.faces[f] if v != a and v != b)
        d = X[c] - X[a]
        dirs.append(_unit(d - np.dot(d, u) * u))
        normals.append(feat.normals[f])
    U = np.stack([u, dirs[0], -u, dirs[1]])
    N = np.stack([normals[0], normals[0], normals[1], normals[1]])
    return Link([(U, N)], _unit(normals[0] + normals[1]))


def _vertex_link(feat: Features, v: int) -> Link:
    X = feat.vertices
    succ: dict[int, tuple[int, int]] = {}
    apex = np.zeros(3)
    for f in feat.vertex_faces[v]:
        tri = list(feat.faces[f])
        k = tri.index(v)
        x, y = tri[(k + 1) % 3], tri[(k + 2) % 3]
        succ.setdefault(x, (y, int(f)))
        ux, uy = _unit(X[x] - X[v]), _unit(X[y] - X[v])
        apex += math.acos(float(np.clip(np.dot(ux, uy), -1.0, 1.0))) * feat.normals[f]
    loops = []
    todo = dict(succ)
    while todo:
        start = next(iter(todo))
        ring, normals = [], []
        x = start
        while x in todo:
            y, f = todo.pop(x)
            ring.append(x)
            normals.append(feat.normals[f])
            x = y
        loops.append((_unit(X[np.array(ring)] - X[v]), np.stack(normals)))
    return Link(loops, _unit(apex))


class LinkCache:
    """Links of features, built on first use."""

    def __init__(self, feat: Features):
        self.feat = feat
        self._links: dict[int, Link] = {}

    def __call__(self, fid: int) -> Link:
        link = self._links.get(fid)
        if link is None:
            kind, i = self.feat.kind(fid)
            link = {VERTEX: _vertex_link, EDGE: _edge_link, FACE: _face_link}[kind](self.feat, i)
            self._links[fid] = link
        return link


def direction_state(link: Link, w: np.ndarray) -> str:
    """Whether unit direction ``w`` points ``"inside"``, ``"free"`` or ``"tangent"``.

    Parameters
    ----------
    link : Link
    w : (3,) float
        Unit direction from the feature point.
    """
    return direction_states(link, np.asarray(w, dtype=float)[None])[0]


def direction_states(link: Link, W: np.ndarray) -> list[str]:
    """:func:`direction_state` for many unit directions ``W`` (k, 3) at once."""
    k = len(W)
    best = np.full(k, -np.inf)
    normal = np.tile(link.apex_normal, (k, 1))
    for U, N, nxt, edge_n, c in link.arcs:
        vals = W @ U.T  # (k, m)
        i = np.argmax(vals, axis=1)
        v = vals[np.arange(k), i]
        better = v > best
        best[better] = v[better]
        normal[better] = edge_n[i[better]]
        wn = W @ N.T  # (k, m)
        wp = W[:, None, :] - wn[:, :, None] * N[None]  # (k, m, 3)
        alpha = np.einsum("kmj,mj->km", _cross(wp, nxt[None]), c)
        beta = np.einsum("kmj,mj->km", _cross(U[None], wp), c)
        lens = np.sqrt(np.einsum("kmj,kmj->km", wp, wp))
        lens[~((alpha > 0) & (beta > 0))] = -np.inf
        j = np.argmax(lens, axis=1)
        lv = lens[np.arange(k), j]
        better = lv > best
        best[better] = lv[better]
        normal[better] = N[j[better]]
    normal[best <= 0.0] = link.apex_normal
    side = np.einsum("kj,kj->k", normal, W)
    tangent = (best > 0.0) & (1.0 - best * best <= TOL.mesh_angle**2)
    return ["tangent" if t else ("inside" if sd < 0.0 else "free") for t, sd in zip(tangent.tolist(), side.tolist())]


def surface_approaches(link: Link, w: np.ndarray) -> bool:
    """Whether some surface direction at the feature has ``v . w > 0`` (``M'`` non-empty)."""
    return any(bool(np.any(U @ w > TOL.mesh_angle)) for U, _ in link.loops)


def medial_class(link: Link, w: np.ndarray) -> str:
    """Topology of the medial region toward unit direction ``w``.

    Chord end points are taken where each chord reaches a small height
    above the rim rather than on the rim itself: links often touch the rim
    exactly (an edge direction perpendicular to ``w``, always so at edge
    nodes), and chords that meet there are then still ordered correctly.

    Returns
    -------
    {"empty", "connected", "disconnected"}
    """
    tol = TOL.mesh_angle
    e1 = _cross(w, np.array([1.0, 0.0, 0.0]))
    if np.linalg.norm(e1) < 0.5:
        e1 = _cross(w, np.array([0.0, 1.0, 0.0]))
    e1 = _unit(e1)
    e2 = _cross(w, e1)
    heights = [U @ w for U, _ in link.loops]
    plus_all = np.concatenate(heights) > tol
    if not plus_all.any():
        return "empty" if direction_state(link, w) == "inside" else "connected"
    lowest = float(np.concatenate(heights)[plus_all].min())
    lift = min(_RIM_LIFT, 0.5 * (lowest + tol))
    ends: list[tuple[float, int, np.ndarray, np.ndarray]] = []  # (angle, chord id, point, face normal)
    chord = 0
    for (U, N), s in zip(link.loops, heights):
        plus = s > tol
        if plus.all() or not plus.any():
            continue
        k = len(U)
        start = int(np.flatnonzero(~plus & np.roll(plus, -1))[0])  # a minus -> plus transition
        for idx in ((start + i) % k for i in range(k)):
            j = (idx + 1) % k
            if plus[idx] == plus[j]:
                continue
            lo, hi = (idx, j) if plus[j] else (j, idx)
            c = (s[hi] - lift) * U[lo] + (lift - s[lo]) * U[hi]
            ends.append((math.atan2(float(c @ e2), float(c @ e1)), chord, c, N[idx]))
            if not plus[j]:  # the chord leaves the hemisphere: the next one is new
                chord += 1
    if not ends:
        return "connected"  # every loop lies wholly above the rim: the rim region is one piece
    ends.sort(key=lambda e: e[0])
    n = len(ends)
    where: dict[int, list[int]] = {}
    for pos, (_, cid, _, _) in enumerate(ends):
        where.setdefault(cid, []).append(pos)
    partner = [0] * n
    for a, b in where.values():
        partner[a], partner[b] = b, a
    sets = UnionFind(n)
    # Walking a region's boundary: rim arc m, then the chord at its far end,
    # then the rim arc that starts at that chord's other end.
    for m in range(n):
        sets.union(partner[(m + 1) % n], m)
    # Colour rim arc m from the faces of the chords at its ends: the free side
    # of a chord is its face's outward side, and moving counter-clockwise
    # (w x c) from a chord end enters arc m; the better conditioned end decides.
    side = np.array([float(np.dot(_cross(w, c), nrm)) for _, _, c, nrm in ends])
    free_roots = set()
    for m in range(n):
        here, there = side[m], -side[(m + 1) % n]
        if (here if abs(here) >= abs(there) else there) > 0:
            free_roots.add(sets.find(m))
    if not free_roots:
        return "empty"
    return "connected" if len(free_roots) == 1 else "disconnected"


def classify_contact_pair(links: LinkCache, fa: int, fb: int, p1: np.ndarray, p2: np.ndarray) -> dict:
    """Theorem 3.7.7 at a double contact.

    Parameters
    ----------
    links : LinkCache
    fa, fb : int
        Features holding finger 1 and finger 2 (relative interiors).
    p1, p2 : (3,) float
        Finger positions.

    Returns
    -------
    dict
        ``m1``, ``m2`` (``"empty"|"connected"|"disconnected"``), ``m1_surface``,
        ``m2_surface`` (whether ``M'_i`` is non-empty), ``free1``, ``free2``
        (the finger can leave the surface straight toward the other) and
        ``type``: ``"immobilizing"``, ``"puncture"``, ``"false_immobilizing"``
        or ``"neither"``.
    """
    d = p2 - p1
    n = float(np.linalg.norm(d))
    if n <= links.feat.eps:
        return {
            "m1": "connected",
            "m2": "connected",
            "m1_surface": True,
            "m2_surface": True,
            "free1": False,
            "free2": False,
            "type": "escape",
        }
    w = d / n
    la, lb = links(fa), links(fb)
    m1, m2 = medial_class(la, w), medial_class(lb, -w)
    s1, s2 = surface_approaches(la, w), surface_approaches(lb, -w)
    free1 = direction_state(la, w) == "free"
    free2 = direction_state(lb, -w) == "free"
    if m1 == "empty" and m2 == "empty":
        kind = "immobilizing"
    elif (m1 == "empty" and m2 == "disconnected") or (m2 == "empty" and m1 == "disconnected"):
        kind = "puncture"
    elif not s1 and not s2:
        kind = "false_immobilizing"
    else:
        kind = "neither"
    return {"m1": m1, "m2": m2, "m1_surface": s1, "m2_surface": s2, "free1": free1, "free2": free2, "type": kind}
