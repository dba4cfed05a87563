"""Job kinds of stretching cages (thesis Section 2.11): ``stretch2d``, ``stretchgrasps2d`` and
``stretchplacement2d`` (two fingers anywhere, pushing apart).

Separate kinds rather than a flag on ``cage2d``: the answer reads the other way round (a set
holds for openings *above* its limit, the escape happens when the fingers close), so it has its
own result models, and a client that reads ``cage2d`` results cannot mistake one for the other.
The job id covers the kind, so the two never share a job. Both use the object's stretch table
(local maxima and tunnel edges), built once per object and solver version and kept in the cache
as ``.npz`` arrays beside the merge tree.
"""

from __future__ import annotations

import time
from typing import Any

import solver.planar  # noqa: F401  (loaded with the kind so that worker forks inherit it)
from schemas.stretch2d import (
    Stretch2DJobRequest,
    Stretch2DResult,
    StretchGrasps2DJobRequest,
    StretchGrasps2DResult,
    StretchPlacement2DJobRequest,
    StretchPlacement2DResult,
)
from solver import SOLVER_VERSION

from .cache import dumps_arrays, key, loads_arrays
from .errors import ServiceUnavailable
from .kinds import JobKind, RunContext, grasp_spec, register
from .kinds_planar import check_cage2d, check_fingers_outside_holes
from .objects import object_holes

__all__ = ["stretch_table_key", "stretch_table", "run_stretch2d", "run_stretchgrasps2d", "run_stretchplacement2d"]


def stretch_table_key(object_id: str) -> str:
    """Cache key of an object's stretch table."""
    return key("stretchtable", SOLVER_VERSION, object_id)


def _polygon(geometry: dict[str, Any]) -> Any:
    from solver.polygon import normalize_polygon

    poly, _ = normalize_polygon(geometry["vertices"])
    return poly


def stretch_table(ctx: RunContext, poly: Any) -> Any:
    """The object's stretch table: from the cache, or built and cached (an entry that does not load is a miss)."""
    from solver.planar.stretch import StretchTable, build_stretch_table

    try:
        data = ctx.cache.get(stretch_table_key(ctx.object_id))
    except ServiceUnavailable:
        data = None
    if data is not None:
        try:
            table = StretchTable.from_arrays(loads_arrays(data))
        except (KeyError, ValueError, TypeError, OSError):
            table = None
        if table is not None:
            ctx.hit("stretch_table")
            return table
    ctx.miss("stretch_table")
    table = build_stretch_table(poly)
    try:
        ctx.cache.put(stretch_table_key(ctx.object_id), dumps_arrays(table.to_arrays()))
    except ServiceUnavailable:
        ctx.events.setdefault("cache_error", []).append("stretch_table")
    return table


def run_stretch2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Stretching caging sets around one grasp (see :class:`schemas.stretch2d.Stretch2DJobRequest`)."""
    from solver.planar.stretch import cage2d_stretch

    poly = _polygon(geometry)
    options = request.get("options") or {}
    result = cage2d_stretch(
        poly,
        grasp_spec(request["grasp"]),
        tunnels=bool(options.get("tunnels", True)),
        trace=bool(options.get("trace", True)),
        table=stretch_table(ctx, poly),
    )
    return result.to_dict()


def run_stretchgrasps2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Every stretching immobilizing grasp with its escape opening."""
    from solver.planar.stretch import stretching_grasps

    t0 = time.perf_counter()
    poly = _polygon(geometry)
    table = stretch_table(ctx, poly)
    grasps = stretching_grasps(poly, table=table)
    return {
        "grasps": grasps,
        "stats": {
            "nodes_explored": 0,
            "nodes_total": table.nodes_total,
            "tunnel_edges": int(table.tunnel_src.size),
            "elapsed_s": time.perf_counter() - t0,
            "method": "search",
        },
    }


def run_stretchplacement2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Fingers anywhere pushing apart (see :class:`schemas.stretch2d.StretchPlacement2DJobRequest`)."""
    from solver.planar.stretch_placement import cage_stretch_placement

    poly = _polygon(geometry)
    fingers = request["fingers"]
    return cage_stretch_placement(poly, fingers["finger1"], fingers["finger2"], table=stretch_table(ctx, poly))


def check_stretchplacement2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: neither finger inside the object or one of its holes (stretching in a hole is not supported)."""
    from solver.planar.placement import free_point

    poly = _polygon(geometry)
    fingers = {f"fingers.{f}": request["fingers"][f] for f in ("finger1", "finger2")}
    if object_holes(geometry):
        check_fingers_outside_holes(geometry, fingers, poly.eps, hint="stretching inside a hole is not supported yet")
    for k, p in enumerate(fingers.values(), start=1):
        free_point(poly, p, k)


def _render_stretch2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.stretch2d import render_stretch2d

    return render_stretch2d(_polygon(geometry).vertices, result)


def _render_stretchplacement2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.fingers2d import render_placement2d

    return render_placement2d(geometry["vertices"], result, holes=object_holes(geometry), stretch=True)


register(
    JobKind(
        name="stretch2d",
        request_model=Stretch2DJobRequest,
        result_model=Stretch2DResult,
        object_kind="polygon",
        run=run_stretch2d,
        summary="Stretching caging sets (fingers pushing apart), punctures and escape opening around a grasp.",
        check=check_cage2d,
        render=_render_stretch2d,
    )
)
register(
    JobKind(
        name="stretchgrasps2d",
        request_model=StretchGrasps2DJobRequest,
        result_model=StretchGrasps2DResult,
        object_kind="polygon",
        run=run_stretchgrasps2d,
        summary="All stretching immobilizing grasps of a polygon with their escape openings.",
    )
)
register(
    JobKind(
        name="stretchplacement2d",
        request_model=StretchPlacement2DJobRequest,
        result_model=StretchPlacement2DResult,
        object_kind="polygon",
        run=run_stretchplacement2d,
        summary="Two point fingers anywhere outside a polygon pushing apart: caged, above which opening, onto which grasp.",
        check=check_stretchplacement2d,
        render=_render_stretchplacement2d,
    )
)
