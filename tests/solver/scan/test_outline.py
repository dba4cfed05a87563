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


def _front_silhouette(mesh, frame):
    """The reference silhouette: the union of the front-facing triangles, sliver holes (below 1e-6 of the area) dropped."""
    front = np.asarray(mesh.face_normals) @ frame.normal > TOL.mesh_angle
    tri = frame.project(mesh.vertices)[np.asarray(mesh.faces)[front]]
    ref = max(shapely.get_parts(shapely.union_all([shapely.Polygon(t).buffer(0) for t in tri])), key=lambda p: p.area)
    return shapely.Polygon(ref.exterior, [r for r in ref.interiors if shapely.Polygon(r).area > 1e-6 * ref.area])


@pytest.mark.parametrize("name", MESHES)
def test_cloud_eps_bounds_the_distance_to_the_exact_silhouette_holes_included(name):
    """100,000 surface samples of every test mesh, seen from above: the cloud's eps (an estimate)
    is at least the measured Hausdorff distance to the silhouette, every ring included, and the
    outline has the silhouette's holes (the torus, the octagonal pocket, the idler riser and
    featuretype's eight bores)."""
    import trimesh

    mesh = _mesh(name)
    points, _ = trimesh.sample.sample_surface(mesh, 100_000, seed=7)
    out = outline_from_points(points, plane="xy")
    ref = _front_silhouette(mesh, out.frame)
    size = float(np.ptp(mesh.vertices, axis=0).max())
    measured = _hausdorff(out.shape, ref, size)
    assert out.eps_kind == "estimate"
    assert measured <= out.eps, (measured, out.eps)
    assert len(out.holes) == len(ref.interiors)


def _annulus_lattice(h: float, r_in: float, r_out: float) -> tuple[np.ndarray, float]:
    """Lattice points of the annulus and points on both circles; the density r it guarantees.

    A point of the annulus is within h / sqrt 2 of a lattice node; if that node is outside, the
    segment to it crosses a circle within that distance, and a circle point is within half the
    arc spacing (at most h / 2) of a circle sample: r = h / sqrt 2 + h / 2.
    """
    g = np.arange(-r_out - h, r_out + 2 * h, h)
    gx, gy = np.meshgrid(g, g)
    nodes = np.column_stack([gx.ravel(), gy.ravel()])
    rad = np.hypot(*nodes.T)
    nodes = nodes[(rad >= r_in) & (rad <= r_out)]
    rings = []
    for r in (r_in, r_out):
        k = int(np.ceil(2 * np.pi * r / h))
        a = 2 * np.pi * np.arange(k) / k
        rings.append(r * np.column_stack([np.cos(a), np.sin(a)]))
    return np.vstack([nodes, *rings]), h / np.sqrt(2) + h / 2


def _disc(r: float):
    return shapely.Point(0, 0).buffer(r, quad_segs=1024)


def test_a_ring_cloud_keeps_its_hole_with_eps_on_both_rings():
    rng = np.random.default_rng(4)
    n = 40_000
    rad = np.sqrt(rng.uniform(0.5**2, 1.5**2, n))  # uniform over the annulus's area
    a = rng.uniform(0, 2 * np.pi, n)
    pts = np.column_stack([rad * np.cos(a), rad * np.sin(a), np.zeros(n)])
    out = outline_from_points(pts, plane="xy")
    assert len(out.holes) == 1
    # Exact distances to the circles, both ways: outline rings to the circles analytically, the
    # circles (sampled at 1e-4) to the outline rings.
    ring_pts = shapely.get_coordinates(shapely.segmentize(out.shape.boundary, 1e-4))
    radius = np.hypot(*ring_pts.T)
    to_circles = np.minimum(np.abs(radius - 0.5), np.abs(radius - 1.5)).max()
    step = 1e-4
    circles = _disc(1.5).exterior.union(_disc(0.5).exterior)
    back = float(shapely.distance(shapely.points(shapely.get_coordinates(shapely.segmentize(circles, step))),
                                  out.shape.boundary).max()) + step
    assert max(to_circles, back) <= out.eps, (to_circles, back, out.eps)
    inner_ring = shapely.LinearRing(out.holes[0])
    assert abs(np.hypot(*np.asarray(inner_ring.coords).T).mean() - 0.5) <= out.eps


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_conditional_eps_is_proven_under_its_assumptions(noise):
    """A lattice sample of the annulus with known density r, moved by at most delta = noise, and the
    annulus's feature size rho = 1 (every point of the hole is within 1 of its centre, 0.5 from the
    annulus): the outline satisfies the containment model erode(H, eps) <= S <= grow(H, eps), checked
    with shapely on the exact annulus, and its boundary is within eps of the annulus's."""
    pts, r = _annulus_lattice(0.02, 0.5, 1.5)
    rng = np.random.default_rng(9)
    a = rng.uniform(0, 2 * np.pi, len(pts))
    moved = pts + noise * np.sqrt(rng.uniform(size=len(pts)))[:, None] * np.column_stack([np.cos(a), np.sin(a)])
    out = outline_from_points(np.column_stack([moved, np.zeros(len(pts))]), plane="xy", noise=noise,
                              density=r + noise, feature=1.0)
    assert out.eps_kind == "conditional", out.notes
    exact = _disc(1.5).difference(_disc(0.5))
    chord = 1.5 * (1 - np.cos(np.pi / 4096))  # the 4096-gon lies inside the true circle by this much
    grown = out.shape.buffer(out.eps, quad_segs=256)
    eroded = out.shape.buffer(-out.eps, quad_segs=256)
    assert exact.difference(grown).area <= 1e-9
    assert eroded.difference(exact.buffer(chord)).area <= 1e-9
    assert _hausdorff(out.shape, exact, 3.0) <= out.eps + chord
    # The same cloud without the stated feature size is an estimate, never labelled proven.
    assert outline_from_points(np.column_stack([moved, np.zeros(len(pts))]), plane="xy", noise=noise).eps_kind == (
        "estimate"
    )


def test_a_stated_feature_below_the_clouds_gaps_is_refused_as_conditional():
    pts, r = _annulus_lattice(0.05, 0.5, 1.5)
    out = outline_from_points(np.column_stack([pts, np.zeros(len(pts))]), plane="xy", density=r, feature=0.01)
    assert out.eps_kind == "estimate" and any("feature" in note for note in out.notes)
