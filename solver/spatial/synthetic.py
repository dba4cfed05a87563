"""Synthetic meshes for checks and benchmarks: spools, dimpled slabs, crater bipyramids.

* :func:`spool` — a prism of a polygon between two large flanges
  (docs/design.md#spatial-nodes): between the flanges every 3D path projects to a 2D
  path around the polygon with no larger opening, so a grasp in the groove
  has the polygon's 2D escape opening.
* :func:`dimpled_slab` — a slab with two opposing conical dimples, the
  hand-derived closed-form case (see the tests).
* :func:`crater_bipyramid` — a twisted double pyramid with a crater at each
  end: a closed-form case in which no faces or edges are parallel.
"""

from __future__ import annotations

import numpy as np
import shapely
import trimesh

__all__ = ["spool", "dimpled_slab", "crater_bipyramid"]


def spool(
    polygon: np.ndarray, height: float = 1.0, flange: float | None = None, thickness: float | None = None
) -> trimesh.Trimesh:
    """A prism of ``polygon`` over ``[0, height]`` between two square flanges.

    Parameters
    ----------
    polygon : (n, 2) float
        Simple polygon, any orientation.
    height : float
        Groove height.
    flange : float, optional
        Half side of the square flanges (default: 3 x the polygon's extent).
    thickness : float, optional
        Flange thickness (default: 2 x the polygon's extent).

    Returns
    -------
    trimesh.Trimesh
        Watertight, built with manifold3d booleans.
    """
    poly = shapely.Polygon(np.asarray(polygon, dtype=float))
    poly = shapely.orient_polygons(poly)
    minx, miny, maxx, maxy = poly.bounds
    extent = max(maxx - minx, maxy - miny)
    cx, cy = 0.5 * (minx + maxx), 0.5 * (miny + maxy)
    R = 3.0 * extent if flange is None else flange
    T = 2.0 * extent if thickness is None else thickness
    prism = trimesh.creation.extrude_polygon(poly, height)
    low = trimesh.creation.box((2 * R, 2 * R, T))
    low.apply_translation((cx, cy, -T / 2))
    high = low.copy()
    high.apply_translation((0, 0, height + T))
    mesh = trimesh.boolean.union([low, prism, high], engine="manifold")
    ring = np.asarray(poly.exterior.coords)[:-1]
    exact = np.concatenate(
        [np.c_[ring, np.zeros(len(ring))], np.c_[ring, np.full(len(ring), height)], low.vertices, high.vertices]
    )
    return _snap_to(mesh, exact)


def _snap_to(mesh: trimesh.Trimesh, exact: np.ndarray) -> trimesh.Trimesh:
    """Move vertices back onto known exact positions (manifold3d rounds them to float32)."""
    from scipy.spatial import cKDTree

    dist, idx = cKDTree(exact).query(mesh.vertices)
    near = dist <= 1e-5 * float(np.ptp(exact, axis=0).max())
    v = mesh.vertices.copy()
    v[near] = exact[idx[near]]
    return trimesh.Trimesh(v, mesh.faces, process=False)


def dimpled_slab(size: float, thickness: float, depth: float, radius: float, segments: int = 8) -> trimesh.Trimesh:
    """A square slab with a conical dimple in the middle of each face.

    Parameters
    ----------
    size : float
        Side of the square slab (centred on the origin, faces at ``z = +- thickness / 2``).
    thickness : float
    depth : float
        Depth of each cone (apex at ``z = +- (thickness / 2 - depth)``).
    radius : float
        Radius of the dimples' rims on the faces (regular ``segments``-gons).

    Returns
    -------
    trimesh.Trimesh
    """
    slab = trimesh.creation.box((size, size, thickness))
    # A cone twice as deep as the dimple, half sunk: its section at the face has the rim radius.
    cone = trimesh.creation.cone(2.0 * radius, depth * 2.0, sections=segments)
    top = cone.copy()
    top.apply_transform(trimesh.transformations.rotation_matrix(np.pi, (1, 0, 0)))
    top.apply_translation((0, 0, thickness / 2 + depth))
    bottom = cone.copy()
    bottom.apply_translation((0, 0, -thickness / 2 - depth))
    mesh = trimesh.boolean.difference([slab, top, bottom], engine="manifold")
    ang = 2 * np.pi * np.arange(segments) / segments
    rim = np.c_[radius * np.cos(ang), radius * np.sin(ang)]
    h = thickness / 2
    exact = np.concatenate(
        [
            slab.vertices,
            np.c_[rim, np.full(segments, h)],
            np.c_[rim, np.full(segments, -h)],
            [[0, 0, h - depth], [0, 0, depth - h]],
        ]
    )
    return _snap_to(mesh, exact)


def crater_bipyramid(
    lip_sides: int = 7,
    equator_sides: int = 9,
    lip_radius: float = 1.0,
    lip_height: float = 2.0,
    apex_height: float = 1.0,
    equator_radius: float = 2.0,
    twists: tuple[float, float, float] = (0.0, 0.13, 0.37),
) -> trimesh.Trimesh:
    """A double pyramid with a pyramidal crater at each end, twisted so that no faces or edges are parallel.

    The solid is the convex hull of three regular polygons — the top lip
    (``lip_sides``-gon of circumradius ``lip_radius`` at ``z = lip_height``),
    the equator (``equator_sides``-gon, ``z = 0``) and the bottom lip (at
    ``z = -lip_height``) — with each lip's cap replaced by a crater whose
    apex lies on the axis at ``z = +-apex_height``.

    Parameters
    ----------
    twists : (3,) float
        Rotation (radians) about the axis of the top lip, the equator and
        the bottom lip.

    Returns
    -------
    trimesh.Trimesh
        Outward winding, vertices exactly where the parameters put them.
    """
    from scipy.spatial import ConvexHull

    def ring(n: int, radius: float, z: float, twist: float) -> np.ndarray:
        ang = twist + 2 * np.pi * np.arange(n) / n
        return np.c_[radius * np.cos(ang), radius * np.sin(ang), np.full(n, z)]

    top = ring(lip_sides, lip_radius, lip_height, twists[0])
    equator = ring(equator_sides, equator_radius, 0.0, twists[1])
    bottom = ring(lip_sides, lip_radius, -lip_height, twists[2])
    points = np.concatenate([top, equator, bottom, [[0, 0, apex_height], [0, 0, -apex_height]]])
    n, m = lip_sides, equator_sides
    hull = ConvexHull(points[:-2])
    band = [f for f in hull.simplices.tolist() if not (max(f) < n or min(f) >= n + m)]
    apex_top, apex_bottom = len(points) - 2, len(points) - 1
    crater = [[apex_top, k, (k + 1) % n] for k in range(n)]
    crater += [[apex_bottom, n + m + k, n + m + (k + 1) % n] for k in range(n)]
    mesh = trimesh.Trimesh(points, np.asarray(band + crater), process=False)
    trimesh.repair.fix_winding(mesh)
    if mesh.volume < 0:
        mesh.invert()
    return mesh
