"""Whole-polygon listings: every immobilizing grasp, every critical point."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..polygon import Polygon
from .classify import classify_nodes, feasibility, ray_slopes
from .contact import EV, VE, node_geometry
from .fields import distance_field
from .mergetree import MergeTree, build_merge_tree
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
    nn = poly.n * poly.n
    field = distance_field(poly)
    ids = np.concatenate(
        [
            np.arange(nn, dtype=np.int64),
            nn + np.flatnonzero(np.isfinite(field.ve).ravel()),
            2 * nn + np.flatnonzero(np.isfinite(field.ev).ravel()),
        ]
    )
    del field
    kind, i, j, p1, p2 = node_geometry(space, ids)
    s1 = poly.arc[i] + np.where(kind == EV, np.einsum("ij,ij->i", p1 - poly.vertices[i], poly.tangents[i]), 0.0)
    s2 = poly.arc[j] + np.where(kind == VE, np.einsum("ij,ij->i", p2 - poly.vertices[j], poly.tangents[j]), 0.0)
    keep = (np.linalg.norm(p1 - p2, axis=1) > poly.eps) & (s1 < s2)
    ids, kind, i, j, p1, p2 = ids[keep], kind[keep], i[keep], j[keep], p1[keep], p2[keep]
    labels = classify_nodes(poly, ray_slopes(poly, kind, i, j, p1, p2))
    labels[np.isin(ids, tree.table.minima)] = "minimum"
    crit = labels != "regular"
    ids, labels = ids[crit], labels[crit]
    feasible, squeezing = feasibility(space, ids)
    strict = np.isin(ids, tree.immobilizing_nodes())
    out = []
    for v, label, fe, sq, im in zip(
        ids.tolist(), labels.tolist(), feasible.tolist(), squeezing.tolist(), strict.tolist()
    ):
        g = node_grasp(space, v)
        g.update(critical=label, feasible=fe, squeezing=sq, immobilizing=im)
        out.append(g)
    out.sort(key=lambda g: (g["opening"], g["finger1"]["s"], g["finger2"]["s"]))
    return out
