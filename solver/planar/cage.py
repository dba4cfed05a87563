"""Caging sets around one grasp: the lazy search of Algorithm 2.1.

Examples
--------
>>> from solver.polygon import normalize_polygon
>>> u = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
>>> poly, _ = normalize_polygon(u)
>>> res = cage2d(poly, {"finger1": {"point": (1.5, 1)}, "finger2": {"point": (1.5, 0)}})
>>> res.caged, res.squeezed, res.immobilizing_grasp["opening"], round(res.escape_opening, 6)
(True, True, 1.0, 1.414214)
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..polygon import NormalizationReport, Polygon
from ..result import CageAnswer, judge_start
from ..search import Interpretation, best_first, interpret
from .contact import ContactSpace
from .extent import caging_extent
from .graph import CagingGraph2D
from .grasp import place_grasp, squeeze
from .minima import MinimaTable, table_for
from .report import holes_ignored_notes, node_grasp, placement_grasp, polygon_report

__all__ = ["CageResult", "cage2d", "caging_sets_from"]


@dataclass
class CageResult(CageAnswer):
    """Answer of a planar caging query; :meth:`to_dict` has the ``Cage2DResult`` shape."""

    polygon: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)


def caging_sets_from(
    space: ContactSpace,
    levels: list[float],
    saddles: list[int],
    grasps: list[list[int]],
    rectangles: list[np.ndarray],
) -> list[dict[str, Any]]:
    """``CagingSet`` dicts from punctures (shared by the search and the merge tree).

    Parameters
    ----------
    levels : list of float
        Opening limit of each set, increasing.
    saddles : list of int
        Puncture node of each set.
    grasps : list of list of int
        Immobilizing nodes contained in each set.
    rectangles : list of (k, 2) int
        Distinct rectangles met by each set (for its extent).
    """
    out = []
    last = len(levels) - 1
    for k, (level, saddle) in enumerate(zip(levels, saddles)):
        kind = "maximal" if k == last else ("initial" if k == 0 else "intermediate")
        out.append(
            {
                "kind": kind,
                "max_opening": float(level),
                "puncture": node_grasp(space, saddle),
                "grasps": [node_grasp(space, g) for g in grasps[k]],
                "extent": caging_extent(space.polygon, rectangles[k], level),
            }
        )
    return out


def _trace(space: ContactSpace, closed, interp: Interpretation) -> list[dict[str, Any]]:
    roles = ["explored"] * len(closed.nodes)
    for i in interp.immobilizing:
        roles[i] = "immobilizing"
    for p in interp.punctures:
        roles[p.saddle] = "puncture"
    roles[0] = "start"
    if interp.escape_index is not None:
        roles[interp.escape_index] = "escape"
    out = []
    for node, d, role in zip(closed.nodes, closed.values, roles):
        g = node_grasp(space, node)
        out.append(
            {
                "finger1": g["finger1"]["point"],
                "finger2": g["finger2"]["point"],
                "s1": g["finger1"]["s"],
                "s2": g["finger2"]["s"],
                "opening": float(d),
                "role": role,
                "node_type": g["node_type"],
            }
        )
    return out


def _rectangles_per_set(space: ContactSpace, closed, interp: Interpretation) -> list[np.ndarray]:
    """Rectangles ``(k, 2)`` met by each caging set.

    A rectangle meets the set bounded by a puncture exactly when its minimum
    node was closed before the puncture's descent, below the set's level.
    """
    position = {node: k for k, node in enumerate(closed.nodes)}
    idx, keys = [], []
    for key, m in space.touched_rectangles():
        k = position.get(m)
        if k is not None:
            idx.append(k)
            keys.append(key)
    idx_arr = np.array(idx, dtype=np.int64)
    val_arr = np.array(closed.values)[idx_arr] if idx else np.zeros(0)
    ab = np.stack(np.divmod(np.array(keys, dtype=np.int64), space.n), axis=1).reshape(-1, 2)
    return [ab[(idx_arr < p.descent) & (val_arr < p.level - space.eps)] for p in interp.punctures]


def cage2d(
    poly: Polygon,
    grasp: Mapping[str, Any],
    *,
    tunnels: bool = True,
    trace: bool = True,
    report: NormalizationReport | None = None,
    space: ContactSpace | None = None,
    table: MinimaTable | None = None,
) -> CageResult:
    """Caging sets of a polygon around a target grasp, by lazy best-first search.

    Parameters
    ----------
    poly : Polygon
        A normalised polygon.
    grasp : mapping
        ``{"finger1": {...}, "finger2": {...}}``; each finger one of
        ``point``, ``s``, ``vertex``, ``edge`` (see :func:`place_grasp`).
    tunnels : bool, optional
        Use tunnel edges (turning them off gives wrong answers on objects with
        handle-like features; it exists to show that).
    trace : bool, optional
        Include the closed list in the result.
    report : NormalizationReport, optional
        Echoed in the result's ``polygon`` field.
    space : ContactSpace, optional
        Reuse a contact space (and its cached rectangle minima).
    table : MinimaTable, optional
        The polygon's local minima and tunnel edges (a per-object
        precomputation, O(n^2) vectorised). When not given it is built once
        and kept on ``space``, so passing the same space again reuses it.

    Returns
    -------
    CageResult
    """
    t0 = time.perf_counter()
    space = space or ContactSpace(poly)
    table = table if table is not None else table_for(space)
    graph = CagingGraph2D(space, table, tunnels=tunnels)
    placement = place_grasp(space, grasp)
    start = placement_grasp(space, placement)
    node, path = squeeze(graph, placement)
    squeezed = placement.node != node
    notes = holes_ignored_notes(report)
    poly_out = polygon_report(poly, report)
    if space.is_escape(node) or not graph.is_immobilizing(node):
        notes.append("squeezing from this placement lets the fingers meet: the object is not caged there")
        return CageResult(
            caged=False,
            start=start,
            squeezed=squeezed,
            immobilizing_grasp=None,
            escape_opening=None,
            escape_point=node_grasp(space, node) if space.is_escape(node) else None,
            caging_sets=[],
            trace=[],
            stats={
                "nodes_explored": len(path),
                "nodes_total": table.nodes_total,
                "tunnel_edges": graph.tunnel_edges,
                "elapsed_s": time.perf_counter() - t0,
                "method": "search",
            },
            polygon=poly_out,
            notes=notes,
        )
    if squeezed:
        notes.append("the start is not an immobilizing grasp; it was squeezed onto the one it closes to")

    closed = best_first(graph, node)
    interp = interpret(closed, graph, space.eps)
    levels = [p.level for p in interp.punctures]
    saddles = [closed.nodes[p.saddle] for p in interp.punctures]
    grasps = [[closed.nodes[i] for i in interp.grasps_before(p.descent)] for p in interp.punctures]
    rects = _rectangles_per_set(space, closed, interp)
    sets = caging_sets_from(space, levels, saddles, grasps, rects)
    escaped = interp.escape_index is not None
    grasp_caged = escaped and bool(sets)
    caged, caged_below, note = judge_start(start["opening"], grasp_caged, interp.escape_opening, space.eps)
    if note:
        notes.append(note)
    return CageResult(
        caged=caged,
        grasp_caged=grasp_caged,
        caged_below=caged_below,
        start=start,
        squeezed=squeezed,
        immobilizing_grasp=node_grasp(space, node),
        escape_opening=interp.escape_opening,
        escape_point=None if interp.escape_index is None else node_grasp(space, closed.nodes[interp.escape_index]),
        caging_sets=sets,
        trace=_trace(space, closed, interp) if trace else [],
        stats={
            "nodes_explored": len(closed.nodes),
            "nodes_total": table.nodes_total,
            "tunnel_edges": graph.tunnel_edges,
            "elapsed_s": time.perf_counter() - t0,
            "method": "search",
        },
        polygon=poly_out,
        notes=notes,
    )
