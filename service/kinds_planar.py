"""Job kinds of the planar two-finger solver: ``cage2d`` and ``grasps2d``.

Both use the object's merge tree, built once per object and solver version
and kept in the cache as ``.npz`` arrays, so the second question about the
same polygon rebuilds nothing. ``cage2d`` with ``method="search"`` (or with
tunnels off) runs the lazy best-first search instead, which also yields the
closed-list trace.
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

__all__ = ["merge_tree_key", "load_tree", "tree_from_bytes", "tree_for", "run_cage2d", "run_grasps2d", "grasps_result"]


def merge_tree_key(object_id: str) -> str:
    """Cache key of an object's merge tree."""
    return key("mergetree", SOLVER_VERSION, object_id)


def _polygon(geometry: dict[str, Any]) -> Any:
    from solver.polygon import normalize_polygon

    poly, _ = normalize_polygon(geometry["vertices"])
    return poly


def load_tree(ctx: RunContext, poly: Any) -> Any | None:
    """The cached merge tree of ``poly``, or None."""
    try:
        data = ctx.cache.get(merge_tree_key(ctx.object_id))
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


def tree_for(ctx: RunContext, poly: Any) -> Any:
    """The object's merge tree: from the cache, or built and cached."""
    from solver.planar import build_merge_tree

    tree = load_tree(ctx, poly)
    if tree is not None:
        ctx.hit("merge_tree")
        return tree
    ctx.miss("merge_tree")
    ctx.progress(0.1)
    tree = build_merge_tree(poly)
    try:
        ctx.cache.put(merge_tree_key(ctx.object_id), dumps_arrays(tree.to_arrays()))
    except ServiceUnavailable:
        ctx.events.setdefault("cache_error", []).append("merge_tree")
    ctx.progress(0.9)
    return tree


def run_cage2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Caging sets around one grasp (see :class:`schemas.jobs.Cage2DJobRequest`)."""
    from solver.planar import cage2d

    poly = _polygon(geometry)
    options = request.get("options") or {}
    grasp = grasp_spec(request["grasp"])
    if options.get("method") == "search" or not options.get("tunnels", True):
        result = cage2d(poly, grasp, tunnels=bool(options.get("tunnels", True)))
    else:
        result = tree_for(ctx, poly).query(grasp)
    return result.to_dict()


def run_grasps2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """All immobilizing grasps with their escape openings."""
    t0 = time.perf_counter()
    tree = tree_for(ctx, _polygon(geometry))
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
    """At submit: the grasp's vertex and edge indices exist on the canonical polygon."""
    n = len(geometry["vertices"])
    check_feature_indices(request["grasp"], {"vertex": n, "edge": n})


def _render_cage2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from .render2d import render_cage2d

    return render_cage2d(geometry["vertices"], result)


def _render_grasps2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from .render2d import render_grasps2d

    return render_grasps2d(geometry["vertices"], result)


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
        render=_render_grasps2d,
    )
)
