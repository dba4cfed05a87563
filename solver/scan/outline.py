"""Outlines with a reported error bound: clouds (concave hull), mesh sections and silhouettes.

Every outline carries ``eps`` and where it comes from:

* ``simplify``: the outline is simplified with Douglas-Peucker at tolerance ``t``
  (shapely ``simplify``, topology preserved). Each kept chord replaces a sub-chain
  whose vertices are within ``t`` of it, so the sub-chain is within ``t`` of the
  chord (distance to a segment is convex), and every chord point is within ``t``
  of the sub-chain (the sub-chain projects onto the whole chord). The Hausdorff
  distance between the boundaries before and after is therefore at most ``t``:
  a proven bound.
* ``section`` / ``silhouette``: exact polygons of the mesh (the mesh's own
  triangles cut or projected), so ``eps = t`` is a bound on the distance to the
  true section or silhouette of the mesh.
* ``hull`` (clouds): the concave hull's distance to the data, measured both ways
  (points outside the hull to the hull; hull boundary to the nearest point, with
  the boundary sampled at spacing ``h`` and ``h / 2`` added, since the distance to
  the data is 1-Lipschitz along the boundary), plus the caller's ``noise``. It is
  a bound on the distance to the true outline only if the boundary is sampled
  densely enough that no feature falls between points, which no program can know
  from the points alone: clouds report ``eps_kind = "estimate"``.
"""

from __future__ import annotations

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
    eps_kind : {"bound", "estimate"}
    eps_parts : dict
        ``simplify`` (the Douglas-Peucker tolerance), and for clouds ``hull`` and ``noise``.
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
            "geojson": shapely.geometry.mapping(self.shape),
            "area": float(self.shape.area),
            "eps": float(self.eps),
            "eps_kind": self.eps_kind,
            "eps_parts": {k: float(v) for k, v in self.eps_parts.items()},
            "method": self.method,
            "parameters": self.parameters,
            "frame": self.frame.to_dict(),
            "parts": self.parts,
            "notes": list(self.notes),
        }


def _largest(geom: Any, what: str) -> tuple[Any, int]:
    polys = [g for g in getattr(geom, "geoms", [geom]) if g.geom_type == "Polygon" and not g.is_empty and g.area > 0]
    if not polys:
        raise GeometryError("zero_area", f"{what} encloses no area")
    polys.sort(key=lambda p: -p.area)
    return shapely.geometry.polygon.orient(polys[0], 1.0), len(polys)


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


def _hull_gap(shape: Any, xy: np.ndarray, tree: Any, spacing: float) -> float:
    """Both-way distance between a hull and the data (module docstring)."""
    outside = ~shapely.contains_xy(shape, xy[:, 0], xy[:, 1])
    to_hull = float(shapely.distance(shape, shapely.points(xy[outside])).max()) if outside.any() else 0.0
    ring = shapely.segmentize(shape.boundary, spacing)
    samples = shapely.get_coordinates(ring)
    to_data = float(tree.query(samples)[0].max()) + spacing / 2
    return max(to_hull, to_data)


def outline_from_points(
    points: np.ndarray,
    *,
    plane: str | Sequence[float] = "best_fit",
    ratio: float = DEFAULT_RATIO,
    tolerance: float | None = None,
    noise: float = 0.0,
    holes: bool = False,
    cells: int = DEFAULT_CELLS,
    pose: int = 0,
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
        The scanner's stated point error, added to eps.
    holes : bool
        Let the hull have holes (shapely's ``allow_holes``).
    cells : int
        Grid cells along the longer side for thinning the cloud before the hull.

    Returns
    -------
    Outline
    """
    from scipy.spatial import cKDTree

    if not (0.0 <= ratio <= 1.0) or not 8 <= cells <= 4096:
        raise GeometryError(
            "bad_request", f"ratio must be within [0, 1] and cells within [8, 4096], got {ratio}, {cells}"
        )
    if not (np.isfinite(noise) and noise >= 0):
        raise GeometryError("bad_request", f"noise must be a finite number >= 0, got {noise}")
    frame = choose_frame(points, plane, pose)
    xy = frame.project(points)
    span = float((xy.max(axis=0) - xy.min(axis=0)).max())
    if span == 0 or not np.isfinite(span):
        raise GeometryError("zero_area", "the projected points coincide")
    cell = span / cells
    # One point per grid cell, and only cells on the occupied region's border: the hull of
    # these is what shapely triangulates (the full cloud costs seconds); the gap below is still
    # measured against every point.
    ij = np.floor((xy - xy.min(axis=0)) / cell).astype(np.int64)
    _, first = np.unique(ij[:, 0] * (cells + 3) + ij[:, 1], return_index=True)
    rep = xy[np.sort(first)]
    rep = rep[_boundary_cells(rep, cell)]
    if shapely.convex_hull(shapely.multipoints(rep)).area <= 0:
        raise GeometryError("zero_area", "the projected points span no area")
    tree = cKDTree(xy)
    try:
        hull_geom = shapely.concave_hull(shapely.multipoints(rep), ratio=ratio, allow_holes=holes)
    except shapely.errors.GEOSException as exc:  # GEOS refuses point sets its predicates cannot order
        raise GeometryError("bad_coordinates", f"the points cannot be outlined: {exc}") from None
    hull, parts = _largest(hull_geom, "the points' concave hull")
    gap = _hull_gap(hull, xy, tree, cell / 4)
    tol = _tolerance(hull, tolerance)
    shape = simplify_bounded(hull, tol)
    return Outline(
        shape=shape,
        eps=tol + gap + noise,
        eps_kind="estimate",
        eps_parts={"simplify": tol, "hull": gap, "noise": float(noise)},
        method="concave_hull",
        parameters={
            "ratio": ratio,
            "allow_holes": holes,
            "tolerance": tol,
            "cells": cells,
            "grid_cell": cell,
            "points": len(points),
            "hull_points": len(rep),
        },
        frame=frame,
        parts=parts,
        notes=[
            "eps for a cloud is an estimate: it bounds the outline's distance to the data, which bounds "
            "the distance to the true outline only if the boundary is densely sampled"
        ],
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
        "bound",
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
        simplify_bounded(exact, tol), tol, "bound", {"simplify": tol}, "silhouette", {"tolerance": tol}, frame, parts
    )
