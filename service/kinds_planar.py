"""Job kinds of the planar two-finger solver: ``cage2d`` and ``grasps2d``.

Both use the object's merge tree, built once per object and solver version
and kept in the cache as ``.npz`` arrays, so the second question about the
same polygon rebuilds nothing. ``cage2d`` with ``method="search"`` (or with
tunnels off) runs the lazy best-first search instead, which also yields the
closed-list trace.

With ``hole: K`` both fingers are inside hole K of the object: the solver runs on
that hole's boundary (:func:`solver.planar.holes.boundary_polygon`, the CLI's
``--hole K``), which has a merge tree of its own, cached per (object, hole).
"""

from __future__ import annotations

import time
from typing import Any

import solver.planar  # noqa: F401  (loaded with the kind so that worker forks inherit it)
from schemas.cage2d import Cage2DResult, Grasps2DResult
from schemas.jobs import Cage2DJobRequest, Grasps2DJobRequest
from solver import SOLVER_VERSION

from .cache import dumps_arrays, key, loads_arrays
from .errors import ServiceUnavailable
from .kinds import JobKind, RunContext, check_feature_indices, grasp_spec, register
from .numbering import check_hole
from .objects import object_holes

__all__ = [
    "merge_tree_key",
    "planar_polygon",
    "hole_notes",
    "with_hole_notes",
    "check_fingers_outside_holes",
    "refuse_hole",
    "load_tree",
    "tree_from_bytes",
    "tree_for",
    "run_cage2d",
    "run_grasps2d",
    "grasps_result",
]


def merge_tree_key(object_id: str, hole: int | None = None) -> str:
    """Cache key of an object's merge tree (fingers outside), or of its hole ``hole``'s.

    The object id stays the last segment, so that deleting the object drops the trees of
    its holes with it (:meth:`service.cache.LocalCache.drop_object`).
    """
    if hole is None:
        return key("mergetree", SOLVER_VERSION, object_id)
    return key("mergetree", SOLVER_VERSION, f"hole{int(hole)}", object_id)


def planar_polygon(geometry: dict[str, Any], hole: int | None = None) -> Any:
    """The polygon the planar solvers run on: the outer ring, or the boundary of hole ``hole`` (clockwise).

    Parameters
    ----------
    geometry : dict
        A stored polygon's canonical geometry (``vertices`` and, since holes are kept, ``holes``).
    hole : int, optional
        Index into ``geometry["holes"]``; its polygon keeps that ring's vertex order.

    Raises
    ------
    GeometryError
        ``bad_hole`` for a hole the object does not have.
    """
    from solver.planar.holes import boundary_polygon

    holes = object_holes(geometry)
    check_hole(hole, len(holes))
    return boundary_polygon(geometry["vertices"], holes, hole)[0]


def hole_notes(geometry: dict[str, Any], hole: int | None) -> list[str]:
    """Notes a planar answer carries about the object's holes (none for an object without holes)."""
    from solver.planar.holes import HOLE_NOTE

    if hole is not None:
        return [HOLE_NOTE.format(k=hole)]
    n = len(object_holes(geometry))
    if not n:
        return []
    return [
        f"the object has {n} hole(s); the fingers are outside it, where no hole is reached (hole: K puts both "
        "fingers inside hole K)"
    ]


def with_hole_notes(result: dict[str, Any], geometry: dict[str, Any], hole: int | None) -> dict[str, Any]:
    """``result`` (a cage2d answer) with :func:`hole_notes` first among its notes (the job and the sync path both)."""
    notes = hole_notes(geometry, hole)
    if notes:
        result["notes"] = notes + list(result.get("notes") or [])
    return result


def load_tree(ctx: RunContext, poly: Any, hole: int | None = None) -> Any | None:
    """The cached merge tree of ``poly`` (the object's, or its hole ``hole``'s), or None."""
    try:
        data = ctx.cache.get(merge_tree_key(ctx.object_id, hole))
    except ServiceUnavailable:
        return None  # a cache outage costs a rebuild, not the job
    if data is None:
        return None
    return tree_from_bytes(poly, data)


def tree_from_bytes(poly: Any, data: bytes) -> Any | None:
    """A merge tree from its cache bytes, or None when they do not fit this solver.

    The key carries the solver version, but a development tree may change its
    arrays without a version bump; an entry that does not load is a miss and
    is rebuilt and overwritten, never an error.
    """
    from solver.planar import MergeTree

    try:
        return MergeTree.from_arrays(poly, loads_arrays(data))
    except (KeyError, ValueError, TypeError, OSError):
        return None


def tree_for(ctx: RunContext, poly: Any, hole: int | None = None) -> Any:
    """The merge tree of ``poly`` (the object's, or its hole ``hole``'s): from the cache, or built and cached."""
    from solver.planar import build_merge_tree

    tree = load_tree(ctx, poly, hole)
    if tree is not None:
        ctx.hit("merge_tree")
        return tree
    ctx.miss("merge_tree")
    ctx.progress(0.1)
    tree = build_merge_tree(poly)
    try:
        ctx.cache.put(merge_tree_key(ctx.object_id, hole), dumps_arrays(tree.to_arrays()))
    except ServiceUnavailable:
        ctx.events.setdefault("cache_error", []).append("merge_tree")
    ctx.progress(0.9)
    return tree


