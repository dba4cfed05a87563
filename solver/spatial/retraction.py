"""Retraction (tunnel) edges of many nodes at once (Section 3.9.5).

At a node where a finger can leave the surface straight toward the other
finger, the finger retracts along the grasp line until it hits the surface
(a trimesh ray cast that ignores the hit at its own origin). The edge ends
at the minimum node of each polychoron holding the hit configuration, or at
an escape node when the finger reaches the other one. The opening only
decreases along a retraction, so every such edge is a real path in free
space. All rays of a batch of nodes are cast in one call and all landing
polychora are evaluated in one vectorised call.
"""

from __future__ import annotations

import numpy as np
import trimesh
from trimesh.ray import ray_triangle

from ..tolerance import TOL
from .contact import ContactSpace3D
from .medial import direction_states
from .receding import pair_points

__all__ = ["RayCaster", "retraction_targets"]


class RayCaster:
    """First surface hit of rays leaving the surface (trimesh ray module).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    scale : float
        Object size, for the origin tolerance ``TOL.ray_length(scale)``.
    """

    def __init__(self, mesh: trimesh.Trimesh, scale: float):
        self.intersector = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)
        self.skip = TOL.ray_length(scale)
        self.cast = 0

    def first_hits(
        self, origins: np.ndarray, directions: np.ndarray, reach: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Distance and face of the first hit beyond each ray's origin.

        Parameters
        ----------
        origins, directions : (k, 3) float
            Directions unit length.
        reach : (k,) float, optional
            Hits farther than ``reach`` along a ray may be missed (then the
            ray reports the first hit within reach or none): the ray only
            looks for triangles near its first ``reach``, which is what
            makes long rays through a large mesh cheap. Hits within reach
            are exactly those of the whole ray.

        Returns
        -------
        t : (k,) float
            ``inf`` where nothing is hit.
        face : (k,) int
            ``-1`` where nothing is hit.
        """
        k = len(origins)
        t = np.full(k, np.inf)
        face = np.full(k, -1, dtype=np.int64)
        self.cast += k
        if k == 0:
            return t, face
        if reach is None:
            locations, ray_idx, tri_idx = self.intersector.intersects_location(origins, directions, multiple_hits=True)
        else:
            locations, ray_idx, tri_idx = self._hits_within(origins, directions, np.asarray(reach, dtype=float))
        if len(ray_idx):
            dist = np.einsum("ij,ij->i", locations - origins[ray_idx], directions[ray_idx])
            keep = dist > self.skip
            ray_idx, dist, tri_idx = ray_idx[keep], dist[keep], tri_idx[keep]
            order = np.lexsort((dist, ray_idx))
            ray_idx, dist, tri_idx = ray_idx[order], dist[order], tri_idx[order]
            first = np.r_[True, ray_idx[1:] != ray_idx[:-1]] if len(ray_idx) else np.zeros(0, dtype=bool)
            t[ray_idx[first]] = dist[first]
            face[ray_idx[first]] = tri_idx[first]
        return t, face

    def _hits_within(
        self, origins: np.ndarray, directions: np.ndarray, reach: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``intersects_location``'s hits (locations, rays, triangles) of the rays' first ``reach``, same order.

        The steps of trimesh's ``ray_triangle_id`` and ``intersects_id`` with one change: each
        ray's r-tree query box is trimesh's box cut down to the box of the ray's first
        ``reach`` (padded like trimesh's). An r-tree query with a smaller box visits a subset of
        the same nodes in the same order (the query is a depth-first walk; relied on, and checked
        by ``tests/solver/spatial/test_pruning.py``, not proven), so the candidates are a
        subsequence of trimesh's, the per-candidate arithmetic is row by row, and which of two
        coincident hits (a ray through an edge) is kept is decided the same way.
        """
        mesh = self.intersector.mesh
        tree = mesh.triangles_tree
        pad = _RAY_BOX_PAD + self.skip
        boxes = ray_triangle.ray_bounds(origins, directions, bounds=tree.bounds)
        ends = origins + reach[:, None] * directions
        boxes[:, :3] = np.maximum(boxes[:, :3], np.minimum(origins, ends) - pad)
        boxes[:, 3:] = np.minimum(boxes[:, 3:], np.maximum(origins, ends) + pad)
        cand_tri: list[int] = []
        cand_ray: list[int] = []
        for i, box in enumerate(boxes):
            if np.all(box[:3] <= box[3:]):
                hit = list(tree.intersection(box))
                cand_tri.extend(hit)
                cand_ray.extend([i] * len(hit))
        if not cand_tri:
            return np.zeros((0, 3)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        tri_c, ray_c = np.array(cand_tri, dtype=np.int64), np.array(cand_ray, dtype=np.int64)
        triangles = mesh.triangles[tri_c]
        location, valid = trimesh.intersections.planes_lines(
            plane_origins=triangles[:, 0, :],
            plane_normals=mesh.face_normals[tri_c],
            line_origins=origins[ray_c],
            line_directions=directions[ray_c],
        )
        if not valid.any():
            return np.zeros((0, 3)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        bary = trimesh.triangles.points_to_barycentric(triangles[valid], location)
        zero = trimesh.constants.tol.zero
        inside = np.logical_and((bary > -zero).all(axis=1), (bary < (1 + zero)).all(axis=1))
        tri_c, ray_c, location = tri_c[valid][inside], ray_c[valid][inside], location[inside]
        forward = trimesh.util.diagonal_dot(location - origins[ray_c], directions[ray_c]) > -1e-6
        tri_c, ray_c, location = tri_c[forward], ray_c[forward], location[forward]
        if len(tri_c) == 0:
            return location, ray_c, tri_c
        unique = trimesh.grouping.unique_rows(np.column_stack((location, ray_c)))[0]
        return location[unique], ray_c[unique], tri_c[unique]


_RAY_BOX_PAD = 1e-5
"""trimesh's own padding of a ray's query box (``ray_bounds``' ``buffer_dist``)."""


def _free(space: ContactSpace3D, features: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Whether direction ``W[i]`` leaves the surface into free space at ``features[i]``."""
    out = np.zeros(len(features), dtype=bool)
    if len(features) == 0:
        return out
    order = np.argsort(features, kind="stable")
    bounds = np.flatnonzero(np.r_[True, features[order][1:] != features[order][:-1], True])
    for lo, hi in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
        rows = order[lo:hi]
        states = direction_states(space.links(int(features[rows[0]])), W[rows])
        out[rows] = [s == "free" for s in states]
    return out


def retraction_targets(
    space: ContactSpace3D, rays: RayCaster, keys: np.ndarray, whole_rays: bool = False
) -> list[list[int]]:
    """End nodes of the retraction edges leaving each node.

    Parameters
    ----------
    space : ContactSpace3D
    rays : RayCaster
    keys : (k,) int
        Nodes; escape nodes (``d <= eps``) have no retraction edges.
    whole_rays : bool, optional
        Cast each ray through the whole mesh (the reference) instead of
        only up to the other finger; the edges are the same.

    Returns
    -------
    list of list of int
        Per node: for finger 1 (if free), then finger 2 (if free), the
        escape node or the minimum nodes of the polychora where it lands
        (the node itself left out).
    """
    keys = np.asarray(keys, dtype=np.int64)
    if len(keys) == 0:
        return []
    nf, feat = space.nf, space.feat
    fa, fb = keys // nf, keys % nf
    p1, p2, _ = pair_points(feat, fa, fb)
    d = np.linalg.norm(p2 - p1, axis=1)
    w = (p2 - p1) / np.where(d > 0, d, 1.0)[:, None]
    # Movers in the order finger 1 then finger 2 of each node; none at escape nodes.
    node = np.r_[np.arange(len(keys)), np.arange(len(keys))]
    finger = np.r_[np.zeros(len(keys), dtype=np.int64), np.ones(len(keys), dtype=np.int64)]
    origin = np.r_[p1, p2]
    direction = np.r_[w, -w]
    moving = np.r_[fa, fb]
    free = np.r_[d, d] > space.eps
    free[free] = _free(space, moving[free], direction[free])
    order = np.lexsort((finger[free], node[free]))
    node, finger, origin, direction = (x[free][order] for x in (node, finger, origin, direction))
    still = np.where(finger == 0, fb[node], fa[node])
    # A hit at or beyond the other finger is an escape whatever it is: look no farther.
    t, face = rays.first_hits(origin, direction, None if whole_rays else d[node] + space.eps)
    escapes = (face < 0) | (t >= d[node] - space.eps)
    pieces_i, pieces_j, owner = [], [], []
    for m in np.flatnonzero(~escapes).tolist():
        other = feat.incident_faces(int(still[m]))
        hit = np.full(len(other), face[m])
        pieces_i.append(hit if finger[m] == 0 else other)
        pieces_j.append(other if finger[m] == 0 else hit)
        owner.append(np.full(len(other), m))
    landing: dict[int, list[int]] = {}
    if owner:
        mins, _ = space.minima(np.concatenate(pieces_i), np.concatenate(pieces_j))
        for m, target in zip(np.concatenate(owner).tolist(), mins):
            landing.setdefault(m, []).append(target)
    out: list[list[int]] = [[] for _ in keys]
    for m in range(len(node)):
        n = int(node[m])
        if escapes[m]:
            out[n].append(space.escape_node(int(still[m])))
        else:
            out[n].extend(x for x in landing[m] if x != int(keys[n]))
    return out
