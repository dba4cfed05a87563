"""The robust three-finger computation behind ``caging robust3`` and the job kind ``robust3``.

:func:`solve` takes an already validated request (any object with the attributes
of :class:`Robust3Query`; the service's :class:`schemas.robust3.Robust3Request`
is one) and returns a JSON-ready dict. Validating a JSON request and checking the
answer against the published result model is the service's work
(:func:`service.kinds_robust3.solve_json`), so that this package needs no pydantic.
Region and vertex indices refer to the normalised polygon returned in
``result["polygon"]`` (counter-clockwise; ``index_map`` maps input vertices).

Examples
--------
>>> from types import SimpleNamespace as Q
>>> req = Q(polygon=[[0, 0], [4, 0], [2, 3]], triads=[(0, 1, 2)], shapes=[(2.5, 2.5, 2.5)],
...         grid=None, placement=None, grow=None)
>>> solve(req)["queries"][0]["verdict"]
'caging'
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, Literal, Protocol

import numpy as np

from ..errors import CagingError, GeometryError, GraspError
from ..jit import jit_enabled
from ..polygon import normalize_polygon
from .geometry import ConvexGeometry, convex_geometry
from .placement import placement_regions
from .query import query_shape
from .search import best_unions, check_rankable, grow_union
from .shape_space import inscribed_ball, sample_h, surface
from .slack import kernels_loaded
from .triads import parse_triad
from .union import CAGING, VERDICTS, RobustUnion

__all__ = [
    "solve",
    "check_request",
    "Robust3Query",
    "GridQuery",
    "PlacementQuery",
    "GrowQuery",
    "DETAIL_LIMIT",
    "COMPILE_AFTER",
    "PLACEMENT_SCALE",
    "MAX_COORDINATE",
]

DETAIL_LIMIT = 100
"""Shapes beyond this many get the verdict and deciding transition only, not the
per-transition slack diagnostics (which cost a numerical optimisation each)."""

PLACEMENT_SCALE = 1e6
"""A placement shape may be at most this many polygon diameters long: beyond, the
finger regions are far-away slivers whose areas no longer fit a double."""

COMPILE_AFTER = 8
"""A request with this many caging shapes to detail loads the compiled kernels if this process
has not yet (about a second from numba's disk cache, more the first time they compile); fewer
run on the reference path, which costs about 0.2 s per caging shape of the eight-triad example."""

MAX_COORDINATE = 1e100
"""Largest coordinate magnitude of a polygon (its squared size must stay finite); the
request model's ``MAX_BOUND`` is the same number (a test keeps them equal)."""


class GridQuery(Protocol):
    """How to sample H: ``resolution`` per axis, optional ``bounds`` (3 (lo, hi) pairs), ``surface``."""

    @property
    def resolution(self) -> int: ...
    @property
    def bounds(self) -> Sequence[Sequence[float]] | None: ...
    @property
    def surface(self) -> bool: ...


class PlacementQuery(Protocol):
    """Placement regions for ``shape`` (3 distances; ``None``: H's ball centre), ``samples`` rotations."""

    @property
    def shape(self) -> Sequence[float] | None: ...
    @property
    def samples(self) -> int: ...


class GrowQuery(Protocol):
    """Greedy union growth from the first triad (``start="first"``) or the ``top`` ranked ones."""

    @property
    def resolution(self) -> int: ...
    @property
    def max_triads(self) -> int: ...
    @property
    def start(self) -> Literal["first", "ranked"]: ...
    @property
    def top(self) -> int: ...


class Robust3Query(Protocol):
    """A validated request: the polygon (n, 2), triads (m, 3) and what to compute (read-only view)."""

    @property
    def polygon(self) -> Sequence[Sequence[float]]: ...
    @property
    def triads(self) -> Sequence[Sequence[int]]: ...
    @property
    def shapes(self) -> Sequence[Sequence[float]]: ...
    @property
    def grid(self) -> GridQuery | None: ...
    @property
    def placement(self) -> PlacementQuery | None: ...
    @property
    def grow(self) -> GrowQuery | None: ...


def _polygon(vertices: Any) -> tuple[Any, Any, ConvexGeometry]:
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or not np.isfinite(v).all() or np.abs(v).max(initial=0.0) > MAX_COORDINATE:
        raise GeometryError(
            "coordinate_out_of_range",
            f"polygon coordinates must be finite and at most {MAX_COORDINATE:g} in magnitude",
            {"limit": MAX_COORDINATE},
        )
    poly, report = normalize_polygon(v.tolist())
    return poly, report, convex_geometry(poly)


def _check(geom: ConvexGeometry, req: Robust3Query) -> None:
    """What the polygon makes checkable before any work: triads, placement shape, ranking size."""
    for i, t in enumerate(req.triads):
        try:
            parse_triad(t, geom.n)
        except CagingError as exc:
            raise GraspError(
                exc.code, f"triads[{i}]: {exc.message}", {"field": f"triads.{i}", **exc.location}
            ) from None
    if req.placement is not None and req.placement.shape is not None:
        longest = max(abs(x) for x in req.placement.shape)
        if longest > PLACEMENT_SCALE * geom.polygon.scale:
            raise GraspError(
                "placement_shape_out_of_range",
                f"placement.shape has a side of {longest:.6g}, more than {PLACEMENT_SCALE:g} polygon diameters "
                f"({geom.polygon.scale:.6g} each)",
                {"field": "placement.shape", "limit": PLACEMENT_SCALE * geom.polygon.scale},
            )
    if req.grow is not None and req.grow.start == "ranked":
        check_rankable(geom)


def check_request(req: Robust3Query) -> None:
    """Refuse, cheaply and before any solving, what the polygon makes refusable.

    The service calls this when a job is submitted, so that such a request
    gets its 422 at once instead of a failed job.

    Parameters
    ----------
    req : Robust3Query
        A validated request (e.g. :class:`schemas.robust3.Robust3Request`).

    Raises
    ------
    CagingError
        ``coordinate_out_of_range``, ``not_convex``,
        ``bad_triad`` (a region the polygon does not have),
        ``placement_shape_out_of_range``, ``too_many_triads``.
    """
    _, _, geom = _polygon(req.polygon)
    _check(geom, req)


def _brief(union: RobustUnion, sigma: np.ndarray, verdict: int, k: int) -> dict[str, Any]:
    out: dict[str, Any] = {"shape": sigma.tolist(), "verdict": VERDICTS[verdict], "decided_by": None}
    if k >= 0:
        out["decided_by"] = {"reason": "external_transition", "transition": union.external[k].to_dict()}
    return out


def _h(union: RobustUnion, spec: GridQuery, seeds: np.ndarray) -> tuple[dict[str, Any], np.ndarray | None]:
    t0 = time.perf_counter()
    bounds = None if spec.bounds is None else np.asarray(spec.bounds, dtype=float)
    grid = sample_h(union, spec.resolution, bounds, seeds=seeds)
    cov = grid.coverage
    assert cov is not None  # sample_h(check=True), the default, measures it
    ball = inscribed_ball(union, grid)
    cube = inscribed_ball(union, grid, metric="chessboard")
    out: dict[str, Any] = {
        "resolution": spec.resolution,
        "bounds": [[float(a[0]), float(a[-1])] for a in grid.axes],
        "samples_inside": int(grid.inside.sum()),
        "volume": grid.volume,
        "touches_bounds": grid.touches_bounds,
        "may_be_incomplete": cov.missed > 0,
        "search": {
            "seeds": grid.seeds,
            "explored": grid.explored,
            "checked": cov.checked,
            "caging": cov.caging,
            "missed": cov.missed,
        },
        "ball": _ball(ball),
        "cube": _ball(cube),
    }
    if spec.surface:
        from skimage.measure import mesh_surface_area

        verts, faces = surface(grid)
        area = float(mesh_surface_area(verts, faces)) if len(faces) else 0.0
        out["surface"] = {"vertices": verts.tolist(), "faces": faces.tolist(), "area": area}
    out["elapsed_s"] = time.perf_counter() - t0
    centre = ball.centre if ball.radius > 0 or grid.inside.any() else None
    return out, centre


def _ball(b: Any) -> dict[str, Any]:
    ok = bool(np.isfinite(b.centre).all())
    return {"centre": b.centre.tolist() if ok else None, "radius": float(b.radius), "checked": int(b.checked)}


def _placement(union: RobustUnion, shape: np.ndarray, samples: int) -> dict[str, Any]:
    regions = placement_regions(union, shape, samples)
    fingers = []
    for c, geom in enumerate(regions):
        parts = getattr(geom, "geoms", [geom])
        rings = [[(float(x), float(y)) for x, y in p.exterior.coords] for p in parts if not p.is_empty]
        fingers.append({"finger": c + 1, "area": float(geom.area), "polygons": rings})
    in_h = bool(union.classify(shape[None, :]).verdict[0] == CAGING)
    return {"shape": shape.tolist(), "in_h": in_h, "fingers": fingers}


def solve(req: Robust3Query) -> dict[str, Any]:
    """Answer a robust three-finger caging request.

    Parameters
    ----------
    req : Robust3Query
        A validated request (e.g. :class:`schemas.robust3.Robust3Request`).

    Returns
    -------
    dict
        JSON-ready; the service validates it against :class:`schemas.robust3.Robust3Result`.

    Raises
    ------
    CagingError
        The errors of :func:`check_request` (``not_convex`` naming a reflex
        vertex, ``bad_triad``, ...), ``no_shape``.
    """
    t0 = time.perf_counter()
    poly, report, geom = _polygon(req.polygon)
    _check(geom, req)
    union = RobustUnion(geom, [(int(t[0]), int(t[1]), int(t[2])) for t in req.triads])
    result: dict[str, Any] = {
        "polygon": {
            "vertices": poly.vertices.tolist(),
            "perimeter": poly.perimeter,
            **report.to_dict(),
        },
        "union": {
            "triads": [list(t) for t in union.triads],
            "pruned": [list(t) for t in union.pruned],
            "internal": [t.to_dict() for t in union.internal],
            "external": [t.to_dict() for t in union.external],
        },
    }
    if req.shapes:
        shapes = np.asarray(req.shapes, dtype=float)
        cls = union.classify(shapes)
        caging = int((cls.verdict[:DETAIL_LIMIT] == CAGING).sum())
        compiled = jit_enabled() and (kernels_loaded() or caging >= COMPILE_AFTER)
        queries = []
        for i, s in enumerate(shapes):
            if i < DETAIL_LIMIT:
                queries.append(query_shape(union, s, compiled))
            else:
                queries.append(_brief(union, s, int(cls.verdict[i]), int(cls.transition[i])))
        result["queries"] = queries
    centre = None
    if req.grid is not None:
        # The request's own shapes seed the search for H (those the exact test calls caging are used).
        seeds = [list(s) for s in req.shapes]
        if req.placement is not None and req.placement.shape is not None:
            seeds.append(list(req.placement.shape))
        result["h"], centre = _h(union, req.grid, np.asarray(seeds, dtype=float).reshape(-1, 3))
    if req.placement is not None:
        shape = req.placement.shape
        if shape is None:
            if centre is None:
                raise GraspError(
                    "no_shape",
                    "placement regions need a shape: give placement.shape, or a grid whose H is non-empty",
                )
            result["placement"] = _placement(union, centre, req.placement.samples)
        else:
            result["placement"] = _placement(union, np.asarray(shape, dtype=float), req.placement.samples)
    if req.grow is not None and req.grow.start == "ranked":
        best, history = best_unions(geom, req.grow.top, req.grow.resolution, req.grow.max_triads)
        result["grow"] = {"best": best.to_dict(), "history": [h.to_dict() for h in history]}
    elif req.grow is not None:
        best, history = grow_union(geom, union.triads[0], req.grow.resolution, req.grow.max_triads)
        result["grow"] = {"best": best.to_dict(), "history": [h.to_dict() for h in history]}
    result["elapsed_s"] = time.perf_counter() - t0
    return result