def run_cage2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Caging sets around one grasp (see :class:`schemas.jobs.Cage2DJobRequest`)."""
    from solver.planar import cage2d

    hole = request.get("hole")
    poly = planar_polygon(geometry, hole)
    options = request.get("options") or {}
    grasp = grasp_spec(request["grasp"])
    if options.get("method") == "search" or not options.get("tunnels", True):
        result = cage2d(poly, grasp, tunnels=bool(options.get("tunnels", True)))
    else:
        result = tree_for(ctx, poly, hole).query(grasp)
    return with_hole_notes(result.to_dict(), geometry, hole)


def run_grasps2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """All immobilizing grasps with their escape openings (inside hole ``request["hole"]`` if given)."""
    t0 = time.perf_counter()
    hole = request.get("hole")
    tree = tree_for(ctx, planar_polygon(geometry, hole), hole)
    return grasps_result(tree, time.perf_counter() - t0)


def grasps_result(tree: Any, elapsed_s: float) -> dict[str, Any]:
    """A :class:`Grasps2DResult` dict from a merge tree."""
    grasps = tree.immobilizing_grasps()
    return {
        "grasps": grasps,
        "escape_openings": [g.get("escape_opening") for g in grasps],
        "stats": {"nodes_explored": 0, "nodes_total": tree.nodes_total, "elapsed_s": elapsed_s, "method": "merge_tree"},
    }


def check_cage2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: the hole exists, the grasp's vertex and edge indices exist on its ring, no point is in another hole."""
    hole = request.get("hole")
    holes = object_holes(geometry)
    check_hole(hole, len(holes))
    n = len(geometry["vertices"] if hole is None else holes[hole])
    check_feature_indices(request["grasp"], {"vertex": n, "edge": n})
    grasp = request["grasp"]
    points = {
        f"grasp.{f}.point": grasp[f]["point"] for f in ("finger1", "finger2") if grasp[f].get("point") is not None
    }
    if points:
        poly = planar_polygon(geometry, hole)
        margin = grasp.get("snap_tolerance") or poly.tol.snap_length(poly.scale)
        _, dist, _ = poly.project([list(p) for p in points.values()])
        # A point on the ring the request names is that ring's; one far from it but in
        # (or at) another hole means the fingers are elsewhere than the request says.
        far = {where: p for (where, p), d in zip(points.items(), dist) if d > margin}
        hint = (
            "send hole: K for both fingers inside hole K"
            if hole is None
            else f"the request names hole {hole}; fingers on two different rings are not supported yet"
        )
        check_fingers_outside_holes(geometry, far, margin, skip=hole, hint=hint)


def check_fingers_outside_holes(
    geometry: dict[str, Any],
    points: dict[str, Any],
    margin: float,
    skip: int | None = None,
    hint: str = "fingers inside a hole are not supported for this kind yet",
) -> None:
    """Refuse a finger point inside (or within ``margin`` of) one of the object's holes with ``finger_in_hole``.

    Parameters
    ----------
    geometry : dict
        The stored polygon.
    points : dict
        Request field -> (x, y) point.
    margin : float
        How close to a hole's boundary counts as in it.
    skip : int, optional
        A hole not to look in (the one the request puts the fingers in).
    hint : str
        What the message tells the caller to do instead.
    """
    from solver.errors import GraspError
    from solver.planar.holes import hole_containing

    holes = object_holes(geometry)
    looked = [k for k in range(len(holes)) if k != skip]
    for where, p in points.items():
        found = hole_containing([holes[k] for k in looked], p, margin)
        if found is None:
            continue
        index = looked[found]
        raise GraspError(
            "finger_in_hole",
            f"{where}: {list(p)} is inside hole {index} of the object ({hint})",
            {"field": where, "hole": index},
        )


def refuse_hole(request: dict[str, Any], kind: str) -> None:
    """``finger_in_hole`` for a request of a kind without fingers in holes that names a hole."""
    from solver.errors import GraspError

    if request.get("hole") is not None:
        raise GraspError(
            "finger_in_hole",
            f"hole: {kind} does not support fingers inside a hole yet (cage2d and grasps2d do); leave hole null",
            {"field": "hole", "hole": request["hole"]},
        )


def check_grasps2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: the hole exists."""
    check_hole(request.get("hole"), len(object_holes(geometry)))


def _render_cage2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from .render2d import render_cage2d

    return render_cage2d(geometry["vertices"], result, holes=object_holes(geometry), hole=request.get("hole"))


def _render_grasps2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from .render2d import render_grasps2d

    return render_grasps2d(geometry["vertices"], result, holes=object_holes(geometry), hole=request.get("hole"))


register(
    JobKind(
        name="cage2d",
        request_model=Cage2DJobRequest,
        result_model=Cage2DResult,
        object_kind="polygon",
        run=run_cage2d,
        summary="Caging sets, punctures and escape opening around a two-finger grasp of a polygon.",
        check=check_cage2d,
        render=_render_cage2d,
    )
)
register(
    JobKind(
        name="grasps2d",
        request_model=Grasps2DJobRequest,
        result_model=Grasps2DResult,
        object_kind="polygon",
        run=run_grasps2d,
        summary="All immobilizing grasps of a polygon with their escape openings.",
        check=check_grasps2d,
        render=_render_grasps2d,
    )
)
