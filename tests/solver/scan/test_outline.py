"""Outlines of the repository's meshes against sections and silhouettes computed independently.

The reference section cuts every triangle with the plane in numpy and lets shapely polygonize
the segments (even-odd rule over the rings); the reference silhouette is the shapely union of
the front-facing triangles only (a closed mesh's silhouette; the module unions every
non-degenerate triangle), compared by outer ring. The reported eps must be at least the measured Hausdorff distance
between the boundaries (an upper bound from boundary samples at 1e-4 of the size).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import shapely

from solver.errors import GeometryError
from solver.scan.outline import mesh_frame, mesh_section, mesh_silhouette, outline_from_points, simplify_bounded
from solver.spatial.mesh import load_mesh
from solver.tolerance import TOL
from tests.datafiles import DATA_3D

MESHES = sorted(p.name for p in DATA_3D.iterdir())


@functools.lru_cache(maxsize=None)
def _mesh(name: str):
    return load_mesh(DATA_3D / name)[0]


def _reference_section(mesh, frame, height: float):
    h = frame.height(mesh.vertices) - frame.height(mesh.vertices).min() - height
    tri = np.asarray(mesh.faces)
    grid = 1e-7 * float(np.ptp(mesh.vertices, axis=0).max())  # cuts of one edge from its two faces must meet
    segs = []
    for f in tri:
        hs = h[f]
        pts = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            if (hs[a] < 0) != (hs[b] < 0):
                t = hs[a] / (hs[a] - hs[b])
                pts.append(mesh.vertices[f[a]] + t * (mesh.vertices[f[b]] - mesh.vertices[f[a]]))
        if len(pts) == 2:
            segs.append(shapely.LineString(np.round(frame.project(np.array(pts)) / grid) * grid))
    faces = shapely.get_parts(shapely.polygonize(segs))
    region = shapely.Polygon()
    for face in faces:
        region = region.symmetric_difference(shapely.Polygon(face.exterior))
    parts = sorted(shapely.get_parts(region), key=lambda p: -p.area)
    return parts[0]


def _hausdorff(a, b, size: float) -> float:
    """An upper bound of the Hausdorff distance between two boundaries.

    Each boundary is sampled at spacing h = 1e-4 size and every sample's exact distance to the
    other boundary is taken; the distance is 1-Lipschitz along a boundary, so the largest
    sample plus h / 2 bounds the supremum.
    """
    step = 1e-4 * size
    out = 0.0
    for x, y in ((a.boundary, b.boundary), (b.boundary, a.boundary)):
        pts = shapely.points(shapely.get_coordinates(shapely.segmentize(x, step)))
        out = max(out, float(shapely.distance(pts, y).max()))
    return out + step / 2


@pytest.mark.parametrize("name", MESHES)
def test_section_eps_bounds_the_distance_to_the_exact_section(name):
    mesh = _mesh(name)
    frame = mesh_frame(mesh, "xy")
    heights = frame.height(mesh.vertices)
    # Off-centre heights avoid planes through vertices, where both cuts are ambiguous.
    height = 0.4637 * float(np.ptp(heights))
    out = mesh_section(mesh, frame, height)
    ref = _reference_section(mesh, out.frame, height)
    size = float(np.ptp(mesh.vertices, axis=0).max())
    measured = _hausdorff(out.shape, ref, size)
    assert out.eps_kind == "proven"
    assert measured <= out.eps + 1e-4 * size, (measured, out.eps)  # the bound's own slack
    assert abs(out.shape.area - ref.area) <= out.eps * ref.length + 1e-9 * size


@pytest.mark.parametrize("name", MESHES)
def test_silhouette_eps_bounds_the_distance_to_the_front_faces_union(name):
    mesh = _mesh(name)
    frame = mesh_frame(mesh, "xy")
    out = mesh_silhouette(mesh, frame)
    front = np.asarray(mesh.face_normals) @ frame.normal > TOL.mesh_angle  # float32 walls tilt by 1e-7
    tri = frame.project(mesh.vertices)[np.asarray(mesh.faces)[front]]
    ref = max(shapely.get_parts(shapely.union_all([shapely.Polygon(t).buffer(0) for t in tri])), key=lambda p: p.area)
    size = float(np.ptp(mesh.vertices, axis=0).max())
    # Compare outer rings: unions of thousands of slivers leave pinholes of no area in either.
    assert _hausdorff(shapely.Polygon(out.shape.exterior), shapely.Polygon(ref.exterior), size) <= out.eps + 1e-4 * size


def test_simplification_moves_the_boundary_at_most_its_tolerance():
    rng = np.random.default_rng(3)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 400))
    radii = 1 + 0.05 * rng.standard_normal(400)
    shape = shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    for tol in (0.01, 0.03, 0.1):
        out = simplify_bounded(shape, tol)
        assert len(out.exterior.coords) < len(shape.exterior.coords)
        assert _hausdorff(out, shape, 2.0) <= tol + 1e-4 * 2.0


def test_stable_pose_frame_is_a_resting_direction():
    mesh = _mesh("angle_block.STL")
    frame = mesh_frame(mesh, "stable_pose")
    out = mesh_silhouette(mesh, frame)
    assert out.frame.method == "stable_pose" and out.shape.area > 0
    assert abs(float(np.linalg.norm(frame.normal)) - 1) < 1e-12


def test_section_above_the_mesh_is_refused():
    mesh = _mesh("torus.STL")
    frame = mesh_frame(mesh, "xy")
    with pytest.raises(GeometryError) as err:
        mesh_section(mesh, frame, 10 * float(np.ptp(mesh.vertices)))
    assert err.value.code == "empty_section"


@pytest.mark.parametrize("name", ["fandisk.obj", "torus.STL", "octagonal_pocket.stl"])
def test_cloud_outline_is_close_to_the_silhouette(name):
    """A cloud's eps is an estimate (it cannot see what the points miss); on these meshes it holds."""
    mesh = _mesh(name)
    points, _ = __import__("trimesh").sample.sample_surface(mesh, 30_000, seed=7)
    out = outline_from_points(points, plane="xy")
    sil = mesh_silhouette(mesh, out.frame, tolerance=0)
    size = float(np.ptp(mesh.vertices, axis=0).max())
    measured = float(shapely.hausdorff_distance(out.shape.exterior, sil.shape.exterior, densify=0.001))
    assert out.eps_kind == "estimate"
    assert measured <= out.eps, (measured, out.eps)
    assert out.eps < 0.05 * size
