"""Outlines with a reported error bound: clouds (concave hull), mesh sections and silhouettes.

Every outline carries ``eps``, ``eps_kind`` and where eps comes from (``eps_parts``):

* ``simplify``: the outline is simplified with Douglas-Peucker at tolerance ``t``
  (shapely ``simplify``, topology preserved). Each kept chord replaces a sub-chain
  whose vertices are within ``t`` of it, so the sub-chain is within ``t`` of the
  chord (distance to a segment is convex), and every chord point is within ``t``
  of the sub-chain (the sub-chain projects onto the whole chord). The Hausdorff
  distance between the boundaries before and after is therefore at most ``t``,
  and the region between a chord and its sub-chain lies within ``t`` of the chord
  (the ``t``-neighbourhood of a segment is convex), so ``H <= grow(H', t)`` and
  ``erode(H', t) <= H``: a proven bound.
* ``section`` / ``silhouette``: exact polygons of the mesh (the mesh's own
  triangles cut or projected), so ``eps = t`` is a proven bound (``eps_kind =
  "proven"``) on the distance to the true section or silhouette of the mesh.
* clouds (``concave_hull``): the hull H of the projected samples P, measured
  against every sample: ``a`` (the farthest sample outside H, holes included),
  ``b`` (the farthest point of H's boundary, holes included, from the samples)
  and ``c`` (the farthest point of the region H from the samples; ``b <= c``).
  Under three stated assumptions about the true region S (docs/scan.md, section 1):
  (N) every sample is within ``delta`` (``noise``) of S, (D) every point of S is
  within ``r`` (``density``) of a sample, (R) every point outside S is within
  ``rho`` (``feature``) of a point at least ``rho / 2`` from S (gaps and notches at
  least ``rho`` wide, the complement's corners at least 60 degrees), with
  ``rho / 2 > c + delta``:
  ``erode(H, rho) <= S <= grow(H, a + r)``, so the outline H' satisfies the
  containment model of `solver.plan.band` with ``eps = t + max(rho, a + r)``;
  its boundary is within eps of S's, holes included, except where H's boundary
  runs inside S (no sample can tell a hull that cuts into S from an empty slot).
  Stated (``density`` and ``feature`` given): ``eps_kind = "conditional"``.
  Otherwise the cloud's own ``c`` stands in for r and ``2 (c + delta)`` for rho:
  ``eps = t + max(2 (c + delta), a + c)``, ``eps_kind = "estimate"``.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from ..errors import GeometryError
from .plane import Frame, choose_frame, frame_from_normal

__all__ = ["Outline", "simplify_bounded", "outline_from_points", "mesh_frame", "mesh_section", "mesh_silhouette"]

DEFAULT_RATIO = 0.1
"""Default ``ratio`` of shapely's ``concave_hull`` (0 the most concave, 1 the convex hull)."""

DEFAULT_CELLS = 150
"""Default thinning grid: cells along the longer side of the projected cloud."""


