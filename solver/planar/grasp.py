"""Target grasps: from a client's finger specification to a node of the graph.

A finger is given as a point (snapped onto the boundary within a tolerance),
an arc-length value ``s``, a vertex index or an edge index. An edge leaves the
position along the edge free; it is chosen to minimise the opening, which is
what closing fingers would do (two edges: the rectangle's minimum).

A placement that is not an immobilizing grasp is *squeezed*: it moves along a
path of non-increasing opening (to a rectangle minimum, down the star edges,
through tunnel edges) until it reaches an immobilizing grasp or an escape.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import GraspError
from .contact import EV, VE, VV, ContactSpace
from .graph import CagingGraph2D

__all__ = ["Placement", "place_grasp", "squeeze"]


@dataclass(frozen=True)
class Placement:
    """Two fingers on the boundary.

    Attributes
    ----------
    s1, s2 : float
        Arc-length parameters.
    features : tuple
        ``(("vertex"|"edge", index), ...)`` per finger.
    node : int or None
        The graph node at this placement, if it is one.
    """

    s1: float
    s2: float
    features: tuple[tuple[str, int], tuple[str, int]]
    node: int | None


def _check_index(value: Any, n: int, what: str, finger: int) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or not 0 <= int(value) < n:
        raise GraspError(
            "bad_feature_index",
            f"finger {finger}: {what} {value!r} does not exist (the normalised polygon has {n})",
            {"finger": finger, what: value},
        )
    return int(value)


def _feature_at(space: ContactSpace, s: float) -> tuple[tuple[str, int], float]:
    """Feature holding boundary parameter ``s`` and the distance along its edge."""
    poly = space.polygon
    s = float(np.mod(s, poly.perimeter))
    e = int(np.clip(np.searchsorted(poly.arc, s, side="right") - 1, 0, poly.n - 1))
    t = s - poly.arc[e]
    if t <= space.eps:
        return ("vertex", e), 0.0
    if poly.edge_lengths[e] - t <= space.eps:
        return ("vertex", (e + 1) % poly.n), 0.0
    return ("edge", e), t


def _locate(space: ContactSpace, s1: float, s2: float) -> Placement:
    (f1, t1), (f2, t2) = _feature_at(space, s1), _feature_at(space, s2)
    poly = space.polygon
    s1 = poly.arc[f1[1]] + t1
    s2 = poly.arc[f2[1]] + t2
    node = None
    if f1[0] == "vertex" and f2[0] == "vertex":
        node = space.node(VV, f1[1], f2[1])
    elif f1[0] == "vertex" and f2[0] == "edge":
        foot = space.foot(f1[1], f2[1])
        if foot is not None and abs(foot - t2) <= space.eps:
            node = space.node(VE, f1[1], f2[1])
    elif f1[0] == "edge" and f2[0] == "vertex":
        foot = space.foot(f2[1], f1[1])
        if foot is not None and abs(foot - t1) <= space.eps:
            node = space.node(EV, f1[1], f2[1])
    return Placement(float(s1), float(s2), (f1, f2), node)


def _nearest_on_edge(space: ContactSpace, edge: int, point: np.ndarray) -> float:
    """Arc-length of the point of ``edge`` nearest to ``point``."""
    poly = space.polygon
    t = float(np.clip((point - poly.vertices[edge]) @ poly.tangents[edge], 0.0, poly.edge_lengths[edge]))
    return float(poly.arc[edge] + t)


def place_grasp(space: ContactSpace, spec: Mapping[str, Any], snap_tolerance: float | None = None) -> Placement:
    """Turn a grasp specification into a placement on the boundary.

    Parameters
    ----------
    space : ContactSpace
    spec : mapping
        ``{"finger1": {...}, "finger2": {...}}``, each finger with exactly one
        of ``point`` (x, y), ``s``, ``vertex`` or ``edge``; optional
        ``snap_tolerance`` (object units).
    snap_tolerance : float, optional
        Overrides the spec's; default ``TOL.snap`` times the object's size.

    Raises
    ------
    GraspError
        ``bad_grasp`` (malformed), ``grasp_off_boundary`` (a point farther than
        the snapping tolerance, with the distance), ``bad_feature_index``.
    """
    poly = space.polygon
    fingers = []
    for k in (1, 2):
        f = spec.get(f"finger{k}") if isinstance(spec, Mapping) else None
        if not isinstance(f, Mapping):
            raise GraspError("bad_grasp", f"finger{k} is missing or not an object", {"finger": k})
        given = [key for key in ("point", "s", "vertex", "edge") if f.get(key) is not None]
        if len(given) != 1:
            raise GraspError(
                "bad_grasp",
                f"finger{k}: give exactly one of point, s, vertex, edge (got {given or 'none'})",
                {"finger": k},
            )
        fingers.append((given[0], f[given[0]]))
    tol = snap_tolerance if snap_tolerance is not None else spec.get("snap_tolerance")
    tol = float(tol) if tol is not None else poly.tol.snap_length(poly.scale)

    s = [0.0, 0.0]  # each finger's arc length, set below (an edge finger's from the other finger)
    for k, (kind, value) in enumerate(fingers):
        if kind == "point":
            try:
                pt = np.asarray(value, dtype=np.float64).reshape(2)
            except (TypeError, ValueError):
                raise GraspError("bad_grasp", f"finger{k + 1}: point must be [x, y]", {"finger": k + 1}) from None
            if not np.isfinite(pt).all():
                raise GraspError("bad_grasp", f"finger{k + 1}: point is not finite", {"finger": k + 1})
            proj, dist, _ = poly.project(pt[None, :])
            if dist[0] > tol:
                raise GraspError(
                    "grasp_off_boundary",
                    f"finger{k + 1} at {pt.tolist()} is {dist[0]:.6g} from the boundary, farther than the snapping tolerance {tol:.6g}",
                    {"finger": k + 1, "distance": float(dist[0]), "snap_tolerance": tol},
                )
            s[k] = float(proj[0])
        elif kind == "s":
            try:
                sv = float(value)
            except (TypeError, ValueError):
                raise GraspError("bad_grasp", f"finger{k + 1}: s must be a number", {"finger": k + 1}) from None
            if not math.isfinite(sv):
                raise GraspError("bad_grasp", f"finger{k + 1}: s is not finite", {"finger": k + 1})
            s[k] = float(np.mod(sv, poly.perimeter))
        elif kind == "vertex":
            s[k] = float(poly.arc[_check_index(value, poly.n, "vertex", k + 1)])

    edges = [(k, _check_index(v, poly.n, "edge", k + 1)) for k, (kind, v) in enumerate(fingers) if kind == "edge"]
    if len(edges) == 2:
        s1, s2 = space.params(space.rectangle_min(edges[0][1], edges[1][1]))
        return _locate(space, s1, s2)
    if len(edges) == 1:
        k, e = edges[0]
        other = poly.point_at(s[1 - k])
        s[k] = _nearest_on_edge(space, e, other)
    return _locate(space, s[0], s[1])


def squeeze(graph: CagingGraph2D, placement: Placement) -> tuple[int, list[int]]:
    """Close the fingers from a placement until an immobilizing grasp or an escape.

    Returns
    -------
    node : int
        The immobilizing grasp (or escape node) reached.
    path : list of int
        The nodes visited, in order, ending with ``node``.
    """
    sp = graph.space
    if placement.node is not None:
        node = placement.node
    else:
        rects = [(a, b) for a in _edges_of(sp, placement.features[0]) for b in _edges_of(sp, placement.features[1])]
        node = min((sp.rectangle_min(a, b) for a, b in rects), key=lambda v: (graph.value(v), v))
    path = [node]
    seen = {node}
    while not sp.is_escape(node):
        if sp.is_local_min(node):
            if graph.is_immobilizing(node):
                break
            nxt = graph.plateau_exit(node)
        else:
            nxt = min((sp.rectangle_min(a, b) for a, b in sp.rectangles(node)), key=lambda v: (graph.value(v), v))
        if nxt is None or nxt in seen:
            break
        node = nxt
        seen.add(node)
        path.append(node)
    return node, path


def _edges_of(space: ContactSpace, feature: tuple[str, int]) -> tuple[int, ...]:
    kind, k = feature
    return ((k - 1) % space.n, k) if kind == "vertex" else (k,)
