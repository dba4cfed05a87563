"""Job kind ``plan2d``: caging grasps ranked by robustness (`solver.plan`), from a polygon, a cloud or a mesh.

* A polygon object: planned on its canonical ring, with the object's cached merge tree (the
  same as ``cage2d``).
* A point cloud (``cloud``, inline): outlined when the job is submitted (:func:`derive_plan2d`,
  in a thread of the API process; at most ``schemas.plan2d.MAX_CLOUD_POINTS`` points). The
  outline is registered as a polygon object, which becomes the job's ``object_id``; the stored
  request keeps the cloud's options, the sha256 of its points (the job's identity covers the
  input) and the outline with its eps, not the points.
* A mesh object (inline or registered): the job cuts its section or takes its silhouette
  (``mesh``, default the silhouette along z) on the worker, with the mesh cached as for
  ``cage3d``, and plans on that outline; ``grasps3d: true`` adds the mesh's caging 3D grasps (the
  ``grasps3d`` kind's listing).
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

import solver.planar  # noqa: F401  (loaded with the kind so that worker forks inherit it)
from schemas.objects import GeoJSONInput
from schemas.plan2d import Plan2DJobRequest, Plan2DResult, ScanOutline
from solver.errors import GeometryError

from .kinds import JobKind, RunContext, register
from .kinds_planar import refuse_hole, tree_for
from .objects import object_holes

__all__ = ["derive_plan2d", "run_plan2d", "check_plan2d"]


def _field(exc: GeometryError, field: str) -> GeometryError:
    """The same error with the request field it is about in its location."""
    return GeometryError(exc.code, f"{field}: {exc.message}", {"field": field, **(exc.location or {})})


def derive_plan2d(request: Plan2DJobRequest) -> Plan2DJobRequest:
    """A cloud's outline as the request's object, and the cloud reduced to its digest (see module docstring)."""
    from solver.scan.clouds import points_from_array
    from solver.scan.outline import outline_from_points

    cloud = request.cloud
    if cloud is None:
        return request
    if cloud.points is None:
        raise GeometryError("too_few_points", "cloud.points: a cloud needs its points", {"field": "cloud.points"})
    for name in ("sha256", "count", "outline"):
        if getattr(cloud, name) is not None:
            raise GeometryError(
                "invalid_request", f"cloud.{name} is set by the service, not sent", {"field": f"cloud.{name}"}
            )
    try:
        points = points_from_array(cloud.points, "cloud.points")
    except GeometryError as exc:
        raise _field(exc, "cloud.points") from None
    try:
        outline = outline_from_points(
            points,
            plane=cloud.plane if isinstance(cloud.plane, str) else list(cloud.plane),
            pose=cloud.pose,
            ratio=cloud.ratio,
            tolerance=cloud.tolerance,
            noise=cloud.noise,
            holes=cloud.holes,
            cells=cloud.cells,
            density=cloud.density,
            feature=cloud.feature,
        )
    except GeometryError as exc:
        raise _field(exc, "cloud") from None
    described = outline.to_dict()
    digest = hashlib.sha256(np.ascontiguousarray(points, dtype="<f8").tobytes()).hexdigest()
    reduced = cloud.model_copy(
        update={
            "points": None,
            "sha256": digest,
            "count": len(points),
            "outline": ScanOutline.model_validate(described),
        }
    )
    return request.model_copy(update={"object": GeoJSONInput(geojson=described["geojson"]), "cloud": reduced})


def _mesh_outline(ctx: RunContext, geometry: dict[str, Any], options: dict[str, Any]) -> Any:
    from solver.scan.outline import mesh_frame, mesh_section, mesh_silhouette

    from .kinds_spatial import mesh_for

    mesh, _ = mesh_for(ctx, geometry)
    plane = options.get("plane", "xy")
    frame = mesh_frame(mesh, plane if isinstance(plane, str) else list(plane), int(options.get("pose", 0)))
    if options.get("outline") == "section":
        return mesh_section(mesh, frame, float(options["height"]), options.get("tolerance"))
    return mesh_silhouette(mesh, frame, options.get("tolerance"))


def run_plan2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """The ranked plan (see :class:`schemas.plan2d.Plan2DJobRequest`)."""
    from solver.plan.ranking import plan2d
    from solver.planar import build_merge_tree
    from solver.polygon import normalize_polygon

    is_mesh = geometry.get("faces") is not None
    outline: dict[str, Any] | None = None
    if is_mesh:
        out = _mesh_outline(ctx, geometry, request.get("mesh") or {})
        outline = out.to_dict()
        poly, _ = normalize_polygon(out.vertices, holes=len(out.holes))
        # The merge tree belongs to this outline, not to the mesh's id: built here, not cached under it.
        tree = build_merge_tree(poly)
    else:
        poly, _ = normalize_polygon(geometry["vertices"])
        tree = tree_for(ctx, poly)
        cloud = request.get("cloud")
        outline = cloud["outline"] if cloud else None
    ctx.progress(0.5)
    eps = request.get("eps")
    if eps is None:
        eps = outline["eps"] if outline else 0.0
    res = plan2d(
        poly, eps=float(eps), top=int(request.get("top", 5)), samples=int(request.get("samples", 0)), tree=tree
    )
    res["outline"] = outline
    if is_mesh and request.get("grasps3d"):
        from .kinds_spatial import run_grasps3d

        res["grasps3d"] = run_grasps3d(ctx, geometry, {"escapes": True, "caging_only": True, "options": {}})
    return res


def check_plan2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: plans are of fingers outside the object (no hole); mesh options only for a mesh."""
    refuse_hole(request, "plan2d")
    if geometry.get("faces") is None and (request.get("mesh") is not None or request.get("grasps3d")):
        raise GeometryError(
            "wrong_object_kind", "mesh and grasps3d apply to a mesh object; this one is a polygon", {"field": "mesh"}
        )


def _render_plan2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.plan2d import render_plan2d

    if geometry.get("faces") is not None:
        outline = result["outline"]
        return render_plan2d(outline["vertices"], result, holes=outline.get("holes") or ())
    return render_plan2d(geometry["vertices"], result, holes=object_holes(geometry))


register(
    JobKind(
        name="plan2d",
        request_model=Plan2DJobRequest,
        result_model=Plan2DResult,
        object_kind="polygon",
        other_object_kinds=("mesh",),
        run=run_plan2d,
        summary="Caging grasps of a polygon, a point cloud's outline or a mesh's section or silhouette, ranked by "
        "robustness, with capture regions and the eps band.",
        render=_render_plan2d,
        check=check_plan2d,
        derive=derive_plan2d,
    )
)