@dataclass
class Outline:
    """A planar outline and how far it may be from the object it stands for.

    Attributes
    ----------
    shape : shapely.Polygon
        Counter-clockwise outer ring; holes kept (the planar solver uses the outer ring only).
    eps : float
        Bound on the Hausdorff distance between this outline's boundary and the source's
        (``eps_kind`` says whether it is proven).
    eps_kind : {"proven", "conditional", "estimate"}
    eps_parts : dict
        ``simplify`` (the Douglas-Peucker tolerance), and for clouds ``hull`` (a), ``boundary``
        (b), ``region`` (c), ``noise`` (delta), ``density`` (r used) and ``feature`` (rho used).
    method : str
        ``concave_hull``, ``section`` or ``silhouette``.
    parameters : dict
        The method's parameters (ratio, tolerance, height, ...).
    frame : Frame
        Plane coordinates of the outline.
    parts : int
        Closed outlines found (the largest is kept).
    """

    shape: Any
    eps: float
    eps_kind: str
    eps_parts: dict[str, float]
    method: str
    parameters: dict[str, Any]
    frame: Frame
    parts: int = 1
    notes: list[str] = field(default_factory=list)
    assumptions: list[str] = field(default_factory=list)

    @property
    def vertices(self) -> np.ndarray:
        """Outer ring ``(n, 2)`` without the closing vertex."""
        return np.asarray(self.shape.exterior.coords)[:-1, :2]

    @property
    def holes(self) -> list[np.ndarray]:
        """Hole rings, each ``(k, 2)`` without the closing vertex."""
        return [np.asarray(r.coords)[:-1, :2] for r in self.shape.interiors]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: vertices, holes, GeoJSON, eps and provenance."""
        return {
            "vertices": self.vertices.tolist(),
            "holes": [h.tolist() for h in self.holes],
            # mapping() gives tuples; JSON readers (and the object service) expect lists.
            "geojson": json.loads(json.dumps(shapely.geometry.mapping(self.shape))),
            "area": float(self.shape.area),
            "eps": float(self.eps),
            "eps_kind": self.eps_kind,
            "eps_parts": {k: float(v) for k, v in self.eps_parts.items()},
            "method": self.method,
            "parameters": self.parameters,
            "frame": self.frame.to_dict(),
            "parts": self.parts,
            "notes": list(self.notes),
            "assumptions": list(self.assumptions),
        }


def _largest(geom: Any, what: str) -> tuple[Any, int]:
    polys = [g for g in getattr(geom, "geoms", [geom]) if g.geom_type == "Polygon" and not g.is_empty and g.area > 0]
    if not polys:
        raise GeometryError("zero_area", f"{what} encloses no area")
    polys.sort(key=lambda p: -p.area)
    best = polys[0]
    # A union of thousands of triangles leaves pinholes of no area where slivers meet: not holes.
    kept = [r for r in best.interiors if shapely.Polygon(r).area > 1e-12 * best.area]
    if len(kept) < len(best.interiors):
        best = shapely.Polygon(best.exterior, kept)
    return shapely.geometry.polygon.orient(best, 1.0), len(polys)


def simplify_bounded(shape: Any, tolerance: float) -> Any:
    """Douglas-Peucker simplification whose boundary moves at most ``tolerance`` (module docstring).

    Parameters
    ----------
    shape : shapely.Polygon
    tolerance : float
        Zero returns the shape unchanged.
    """
    if tolerance <= 0:
        return shape
    out = shapely.simplify(shape, tolerance, preserve_topology=True)
    if out.is_empty or out.geom_type != "Polygon" or not out.is_valid:
        return shape
    return shapely.geometry.polygon.orient(out, 1.0)


def _boundary_cells(xy: np.ndarray, cell: float) -> np.ndarray:
    """Mask ``(n,)`` of points whose grid cell has an empty 8-neighbour (interior cells cannot shape the hull)."""
    ij = np.floor((xy - xy.min(axis=0)) / cell).astype(np.int64) + 1
    shape = ij.max(axis=0) + 2
    occ = np.zeros(shape, dtype=bool)
    occ[ij[:, 0], ij[:, 1]] = True
    full = np.ones_like(occ)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            full[1:-1, 1:-1] &= occ[1 + di : shape[0] - 1 + di, 1 + dj : shape[1] - 1 + dj]
    return ~full[ij[:, 0], ij[:, 1]]


def _gaps(shape: Any, xy: np.ndarray, tree: Any, spacing: float) -> tuple[float, float, float]:
    """``(a, b, c)`` of the module docstring, each an upper bound of the quantity it names.

    The boundary (every ring) is sampled at ``spacing``. ``a``: a sample point outside H is
    no farther from H than from the nearest boundary sample (which lies on H). ``b``: the
    distance to the data is 1-Lipschitz along the boundary, so the largest sample's plus
    ``spacing / 2`` bounds it. ``c``: grid nodes at ``2 spacing`` inside H and the boundary
    samples; a point of H is within ``h = spacing sqrt 2`` of a grid node, and if that node is
    outside H the segment to it crosses the boundary within ``h``, so ``c`` is the largest of
    those distances plus ``h + spacing / 2``.
    """
    from scipy.spatial import cKDTree

    samples = shapely.get_coordinates(shapely.segmentize(shape.boundary, spacing))
    outside = ~shapely.contains_xy(shape, xy[:, 0], xy[:, 1])
    a = float(cKDTree(samples).query(xy[outside])[0].max()) if outside.any() else 0.0
    on_ring = float(tree.query(samples)[0].max())
    b = on_ring + spacing / 2
    minx, miny, maxx, maxy = shape.bounds
    step = 2 * spacing
    gx, gy = np.meshgrid(np.arange(minx, maxx + step, step), np.arange(miny, maxy + step, step))
    nodes = np.column_stack([gx.ravel(), gy.ravel()])
    nodes = nodes[shapely.contains_xy(shape, nodes[:, 0], nodes[:, 1])]
    inner = float(tree.query(nodes)[0].max()) if len(nodes) else 0.0
    c = max(inner, on_ring) + step / np.sqrt(2) + spacing / 2
    return a, b, c


def _grid_holes(xy: np.ndarray, origin: np.ndarray, cell: float) -> list[Any]:
    """Holes of the cloud: empty regions of the thinning grid enclosed by occupied cells.

    ``cell`` is at least twice the cloud's spacing. A cell of a sparse but solid region can still
    be empty by chance, so only empty cells whose whole
    3 x 3 neighbourhood is empty seed a hole (a morphological opening: seeds, then grown back by
    one cell within the empty cells); a seeded empty component that does not reach the grid's
    border is a hole, returned as the union of its cells (a polygon each).
    """
    from scipy import ndimage

    ij = np.floor((xy - origin) / cell).astype(np.int64) + 2
    shape = ij.max(axis=0) + 3
    occupied = np.zeros(shape, dtype=bool)
    occupied[ij[:, 0], ij[:, 1]] = True
    empty = ~occupied
    opened = ndimage.binary_dilation(ndimage.binary_erosion(empty, np.ones((3, 3))), np.ones((3, 3))) & empty
    labels, count = ndimage.label(opened)
    if count == 0:
        return []
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    # Cell edges computed once, so that neighbouring boxes share exactly equal coordinates and merge.
    xs = origin[0] + (np.arange(shape[0] + 1) - 2) * cell
    ys = origin[1] + (np.arange(shape[1] + 1) - 2) * cell
    holes: list[Any] = []
    for k in range(1, count + 1):
        if k in border:
            continue
        ci, cj = np.nonzero(labels == k)
        boxes = shapely.box(xs[ci], ys[cj], xs[ci + 1], ys[cj + 1])
        holes.extend(p for p in shapely.get_parts(shapely.union_all(boxes)) if p.geom_type == "Polygon")
    return holes


def outline_from_points(
    points: np.ndarray,
    *,
    plane: str | Sequence[float] = "best_fit",
    ratio: float = DEFAULT_RATIO,
    tolerance: float | None = None,
    noise: float = 0.0,
    holes: bool = True,
    cells: int = DEFAULT_CELLS,
    pose: int = 0,
    density: float | None = None,
    feature: float | None = None,
) -> Outline:
    """A cloud's outline: projection, concave hull, bounded simplification.

    Parameters
    ----------
    points : (n, 3) float
        From `solver.scan.clouds`.
    plane : str or (3,) float
        ``best_fit``, ``stable_pose``, ``xy`` or a normal (see `solver.scan.plane.choose_frame`).
    ratio : float
        shapely ``concave_hull`` ratio in [0, 1].
    tolerance : float, optional
        Simplification tolerance; default 0.1 % of the hull's diameter.
    noise : float
        delta: the scanner's stated point error (assumption N).
    holes : bool
        Cut the cloud's holes (:func:`_grid_holes`) out of the hull; eps accounts for them either way.
    cells : int
        Grid cells along the longer side for thinning the cloud before the hull.
    density, feature : float, optional
        r and rho of assumptions D and R (module docstring). Both given and ``rho / 2 > c + delta``:
        eps is ``conditional`` (proven under N, D, R); otherwise an ``estimate``.

    Returns
    -------
    Outline
    """
    from scipy.spatial import cKDTree

    if not (0.0 <= ratio <= 1.0) or not 8 <= cells <= 4096:
        raise GeometryError(
            "bad_request", f"ratio must be within [0, 1] and cells within [8, 4096], got {ratio}, {cells}"
        )
    for name, value in (("noise", noise), ("density", density), ("feature", feature)):
        if value is not None and not (np.isfinite(value) and value >= 0):
            raise GeometryError("bad_request", f"{name} must be a finite number >= 0, got {value}")
    frame = choose_frame(points, plane, pose)
    xy = frame.project(points)
    span = float((xy.max(axis=0) - xy.min(axis=0)).max())
    if span == 0 or not np.isfinite(span):
        raise GeometryError("zero_area", "the projected points coincide")
    cell = span / cells
    # One point per grid cell, and only cells on the occupied region's border: the hull of
    # these is what shapely triangulates (the full cloud costs seconds); the gaps below are
    # still measured against every point.
    ij = np.floor((xy - xy.min(axis=0)) / cell).astype(np.int64)
    _, first = np.unique(ij[:, 0] * (cells + 3) + ij[:, 1], return_index=True)
    rep = xy[np.sort(first)]
    rep = rep[_boundary_cells(rep, cell)]
    if shapely.convex_hull(shapely.multipoints(rep)).area <= 0:
        raise GeometryError("zero_area", "the projected points span no area")
    tree = cKDTree(xy)
    try:
        hull_geom = shapely.concave_hull(shapely.multipoints(rep), ratio=ratio)
    except shapely.errors.GEOSException as exc:  # GEOS refuses point sets its predicates cannot order
        raise GeometryError("bad_coordinates", f"the points cannot be outlined: {exc}") from None
    hull, parts = _largest(hull_geom, "the points' concave hull")
    if holes:
        # The hole grid follows the cloud's own spacing (a high quantile of the nearest-neighbour
        # distances), so that a sparse but solid region leaves no empty 3 x 3 block of cells.
        # Measured on about 10,000 of the points: a quantile, not a bound, so a sample serves.
        probe = xy[:: max(1, len(xy) // 10_000)]
        spacing = float(np.quantile(tree.query(probe, k=2)[0][:, 1], 0.99))
        found = _grid_holes(xy, xy.min(axis=0), max(cell, 1.25 * spacing))
        # Only holes clear of the hull's boundary, and only if cutting them keeps one piece:
        # a hole the outline cannot take is left in (the region gap c accounts for it).
        inner = hull.buffer(-cell)
        found = [h for h in found if inner.contains(h)]
        if found:
            cut = shapely.make_valid(hull.difference(shapely.union_all(found)))
            pieces = [p for p in shapely.get_parts(cut) if p.geom_type == "Polygon" and p.area > 0]
            if len(pieces) == 1:
                hull = shapely.geometry.polygon.orient(pieces[0], 1.0)
    a, b, c = _gaps(hull, xy, tree, cell / 4)
    tol = _tolerance(hull, tolerance)
    shape = simplify_bounded(hull, tol)
    stated = density is not None and feature is not None and feature / 2 > c + noise
    r = float(density) if density is not None else c
    rho = float(feature) if feature is not None else 2 * (c + noise)
    notes = []
    if density is not None and feature is not None and not stated:
        notes.append(
            f"half the stated feature size {feature:g} is not above c + noise = {c + noise:.4g}: the hull holds a "
            "point that far from every sample, so assumption R cannot be used; eps is an estimate"
        )
        rho = max(rho, 2 * (c + noise))
    if not stated:
        notes.append(
            "eps for a cloud is an estimate unless density and feature are stated: it is the conditional bound "
            "with the cloud's own largest gap c standing in for the density r and 2 (c + noise) for the feature size"
        )
    assumptions = [
        f"N: every sample is within noise = {noise:g} of the true region",
        f"D: every point of the true region is within density r = {r:.6g} of a sample",
        f"R: every point outside the true region is within feature = {rho:.6g} of a point {rho / 2:.6g} from it",
    ]
    return Outline(
        shape=shape,
        eps=tol + max(rho, a + r),
        eps_kind="conditional" if stated else "estimate",
        eps_parts={
            "simplify": tol,
            "hull": a,
            "boundary": b,
            "region": c,
            "noise": float(noise),
            "density": r,
            "feature": rho,
        },
        method="concave_hull",
        parameters={
            "ratio": ratio,
            "holes": holes,
            "tolerance": tol,
            "cells": cells,
            "grid_cell": cell,
            "points": len(points),
            "hull_points": len(rep),
        },
        frame=frame,
        parts=parts,
        notes=notes,
        assumptions=assumptions,
    )


def mesh_frame(mesh: Any, plane: str | Sequence[float] = "xy", pose: int = 0) -> Frame:
    """A frame for a mesh: ``xy``, ``stable_pose`` (trimesh, on the mesh itself) or a normal."""
    if isinstance(plane, str) and plane == "stable_pose":
        transforms, probs = mesh.compute_stable_poses(n_samples=8, threshold=0.0)
        if not 0 <= pose < len(transforms):
            raise GeometryError("bad_plane", f"pose {pose} does not exist ({len(transforms)} stable poses)")
        t = np.asarray(transforms[int(np.argsort(-np.asarray(probs), kind="stable")[pose])])
        return frame_from_normal(t[:3, :3].T @ np.array([0.0, 0.0, 1.0]), mesh.centroid, "stable_pose")
    return choose_frame(np.asarray(mesh.vertices), plane)


def _tolerance(shape: Any, tolerance: float | None) -> float:
    if tolerance is not None:
        if not (np.isfinite(tolerance) and tolerance >= 0):
            raise GeometryError("bad_request", f"tolerance must be a finite number >= 0, got {tolerance}")
        return float(tolerance)
    minx, miny, maxx, maxy = shape.bounds
    return 0.001 * float(np.hypot(maxx - minx, maxy - miny))


def mesh_section(mesh: Any, frame: Frame, height: float, tolerance: float | None = None) -> Outline:
    """The mesh's cross-section by the plane at ``height`` above its lowest point along the normal.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        A closed mesh (`solver.spatial.mesh.load_mesh`).
    frame : Frame
    height : float
        Distance above the lowest vertex along ``frame.normal``.
    tolerance : float, optional
        Simplification tolerance (default 0.1 % of the section's diameter).

    Raises
    ------
    GeometryError
        ``empty_section`` when the plane misses the mesh.
    """
    low = float(frame.height(mesh.vertices).min())
    origin = frame.origin + (low + float(height)) * frame.normal
    section = mesh.section(plane_origin=origin, plane_normal=frame.normal)
    if section is None:
        raise GeometryError("empty_section", f"the plane at height {height:g} misses the mesh", {"height": height})
    at = Frame(origin, frame.u, frame.v, frame.normal, frame.method)
    to_2d = np.eye(4)
    to_2d[:3, :3] = np.vstack([at.u, at.v, at.normal])
    to_2d[:3, 3] = -to_2d[:3, :3] @ origin
    planar, _ = section.to_2D(to_2D=to_2d)
    polys = list(planar.polygons_full)
    if not polys:
        raise GeometryError(
            "empty_section", f"the section at height {height:g} has no closed outline", {"height": height}
        )
    exact, parts = _largest(shapely.MultiPolygon(polys) if len(polys) > 1 else polys[0], "the section")
    tol = _tolerance(exact, tolerance)
    return Outline(
        simplify_bounded(exact, tol),
        tol,
        "proven",
        {"simplify": tol},
        "section",
        {"height": float(height), "tolerance": tol},
        at,
        parts,
    )


def mesh_silhouette(mesh: Any, frame: Frame, tolerance: float | None = None) -> Outline:
    """The mesh's silhouette along ``frame.normal``: the union of its projected triangles."""
    tri = frame.project(mesh.vertices)[np.asarray(mesh.faces)]
    area = 0.5 * np.abs(
        (tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
        - (tri[:, 2, 0] - tri[:, 0, 0]) * (tri[:, 1, 1] - tri[:, 0, 1])
    )
    tri = tri[area > 0]
    if len(tri) == 0:
        raise GeometryError("zero_area", "the mesh projects onto no area")
    union = shapely.union_all(shapely.polygons(np.concatenate([tri, tri[:, :1]], axis=1)))
    exact, parts = _largest(union, "the silhouette")
    tol = _tolerance(exact, tolerance)
    return Outline(
        simplify_bounded(exact, tol), tol, "proven", {"simplify": tol}, "silhouette", {"tolerance": tol}, frame, parts
    )
