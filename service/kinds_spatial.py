"""Job kinds ``cage3d`` and ``grasps3d``: two-finger caging of a closed triangle mesh (thesis chapter 3).

The object is the canonical mesh of :func:`service.hashing.canonical_mesh`.
What the solver derives from the object alone — the validated, merged mesh
it works on, and its tunnel table (unless ``options.complete_tunnels`` is off) — is
cached under the object's hash (``.npz`` arrays, no pickle), so the second
question about the same mesh rebuilds neither. The lazy search itself is
per grasp and is not cached.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from schemas.cage3d import Cage3DJobRequest, Cage3DResult, Grasps3DJobRequest, Grasps3DResult
from solver import SOLVER_VERSION

from .cache import dumps_arrays, key, loads_arrays
from .kinds import JobKind, RunContext, check_feature_indices, grasp_spec, register

__all__ = ["mesh_key", "tunnels_key", "mesh_for", "tunnels_for", "run_cage3d", "run_grasps3d"]


def mesh_key(object_id: str) -> str:
    """Cache key of an object's validated mesh."""
    return key("mesh3d", SOLVER_VERSION, object_id)


def tunnels_key(object_id: str) -> str:
    """Cache key of an object's tunnel table."""
    return key("tunnels3d", SOLVER_VERSION, object_id)


def tunnels_for(ctx: RunContext, space: Any) -> Any:
    """The mesh's tunnel table: from the cache, or built and cached."""
    from solver.spatial.tunnels import TunnelTable, build_tunnel_table

    data = ctx.cache.get(tunnels_key(ctx.object_id))
    if data is not None:
        ctx.hit("tunnels3d")
        return TunnelTable.from_arrays(loads_arrays(data))
    ctx.miss("tunnels3d")
    table = build_tunnel_table(space)
    ctx.cache.put(tunnels_key(ctx.object_id), dumps_arrays(table.to_arrays()))
    return table


def mesh_for(ctx: RunContext, geometry: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """The validated mesh and its load report: from the cache, or loaded and cached."""
    import trimesh

    from solver.spatial.mesh import load_mesh

    data = ctx.cache.get(mesh_key(ctx.object_id))
    if data is not None:
        ctx.hit("mesh3d")
        arrays = loads_arrays(data)
        mesh = trimesh.Trimesh(arrays["vertices"], arrays["faces"], process=False)
        return mesh, {
            "changes": [],
            "bodies": int(arrays["bodies"]),
            "source_vertices": len(mesh.vertices),
            "source_faces": len(mesh.faces),
        }
    ctx.miss("mesh3d")
    mesh, report = load_mesh({"vertices": geometry["vertices"], "faces": geometry["faces"]})
    ctx.cache.put(
        mesh_key(ctx.object_id),
        dumps_arrays(
            {
                "vertices": np.asarray(mesh.vertices, dtype=np.float64),
                "faces": np.asarray(mesh.faces, dtype=np.int64),
                "bodies": np.array(report.bodies),
            }
        ),
    )
    return mesh, report.to_dict()


def run_cage3d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Caging sets around one grasp (see :class:`schemas.cage3d.Cage3DJobRequest`)."""
    from solver.spatial.cage import cage3d
    from solver.spatial.contact import ContactSpace3D
    from solver.spatial.tunnels import wants_table

    mesh, report = mesh_for(ctx, geometry)
    space = ContactSpace3D(mesh)
    ctx.progress(0.1)
    options = request.get("options") or {}
    wanted = options.get("complete_tunnels")
    table = None
    if bool(options.get("tunnels", True)) and wants_table(len(mesh.faces), wanted):
        table = tunnels_for(ctx, space)
    ctx.progress(0.5)
    res = cage3d(
        mesh,
        grasp_spec(request["grasp"]),
        tunnels=bool(options.get("tunnels", True)),
        trace=bool(options.get("trace", True)),
        max_nodes=options.get("max_nodes"),
        mesh_report=report,
        space=space,
        complete_tunnels=wanted,
        tunnel_table=table,
    )
    ctx.progress(1.0)
    return res.to_dict()


def mesh_feature_counts(geometry: dict[str, Any]) -> dict[str, int]:
    """Vertices, edges and faces of a canonical (closed, merged) mesh, numbered as the solver numbers them."""
    faces = np.asarray(geometry["faces"], dtype=np.int64)
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    return {"vertex": len(geometry["vertices"]), "edge": len(np.unique(edges, axis=0)), "face": len(faces)}


def check_cage3d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: the grasp's vertex, edge and face indices exist on the mesh."""
    check_feature_indices(request["grasp"], mesh_feature_counts(geometry))


def run_grasps3d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Immobilizing grasps with escape openings (see :class:`schemas.cage3d.Grasps3DJobRequest`)."""
    from solver.spatial.contact import ContactSpace3D
    from solver.spatial.listing import list_grasps
    from solver.spatial.tunnels import wants_table

    mesh, report = mesh_for(ctx, geometry)
    space = ContactSpace3D(mesh)
    ctx.progress(0.1)
    options = request.get("options") or {}
    wanted = options.get("complete_tunnels")
    searching = bool(request.get("escapes", True)) or bool(request.get("caging_only", False))
    table = tunnels_for(ctx, space) if searching and wants_table(len(mesh.faces), wanted) else None
    ctx.progress(0.4)
    out = list_grasps(
        space,
        near=request.get("near"),
        radius=request.get("radius"),
        escapes=bool(request.get("escapes", True)),
        caging_only=bool(request.get("caging_only", False)),
        complete_tunnels=wanted,
        tunnel_table=table,
        max_nodes=options.get("max_nodes"),
    )
    out["mesh"] = report
    ctx.progress(1.0)
    return out


register(
    JobKind(
        name="grasps3d",
        request_model=Grasps3DJobRequest,
        result_model=Grasps3DResult,
        object_kind="mesh",
        run=run_grasps3d,
        summary="Immobilizing two-finger grasps of a closed triangle mesh (all, or with a finger near a point), "
        "each with its escape opening and whether it cages",
    )
)
register(
    JobKind(
        name="cage3d",
        request_model=Cage3DJobRequest,
        result_model=Cage3DResult,
        object_kind="mesh",
        run=run_cage3d,
        summary="Two-finger caging sets, punctures and escape opening of a closed triangle mesh around a grasp",
        check=check_cage3d,
    )
)
