"""Bounding lines, regions, triads and transitions."""

import numpy as np
import pytest
import shapely

from solver.errors import GeometryError, GraspError
from solver.polygon import normalize_polygon
from solver.robust3.geometry import convex_geometry
from solver.robust3.triads import spans_plane, transitions, union_transitions
from solver.robust3.union import RobustUnion

from .polygons import EIGHT_TRIADS, HEXAGON, NONAGON, TRIANGLE, random_convex


def geom(vertices):
    return convex_geometry(normalize_polygon(vertices)[0])


@pytest.mark.parametrize("vertices", [TRIANGLE, HEXAGON, NONAGON])
def test_regions_partition_free_space(vertices):
    g = geom(vertices)
    rng = np.random.default_rng(0)
    pts = rng.uniform(-6, 6, (4000, 2))
    pts = pts[~shapely.contains_xy(g.polygon.shape, pts[:, 0], pts[:, 1])]
    slack = np.stack([g.region_slack(i, pts) for i in range(g.n)], axis=1)
    inside_count = (slack > 1e-9).sum(axis=1)
    # every free point is in exactly one open region, or on a bounding line
    assert (inside_count <= 1).all()
    assert ((slack >= -1e-9).sum(axis=1) >= 1).all()


def test_bounding_ray_is_equidistant_from_its_edges():
    g = geom(NONAGON)
    for i in range(g.n):
        p = g.vertices[i] + 2.5 * g.ray_dirs[i]
        h_prev = g.normals[i - 1] @ (p - g.vertices[i])
        h_here = g.normals[i] @ (p - g.vertices[i])
        assert h_prev == pytest.approx(h_here)
        assert h_here > 0


def test_non_convex_polygon_is_refused_naming_the_reflex_vertex():
    poly, _ = normalize_polygon([(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)])
    with pytest.raises(GeometryError) as err:
        convex_geometry(poly)
    assert err.value.code == "not_convex"
    assert err.value.location["vertex"] == 3
    assert "vertex 3" in err.value.message


def test_six_transitions_and_union_split():
    n = 9
    ts = transitions((0, 3, 6), n)
    assert len(ts) == 6
    assert {(t.finger, t.line) for t in ts} == {(0, 0), (0, 1), (1, 3), (1, 4), (2, 6), (2, 7)}
    internal, external = union_transitions(EIGHT_TRIADS, n)
    # each triad: one internal and one external move per finger; internal pairs share one region
    assert len(external) == 24
    assert len(internal) == 12


def test_pruning_spanning_normals():
    g = geom(HEXAGON)
    assert spans_plane(g, (1, 2, 4))
    assert not spans_plane(g, (1, 1, 4))
    assert not spans_plane(g, (0, 1, 2))  # normals within a half-plane
    u = RobustUnion.of(g, [(0, 1, 2)])
    assert u.pruned == [(0, 1, 2)]
    assert (u.classify(np.array([[1.0, 1.0, 1.0], [3.0, 3.0, 3.0]])).verdict == 1).all()


def test_pruned_triads_really_escape_by_translation():
    """A non-spanning triad has a direction along which no finger approaches the polygon."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        g = geom(random_convex(rng, 7))
        for t in [(0, 1, 2), (1, 2, 3)]:
            if not spans_plane(g, t):
                n = g.normals[list(t)]
                ang = np.linspace(0, 2 * np.pi, 3600)
                d = np.column_stack([np.cos(ang), np.sin(ang)])
                assert ((d @ n.T) >= -1e-9).all(axis=1).any()


def test_bad_triads_are_refused():
    g = geom(TRIANGLE)
    with pytest.raises(GraspError) as err:
        RobustUnion.of(g, [(0, 1, 5)])
    assert err.value.code == "bad_triad"
    with pytest.raises(GraspError):
        RobustUnion.of(g, [])


def test_region_distance_matches_shapely():
    from solver.robust3.placement import region_polygons

    g = geom(NONAGON)
    polys = region_polygons(g, 30.0)
    for a in range(g.n):
        for b in range(g.n):
            assert g.region_distance(a, b) == pytest.approx(polys[a].distance(polys[b]), abs=1e-9)


def test_vectorised_pruning_equals_the_per_triad_test():
    import itertools

    from solver.robust3.search import spanning_triads

    rng = np.random.default_rng(11)
    for n in (3, 5, 8, 13):
        g = geom(random_convex(rng, n))
        slow = [t for t in itertools.permutations(range(g.n), 3) if spans_plane(g, t)]
        assert spanning_triads(g) == slow


def test_small_and_large_batches_classify_alike():
    u = RobustUnion.of(geom(NONAGON), EIGHT_TRIADS)
    rng = np.random.default_rng(12)
    shapes = rng.uniform(0.3, 2.8, (3000, 3))
    big = u.classify(shapes).verdict
    small = np.concatenate([u.classify(shapes[i : i + 40]).verdict for i in range(0, 3000, 40)])
    assert (big == small).all()
    assert len(set(big.tolist())) == 4
