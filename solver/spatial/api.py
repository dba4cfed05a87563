"""``solve(request) -> dict``: the JSON-in, JSON-out entry point of the 3D solver.

Used by the CLI and the service's ``cage3d`` job kind. Requests:

``{"mesh": ..., "grasp": {...}}``
    Caging sets around one grasp (a ``Cage3DResult`` dict). ``mesh`` is a
    file path or ``{"vertices": (n, 3), "faces": (m, 3)}``; ``grasp`` as in
    :func:`solver.spatial.cage.cage3d`.
``{"mesh": ..., "operation": "grasps", "near": [x, y, z], "radius": r}``
    Immobilizing grasps (a ``Grasps3DResult`` dict); without ``near``, all
    of them (meshes up to :data:`solver.spatial.grasps.MAX_FACES_ALL` faces),
    each with its escape opening and whether it cages (``"escapes": false``
    skips the searches; ``"caging_only": true`` keeps the caging ones).

Optional keys: ``repair`` (bool), ``file_type``, ``options`` (``tunnels``,
``trace``, ``max_nodes``, ``complete_tunnels``: use the mesh's whole tunnel
table; default up to :data:`solver.spatial.tunnels.AUTO_TABLE_MAX_FACES`
faces). Bad input raises :class:`solver.errors.CagingError`.

Examples
--------
>>> from solver.spatial.synthetic import dimpled_slab
>>> slab = dimpled_slab(6.0, 1.0, 0.3, 1.0)
>>> out = solve({"mesh": {"vertices": slab.vertices.tolist(), "faces": slab.faces.tolist()},
...              "grasp": {"finger1": {"point": [0, 0, 0.2]}, "finger2": {"point": [0, 0, -0.2]}}})
>>> out["caged"], round(out["immobilizing_grasp"]["opening"], 9), round(out["escape_opening"], 9)
(True, 0.4, 1.0)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..errors import CagingError
from .cage import cage3d
from .contact import ContactSpace3D
from .listing import list_grasps
from .mesh import load_mesh
from .tunnels import wants_table

__all__ = ["solve"]


def solve(
    request: Mapping[str, Any],
    space: ContactSpace3D | None = None,
    *,
    tunnel_table: Any = None,
    table_source: Callable[[ContactSpace3D], Any] | None = None,
    table_option: str = "complete_tunnels=true",
) -> dict[str, Any]:
    """Answer one request (see the module docstring).

    Parameters
    ----------
    request : mapping
    space : ContactSpace3D, optional
        A contact space of the same mesh to reuse.
    tunnel_table : TunnelTable, optional
        The mesh's tunnel table when the caller keeps it (a cache).
    table_source : callable, optional
        ``table_source(space) -> TunnelTable``, called when the request uses
        the table and none was given (the CLI's per-user disk cache,
        :func:`solver.spatial.table_cache.cached_table`).
    table_option : str, optional
        How the caller asks for the table, named in the forward-tunnel note.

    Returns
    -------
    dict
        JSON-able; validates against ``schemas.cage3d.Cage3DResult`` or
        ``schemas.cage3d.Grasps3DResult``.
    """
    if not isinstance(request, Mapping) or "mesh" not in request:
        raise CagingError("bad_request", "a request needs 'mesh'")
    mesh, report = load_mesh(
        request["mesh"], file_type=request.get("file_type"), repair=bool(request.get("repair", False))
    )
    space = space if space is not None else ContactSpace3D(mesh)
    operation = request.get("operation", "cage")
    options = dict(request.get("options") or {})
    searches = operation != "grasps" or bool(request.get("escapes", True)) or bool(request.get("caging_only"))
    if (
        tunnel_table is None
        and table_source is not None
        and searches
        and bool(options.get("tunnels", True))
        and wants_table(space.feat.n_faces, options.get("complete_tunnels"))
    ):
        tunnel_table = table_source(space)
    if operation == "grasps":
        out = list_grasps(
            space,
            near=request.get("near"),
            radius=request.get("radius"),
            escapes=bool(request.get("escapes", True)),
            caging_only=bool(request.get("caging_only", False)),
            complete_tunnels=options.get("complete_tunnels"),
            max_nodes=options.get("max_nodes"),
            table_option=table_option,
            tunnel_table=tunnel_table,
        )
        out["mesh"] = report.to_dict()
        return out
    if operation != "cage":
        raise CagingError("bad_request", f"unknown operation {operation!r} (use 'cage' or 'grasps')")
    if "grasp" not in request:
        raise CagingError("bad_request", "a cage request needs 'grasp'")
    res = cage3d(
        mesh,
        request["grasp"],
        tunnels=bool(options.get("tunnels", True)),
        trace=bool(options.get("trace", True)),
        max_nodes=options.get("max_nodes"),
        space=space,
        mesh_report=report.to_dict(),
        complete_tunnels=options.get("complete_tunnels"),
        tunnel_table=tunnel_table,
        table_option=table_option,
    )
    return res.to_dict()
