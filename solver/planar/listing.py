"""Whole-polygon listings: every immobilizing grasp, every critical point."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..polygon import Polygon
from .classify import classify_nodes, feasibility, ray_slopes
from .fields import distance_field
from .mergetree import MergeTree, build_merge_tree
from .minima import local_minima
from .report import node_grasp

__all__ = ["immobilizing_grasps", "critical_points"]


def immobilizing_grasps(poly: Polygon, tree: MergeTree | None = None) -> list[dict[str, Any]]:
    """Every squeezing immobilizing grasp with its punctures and escape opening.

    Parameters
    ----------
    poly : Polygon
    tree : MergeTree, optional
        A tree already built for ``poly`` (otherwise one is built).

    Returns
    -------
    list of dict
        ``CriticalGrasp2D`` dicts, sorted by opening.
    """
    tree = tree or build_merge_tree(poly)
    return tree.immobilizing_grasps()


def critical_points(poly: Polygon, tree: MergeTree | None = None) -> list[dict[str, Any]]:
    """Every critical point of ``d`` off the diagonal, classified.

    Each unordered finger pair is listed once (``s1 < s2``).

    Returns
    -------
    list of dict
        ``CriticalGrasp2D`` dicts: minima (immobilizing or not), saddles and
        maxima, sorted by opening.
    """
    tree = tree or build_merge_tree(poly)
    space = tree.space
    n, nn = poly.n, poly.n * poly.n
    field = distance_field(poly)
    ids = np.concatenate([
        np.arange(nn, dtype=np.int64),
        nn + np.flatnonzero(np.isfinite(field.ve).ravel()),
        2 * nn + np.flatnonzero(np.isfinite(field.ve.T).ravel()),
    ])
    kind, rest = np.divmod(ids, nn)
    i, j = np.divmod(rest, n)
    pts = np.array([space.points(int(v)) for v in ids]).reshape(-1, 4)
    s = np.array([space.params(int(v)) for v in ids]).reshape(-1, 2)
    d = np.hypot(pts[:, 0] - pts[:, 2], pts[:, 1] - pts[:, 3])
    keep = (d > poly.eps) & (s[:, 0] < s[:, 1])
    ids, kind, i, j, pts = ids[keep], kind[keep], i[keep], j[keep], pts[keep]
    labels = classify_nodes(poly, ray_slopes(poly, kind, i, j, pts[:, :2], pts[:, 2:]))
    minima = set(local_minima(field, poly.eps).tolist())
    strict = set(tree.immobilizing_nodes().tolist())
    out = []
    for v, label in zip(ids.tolist(), labels.tolist()):
        if v in minima:
            label = "minimum"
        if label == "regular":
            continue
        g = node_grasp(space, v)
        feasible, squeezing = feasibility(space, v)
        g.update(critical=label, feasible=feasible, squeezing=squeezing, immobilizing=v in strict)
        out.append(g)
    out.sort(key=lambda g: (g["opening"], g["finger1"]["s"], g["finger2"]["s"]))
    return out
