"""A listing of a mesh's immobilizing grasps that says which ones cage.

:func:`solver.spatial.grasps.immobilizing_grasps` finds the grasps; this
module adds to each its escape opening and whether it is a squeezing cage,
by the same search and reading as :func:`solver.spatial.cage.cage3d` (so a
``cage3d`` call on a listed grasp gives the same answer), sharing one caging
graph and contact space over the whole listing.

One search per listed grasp (``stats.searches``); the graph's polychoron
minima and tunnel edges are computed once and shared by all of them.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from .cage import caging_graph, grasp_escape
from .contact import ContactSpace3D
from .grasps import immobilizing_grasps

__all__ = ["list_grasps"]


def list_grasps(
    space: ContactSpace3D,
    near: Sequence[float] | None = None,
    radius: float | None = None,
    *,
    escapes: bool = True,
    caging_only: bool = False,
    complete_tunnels: bool | None = None,
    tunnel_table: Any = None,
    max_nodes: int | None = None,
    table_option: str = "complete_tunnels=true",
) -> dict[str, Any]:
    """Immobilizing grasps (all, or with a finger near a point), each with its escape opening.

    Parameters
    ----------
    space : ContactSpace3D
    near : (3,) float, optional
        Only grasps with a finger within ``radius`` of this point.
    radius : float, optional
        Default: 5 % of the mesh's size.
    escapes : bool, optional
        Search each grasp's escape opening (default). False lists the grasps
        only (``escape_opening`` and ``caged`` are null).
    caging_only : bool, optional
        Keep only the grasps that are squeezing cages (implies ``escapes``).
    complete_tunnels, tunnel_table, table_option
        As for :func:`solver.spatial.cage.cage3d`.
    max_nodes : int, optional
        Cap of each search; a grasp whose search stops there gets
        ``escape_opening`` null and ``caged`` null, and is dropped by
        ``caging_only``.

    Returns
    -------
    dict
        ``{"grasps": [...], "stats": {...}, "notes": [...]}`` (the
        ``schemas.cage3d.Grasps3DResult`` shape without ``mesh``).
    """
    t0 = time.perf_counter()
    out = immobilizing_grasps(space, near=near, radius=radius, with_keys=True)
    grasps = out["grasps"]
    keys = out["keys"]
    notes: list[str] = []
    stats = out["stats"]
    stats.update({"searches": 0, "nodes_explored": 0, "tunnels": "off"})
    for g in grasps:
        g["escape_opening"] = None
        g["caged"] = None
    if escapes or caging_only:
        graph, mode, notes = caging_graph(
            space, complete_tunnels=complete_tunnels, tunnel_table=tunnel_table, table_option=table_option
        )
        stats["tunnels"] = mode
        unknown = False
        for key, g in zip(keys, grasps):
            esc, caged, explored = grasp_escape(graph, key, max_nodes=max_nodes)
            stats["searches"] += 1
            stats["nodes_explored"] += explored
            g["escape_opening"], g["caged"] = esc, (caged if esc is not None else None)
            unknown |= esc is None
        if unknown:
            notes.append(f"some searches stopped after {max_nodes} nodes: their escape opening is unknown (null)")
    if caging_only:
        grasps = [g for g in grasps if g["caged"]]
    stats["elapsed_s"] = time.perf_counter() - t0
    return {"grasps": grasps, "stats": stats, "notes": notes}
