"""Caging sets of a mesh around one grasp: the lazy search of Algorithm 2.1 in 4D.

The search and the reading of its closed list are the dimension-free ones of
:mod:`solver.search`; this module only supplies the graph and turns the
closed list into the ``Cage3DResult`` shape.

Examples
--------
A slab with a conical dimple in each face: fingers in the two dimples are
caged until the opening reaches the slab's thickness.

>>> from solver.spatial.mesh import load_mesh
>>> from solver.spatial.synthetic import dimpled_slab
>>> mesh, _ = load_mesh(dimpled_slab(6.0, 1.0, 0.3, 1.0))
>>> res = cage3d(mesh, {"finger1": {"point": (0.1, 0, 0.23)}, "finger2": {"point": (0, 0.1, -0.23)}},
...              trace=False)
>>> res.caged, res.squeezed, round(res.immobilizing_grasp["opening"], 9), round(res.escape_opening, 9)
(True, True, 0.4, 1.0)
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import trimesh

from ..result import CageAnswer, judge_start
from ..search import Interpretation, best_first, interpret
from .contact import ContactSpace3D
from .graph import CagingGraph3D
from .grasp import place_grasp, squeeze
from .report import node_grasp, placement_grasp
from .tunnels import AUTO_TABLE_MAX_FACES, TunnelTable, table_for, wants_table

__all__ = ["Cage3DResult", "cage3d", "caging_graph", "grasp_escape"]


@dataclass
class Cage3DResult(CageAnswer):
    """Answer of a caging query; :meth:`to_dict` has the ``schemas.cage3d.Cage3DResult`` shape."""

    mesh: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)


def _classified(graph: CagingGraph3D, node: int) -> dict[str, Any]:
    g = node_grasp(graph.space, node)
    c = graph.classify(node)
    g["critical"] = {"type": c["type"], "m1": c["m1"], "m2": c["m2"]}
    return g


def _trace(graph: CagingGraph3D, closed, interp: Interpretation) -> list[dict[str, Any]]:
    roles = ["explored"] * len(closed.nodes)
    for i in interp.immobilizing:
        roles[i] = "immobilizing"
    for p in interp.punctures:
        roles[p.saddle] = "puncture"
    roles[0] = "start"
    if interp.escape_index is not None:
        roles[interp.escape_index] = "escape"
    sp = graph.space
    out = []
    for node, d, role in zip(closed.nodes, closed.values, roles):
        p1, p2 = sp.points(node)
        out.append(
            {
                "finger1": tuple(map(float, p1)),
                "finger2": tuple(map(float, p2)),
                "opening": float(d),
                "role": role,
                "node_type": sp.node_type(node),
            }
        )
    return out


def caging_graph(
    space: ContactSpace3D,
    *,
    tunnels: bool = True,
    complete_tunnels: bool | None = None,
    tunnel_table: TunnelTable | None = None,
    table_option: str = "complete_tunnels=true",
) -> tuple[CagingGraph3D, str, list[str]]:
    """The lazy caging graph a query searches, with or without the mesh's tunnel table.

    Parameters are those of :func:`cage3d`.

    Returns
    -------
    graph : CagingGraph3D
    mode : {"complete", "forward", "off"}
        The tunnel edges the graph follows (``stats.tunnels``).
    notes : list of str
        Says so when the table was skipped for the mesh's size.
    """
    notes: list[str] = []
    complete = tunnels and wants_table(space.feat.n_faces, complete_tunnels)
    if tunnels and not complete and complete_tunnels is None:
        notes.append(
            f"tunnel edges were generated forward only (the mesh has more than {AUTO_TABLE_MAX_FACES} "
            f"faces); {table_option} builds the mesh's tunnel table, which may find a lower way out"
        )
    reverse = None
    if complete:
        if tunnel_table is None:
            tunnel_table = table_for(space)
        reverse = tunnel_table.reverse()
    graph = CagingGraph3D(space, tunnels=tunnels, reverse_tunnels=reverse)
    return graph, ("complete" if complete else ("forward" if tunnels else "off")), notes


def grasp_escape(graph: CagingGraph3D, node: int, max_nodes: int | None = None) -> tuple[float | None, bool, int]:
    """Escape opening of one immobilizing node, and whether it is a squeezing cage.

    The same search and reading as :func:`cage3d` (a puncture at the grasp's
    own opening is a plateau sliding away, not a cage).

    Returns
    -------
    escape_opening : float or None
        None when the search stopped at ``max_nodes`` without an escape.
    caged : bool
    explored : int
        Nodes the search closed.
    """
    closed = best_first(graph, node, max_nodes=max_nodes)
    if not closed.escaped:
        return None, False, len(closed.nodes)
    interp = interpret(closed, graph, graph.space.eps)
    assert interp.escape_opening is not None  # the search escaped, so it has one
    d0 = graph.space.value(node)
    caged = any(p.level > d0 + graph.space.eps for p in interp.punctures)
    return float(interp.escape_opening), caged, len(closed.nodes)


def cage3d(
    mesh: trimesh.Trimesh,
    grasp: Mapping[str, Any],
    *,
    tunnels: bool = True,
    trace: bool = True,
    space: ContactSpace3D | None = None,
    max_nodes: int | None = None,
    mesh_report: dict[str, Any] | None = None,
    complete_tunnels: bool | None = None,
    tunnel_table: TunnelTable | None = None,
    table_option: str = "complete_tunnels=true",
) -> Cage3DResult:
    """Caging sets of a mesh around a target grasp, by lazy best-first search.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Accepted by :func:`solver.spatial.mesh.load_mesh`.
    grasp : mapping
        ``{"finger1": spec, "finger2": spec}``; each spec one of ``point``,
        ``vertex``, ``edge`` (+ ``t``), ``face`` (+ ``barycentric``); optional
        ``snap_tolerance``.
    tunnels : bool, optional
        Tunnel edges at local minima (off only to show they are needed).
    trace : bool, optional
        Include the closed list.
    space : ContactSpace3D, optional
        Reuse cached polychoron minima across queries on one mesh.
    max_nodes : int, optional
        Stop after closing this many nodes (then ``escape_opening`` is None
        and a note says so).
    mesh_report : dict, optional
        Echoed as the result's ``mesh``.
    complete_tunnels : bool, optional
        Use all tunnel edges of the mesh (its tunnel table, built on the
        first query and kept on ``space``), so that the search may also
        cross a tunnel from its low end. False: tunnels are only generated
        forward, from the nodes the search expands (as in the thesis; a
        large mesh's first query is faster, and a way out may be missed).
        Default: the table up to :data:`~solver.spatial.tunnels.AUTO_TABLE_MAX_FACES`
        faces, forward above (a note says so).
    tunnel_table : TunnelTable, optional
        The mesh's table when it is cached elsewhere (the service).
    table_option : str, optional
        How the caller asks for the table, named in the forward-tunnel note
        (the CLI says ``--tunnel-table``).

    Returns
    -------
    Cage3DResult
    """
    t0 = time.perf_counter()
    space = space or ContactSpace3D(mesh)
    graph, mode, notes = caging_graph(
        space, tunnels=tunnels, complete_tunnels=complete_tunnels, tunnel_table=tunnel_table, table_option=table_option
    )
    placement = place_grasp(space, grasp)
    start = placement_grasp(space, placement)
    node, path = squeeze(graph, placement)
    squeezed = len(path) > 1 or abs(space.value(node) - start["opening"]) > space.eps

    def stats(explored: int) -> dict[str, Any]:
        return {
            "nodes_explored": explored,
            "nodes_total": None,
            "tunnel_edges": graph.tunnel_edges,
            "polychora_evaluated": space.polychora_evaluated,
            "elapsed_s": time.perf_counter() - t0,
            "method": "search",
            "tunnels": mode,
        }

    if space.is_escape(node) or not graph.is_immobilizing(node):
        notes.append(
            "squeezing from this placement lets the fingers meet or slide apart: the object is not caged there"
        )
        return Cage3DResult(
            False,
            start,
            squeezed,
            None,
            None,
            node_grasp(space, node) if space.is_escape(node) else None,
            [],
            [],
            stats(len(path)),
            mesh=mesh_report,
            notes=notes,
        )
    if squeezed:
        notes.append("the start is not an immobilizing grasp; it was squeezed onto the one it closes to")
    closed = best_first(graph, node, max_nodes=max_nodes)
    interp = interpret(closed, graph, space.eps)
    d0 = space.value(node)
    sets = [
        {
            "kind": "intermediate",
            "max_opening": float(p.level),
            "puncture": _classified(graph, closed.nodes[p.saddle]),
            "grasps": [_classified(graph, closed.nodes[i]) for i in interp.grasps_before(p.descent)],
        }
        for p in interp.punctures
        if p.level > d0 + space.eps  # a "puncture" at the grasp's own opening is a plateau sliding away
    ]
    if sets:
        sets[0]["kind"] = "initial"
        sets[-1]["kind"] = "maximal"
    escaped = interp.escape_index is not None
    if not escaped:
        notes.append(f"the search stopped after {len(closed.nodes)} nodes without reaching an escape")
    grasp_caged = escaped and bool(sets)
    if escaped and not sets:
        notes.append("the escape opening equals the grasp's own opening: no squeezing cage holds here")
    escape_opening = interp.escape_opening if escaped else None
    caged, caged_below, note = judge_start(start["opening"], grasp_caged, escape_opening, space.eps)
    if note:
        notes.append(note)
    return Cage3DResult(
        caged=caged,
        grasp_caged=grasp_caged,
        caged_below=caged_below,
        start=start,
        squeezed=squeezed,
        immobilizing_grasp=_classified(graph, node),
        escape_opening=escape_opening,
        escape_point=None if interp.escape_index is None else node_grasp(space, closed.nodes[interp.escape_index]),
        caging_sets=sets,
        trace=_trace(graph, closed, interp) if trace else [],
        stats=stats(len(closed.nodes)),
        mesh=mesh_report,
        notes=notes,
    )
