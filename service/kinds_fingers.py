"""Job kinds ``placement2d`` (fingers anywhere) and ``discs2d`` (disc fingers).

``placement2d`` looks the contact-space part up in the object's merge tree,
the same cached tree as ``cage2d`` (so a planner's repeated queries rebuild
nothing); with ``hole: K`` both fingers are inside hole K and the tree is that
hole's, as for ``cage2d``. ``discs2d`` answers from the object's refinement
state for the request's radius (:class:`solver.planar.disc_trees.DiscTrees`: the
two approximations of the grown object and their merge trees), cached per
(object, radius) as ``.npz`` arrays; a request that refines it stores the finer
state in its place. A missing state is built first (phase ``building
disc_trees``): see docs/fingers.md for why the first answer does not wait for
the search instead.
"""

from __future__ import annotations

from typing import Any

import solver.planar  # noqa: F401  (loaded with the kind so that worker forks inherit it)
from schemas.fingers2d import Discs2DJobRequest, Discs2DResult, Placement2DJobRequest, Placement2DResult
from solver import SOLVER_VERSION

from .cache import dumps_arrays, key, loads_arrays
from .errors import ServiceUnavailable
from .kinds import JobKind, RunContext, register
from .kinds_planar import check_fingers_outside_holes, hole_notes, planar_polygon, refuse_hole, tree_for
from .numbering import check_hole
from .objects import object_holes

__all__ = ["run_placement2d", "run_discs2d", "disc_trees_key", "disc_trees_for"]


def _polygon(geometry: dict[str, Any]) -> Any:
    from solver.polygon import normalize_polygon

    poly, _ = normalize_polygon(geometry["vertices"])
    return poly


def run_placement2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Fingers anywhere (see :class:`schemas.fingers2d.Placement2DJobRequest`)."""
    from solver.planar.placement import cage_placement

    hole = request.get("hole")
    poly = planar_polygon(geometry, hole)
    fingers = request["fingers"]
    method = (request.get("options") or {}).get("method", "auto")
    tree = None if method == "search" else tree_for(ctx, poly, hole)
    result = cage_placement(poly, fingers["finger1"], fingers["finger2"], tree=tree).to_dict()
    result["notes"] = hole_notes(geometry, hole) + result["notes"]
    return result


def disc_trees_key(object_id: str, radius: float) -> str:
    """Cache key of an object's disc-finger refinement state for one radius (independent of tolerance and placement).

    The radius is spelt exactly (``repr`` round-trips a float); the object id stays the last
    segment so that deleting the object drops its states with it.
    """
    return key("disctrees", SOLVER_VERSION, "r" + repr(float(radius)).replace("+", ""), object_id)


def _store_disc_trees(ctx: RunContext, trees: Any) -> None:
    try:
        ctx.cache.put(disc_trees_key(ctx.object_id, trees.radius), dumps_arrays(trees.to_arrays()))
    except ServiceUnavailable:
        ctx.events.setdefault("cache_error", []).append("disc_trees")


def disc_trees_for(ctx: RunContext, poly: Any, radius: float) -> Any:
    """The object's refinement state for ``radius`` (a ``DiscTrees``): from the cache, or built and cached.

    Raises
    ------
    TreesTooLarge
        The object's approximations are too large for merge trees (nothing is cached).
    """
    from solver.planar.disc_trees import DiscTrees

    try:
        data = ctx.cache.get(disc_trees_key(ctx.object_id, radius))
    except ServiceUnavailable:
        data = None  # a cache outage costs a rebuild, not the job
    if data is not None:
        try:
            trees = DiscTrees.from_arrays(poly, radius, loads_arrays(data))
        except (KeyError, ValueError, TypeError, OSError):
            trees = None  # an entry of another solver build: a miss, rebuilt and overwritten
        if trees is not None:
            ctx.hit("disc_trees")
            return trees
    ctx.miss("disc_trees")
    trees = DiscTrees.build(poly, radius)
    _store_disc_trees(ctx, trees)
    return trees


def run_discs2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Disc fingers (see :class:`schemas.fingers2d.Discs2DJobRequest`), from the cached state of the radius."""
    from solver.planar.disc_trees import TreesTooLarge, cage_discs_cached
    from solver.planar.discs import cage_discs, centre_from_contact, check_placement

    poly = _polygon(geometry)
    r = float(request["finger_radius"])
    if request.get("centres") is not None:
        c1, c2 = request["centres"]["finger1"], request["centres"]["finger2"]
    else:
        c1 = centre_from_contact(poly, request["contacts"]["finger1"], r)
        c2 = centre_from_contact(poly, request["contacts"]["finger2"], r)
    # Refuse a bad placement before building anything for it.
    check_placement(poly, r, c1, c2)
    ctx.progress(0.1)
    try:
        trees = disc_trees_for(ctx, poly, r)
    except TreesTooLarge:
        res = cage_discs(poly, r, c1, c2, tolerance=request.get("tolerance"))
        res.notes.insert(0, "the object's approximations at this radius are too large for cached merge trees")
        return res.to_dict()
    ctx.progress(0.5)
    result, refined = cage_discs_cached(trees, c1, c2, tolerance=request.get("tolerance"))
    if refined is not trees:
        _store_disc_trees(ctx, refined)
    return result.to_dict()


