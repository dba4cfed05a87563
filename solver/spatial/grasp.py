"""Target grasps on a mesh: from a client's finger specification to a graph node.

A finger is given as a point (snapped onto the surface within a tolerance,
refused if farther), a vertex, an edge (optionally ``t`` in [0, 1] along it)
or a face (optionally ``barycentric``). A placement that is not a node is
*squeezed*: it moves to the minimum of ``d`` over the cell of its two
features (a straight path in a convex cell, so the opening never exceeds the
start), then down star and tunnel edges while some neighbour is lower, until
it reaches a local minimum of the graph.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from ..errors import GraspError
from ..tolerance import TOL
from .contact import ContactSpace3D
from .features import EDGE, FACE, VERTEX
from .graph import CagingGraph3D

__all__ = ["Placement3D", "place_grasp", "squeeze"]


@dataclass(frozen=True)
class Placement3D:
    """Two fingers on the surface.

    Attributes
    ----------
    points : (2, 3) float
        Finger positions.
    features : tuple of int
        Global feature id holding each finger (relative interior).
    """

    points: np.ndarray
    features: tuple[int, int]


def _index(value: Any, n: int, what: str, finger: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) < n:
        raise GraspError(
            "bad_feature_index",
            f"finger {finger}: {what} {value!r} does not exist (the mesh has {n})",
            {"finger": finger, what: value},
        )
    return int(value)


def locate(space: ContactSpace3D, point: np.ndarray, face: int) -> int:
    """Feature (global id) whose relative interior holds a point of a face."""
    feat = space.feat
    X = feat.vertices
    corners = feat.faces[face]
    for v in corners:
        if np.linalg.norm(point - X[v]) <= space.eps:
            return int(v)
    for k in range(3):
        a, b = X[corners[k]], X[corners[(k + 1) % 3]]
        u = b - a
        t = float(np.dot(point - a, u) / np.dot(u, u))
        if np.linalg.norm(a + t * u - point) <= space.eps:
            return feat.fid(EDGE, int(feat.face_edges[face, k]))
    return feat.fid(FACE, face)


def _finger(space: ContactSpace3D, spec: Mapping[str, Any], finger: int, snap: float) -> tuple[np.ndarray, int]:
    feat = space.feat
    given = [k for k in ("point", "vertex", "edge", "face") if spec.get(k) is not None]
    if len(given) != 1:
        raise GraspError(
            "bad_grasp",
            f"finger {finger}: give exactly one of point, vertex, edge, face (got {given})",
            {"finger": finger},
        )
    kind = given[0]
    # A companion field of another kind would be silently ignored: refuse it instead.
    unknown = sorted(set(spec) - {"point", "vertex", "edge", "face", "t", "barycentric"})
    if unknown:
        raise GraspError("bad_grasp", f"finger {finger}: unknown field(s) {unknown}", {"finger": finger})
    for extra, owner in (("t", "edge"), ("barycentric", "face")):
        if spec.get(extra) is not None and kind != owner:
            raise GraspError(
                "bad_grasp",
                f"finger {finger}: {extra} goes with {owner} only, not with {kind}",
                {"finger": finger, "field": extra},
            )
    if kind == "point":
        try:
            p = np.asarray(spec["point"], dtype=float).reshape(3)
        except (TypeError, ValueError) as exc:
            raise GraspError("bad_grasp", f"finger {finger}: point must be three numbers", {"finger": finger}) from exc
        if not np.all(np.isfinite(p)):
            raise GraspError("bad_grasp", f"finger {finger}: point has a non-finite coordinate", {"finger": finger})
        closest, dist, tri = trimesh.proximity.closest_point(space.mesh, p[None])
        if float(dist[0]) > snap:
            raise GraspError(
                "off_surface",
                f"finger {finger}: point {p.tolist()} is {float(dist[0]):.6g} from the surface, "
                f"farther than the snapping tolerance {snap:.6g}",
                {"finger": finger, "point": p.tolist(), "distance": float(dist[0])},
            )
        q = closest[0]
        return q, locate(space, q, int(tri[0]))
    if kind == "vertex":
        v = _index(spec["vertex"], feat.n_vertices, "vertex", finger)
        return feat.vertices[v].copy(), feat.fid(VERTEX, v)
    if kind == "edge":
        e = _index(spec["edge"], feat.n_edges, "edge", finger)
        t = float(spec.get("t", 0.5))
        if not 0.0 < t < 1.0:
            raise GraspError("bad_grasp", f"finger {finger}: t must lie strictly between 0 and 1", {"finger": finger})
        a, b = feat.vertices[feat.edges[e]]
        return a + t * (b - a), feat.fid(EDGE, e)
    f = _index(spec["face"], feat.n_faces, "face", finger)
    bary = np.asarray(spec.get("barycentric", (1 / 3, 1 / 3, 1 / 3)), dtype=float).reshape(-1)
    if bary.shape != (3,) or np.any(bary <= 0) or abs(bary.sum() - 1.0) > TOL.mesh_angle:
        raise GraspError(
            "bad_grasp", f"finger {finger}: barycentric must be three positive weights summing to 1", {"finger": finger}
        )
    return bary @ feat.vertices[feat.faces[f]], feat.fid(FACE, f)


def place_grasp(space: ContactSpace3D, grasp: Mapping[str, Any]) -> Placement3D:
    """Resolve ``{"finger1": spec, "finger2": spec, "snap_tolerance": s}`` on the mesh.

    Raises
    ------
    GraspError
        Unknown feature, bad spec, or a point farther from the surface than
        the snapping tolerance (default ``TOL.snap_length(scale)``).
    """
    if not isinstance(grasp, Mapping) or "finger1" not in grasp or "finger2" not in grasp:
        raise GraspError("bad_grasp", "a grasp needs 'finger1' and 'finger2'")
    snap = grasp.get("snap_tolerance")
    snap = TOL.snap_length(space.feat.scale) if snap is None else float(snap)
    p1, f1 = _finger(space, grasp["finger1"], 1, snap)
    p2, f2 = _finger(space, grasp["finger2"], 2, snap)
    return Placement3D(np.stack([p1, p2]), (f1, f2))


def squeeze(graph: CagingGraph3D, placement: Placement3D, max_steps: int = 100000) -> tuple[int, list[int]]:
    """Close the fingers from a placement onto an immobilizing grasp (or an escape).

    Descends to a strictly lower neighbour while there is one. At a node
    with no lower neighbour it floods the plateau of tied nodes (parallel
    faces and edges make them common): a lower node found there continues
    the descent; otherwise the first immobilizing node of the plateau is the
    answer. Every step is an edge of the graph whose far end is not higher,
    so the opening never exceeds the start's.

    Returns
    -------
    node : int
        An immobilizing node, an escape node, or (when the fingers slide on
        a plateau without an immobilizing grasp) the plateau's first node.
    path : list of int
        Nodes stepped through, the start cell's minimum first.
    """
    space = graph.space
    node = space.cell_minimum(*placement.features)
    path = [node]
    for _ in range(max_steps):
        if graph.is_escape(node):
            break
        level = graph.value(node)
        best, best_val = node, level - space.eps
        for nb in graph.neighbours(node):
            v = graph.value(nb)
            if v < best_val:
                best, best_val = nb, v
        if best == node:
            best = _plateau_exit(graph, node, level, max_steps)
            if best == node:
                break
        node = best
        path.append(node)
    return node, path


def _plateau_exit(graph: CagingGraph3D, start: int, level: float, limit: int) -> int:
    """A lower node reachable on the plateau of ``start``, else its first immobilizing node, else ``start``."""
    eps = graph.space.eps
    if graph.is_immobilizing(start):
        return start
    seen = {start}
    queue = [start]
    found = start
    for node in queue:
        if len(seen) > limit:
            break
        for nb in graph.neighbours(node):
            if nb in seen:
                continue
            v = graph.value(nb)
            if v < level - eps:
                return nb
            if v <= level + eps:
                seen.add(nb)
                queue.append(nb)
                if found == start and graph.is_immobilizing(nb):
                    found = nb
    return found