def check_placement2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: the hole exists and holds both fingers; no finger in another hole."""
    from solver.errors import GraspError
    from solver.planar.holes import hole_containing

    holes = object_holes(geometry)
    hole = request.get("hole")
    check_hole(hole, len(holes))
    if not holes:
        return
    eps = _polygon(geometry).eps
    fingers = {f"fingers.{f}": request["fingers"][f] for f in ("finger1", "finger2")}
    if hole is not None:
        for where, p in fingers.items():
            if hole_containing([holes[hole]], p, eps) is None:
                raise GraspError(
                    "finger_outside_hole",
                    f"{where}: {list(p)} is not inside hole {hole} (hole: K puts both fingers in hole K)",
                    {"field": where, "hole": hole},
                )
    hint = (
        "send hole: K when both fingers are in hole K; one finger in a hole and one outside is a ringplacement2d question"
        if hole is None
        else f"both fingers must be in hole {hole}"
    )
    check_fingers_outside_holes(geometry, fingers, eps, skip=hole, hint=hint)


def check_discs2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: no hole asked for, and neither disc centre (or contact) inside or on one of the object's holes."""
    refuse_hole(request, "discs2d")
    if object_holes(geometry):
        poly = _polygon(geometry)
        given = "centres" if request.get("centres") is not None else "contacts"
        margin = poly.eps if given == "centres" else poly.tol.snap_length(poly.scale)
        points = {f"{given}.{f}": request[given][f] for f in ("finger1", "finger2")}
        check_fingers_outside_holes(geometry, points, margin)


def _render_placement2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.fingers2d import render_placement2d

    return render_placement2d(geometry["vertices"], result, holes=object_holes(geometry), hole=request.get("hole"))


def _render_discs2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.fingers2d import render_discs2d

    return render_discs2d(geometry["vertices"], result, holes=object_holes(geometry))


register(
    JobKind(
        name="placement2d",
        request_model=Placement2DJobRequest,
        result_model=Placement2DResult,
        object_kind="polygon",
        run=run_placement2d,
        summary="Two point fingers anywhere outside a polygon: caged, up to which opening, onto which grasp.",
        check=check_placement2d,
        render=_render_placement2d,
    )
)
register(
    JobKind(
        name="discs2d",
        request_model=Discs2DJobRequest,
        result_model=Discs2DResult,
        object_kind="polygon",
        run=run_discs2d,
        summary="Two disc fingers around a polygon: a certified escape-opening interval.",
        check=check_discs2d,
        render=_render_discs2d,
    )
)
