"""The thesis's examples (Figs. 4.3-4.6 and 4.14-4.15), rebuilt as the text allows."""

import numpy as np
import pytest

from solver.polygon import normalize_polygon
from solver.robust3.geometry import convex_geometry
from solver.robust3.placement import placement_regions
from solver.robust3.shape_space import default_bounds, inscribed_ball, sample_h, surface
from solver.robust3.union import CAGING, RobustUnion

from .polygons import EIGHT_TRIADS, HEXAGON, NONAGON, ONE_TRIAD, TWO_TRIADS


@pytest.mark.parametrize(
    "vertices, triads",
    [(HEXAGON, ONE_TRIAD), (HEXAGON, TWO_TRIADS), (NONAGON, EIGHT_TRIADS)],
    ids=["one-triad", "two-triads", "eight-triads"],
)
def test_h_is_non_empty_and_bounded(vertices, triads):
    union = RobustUnion.of(convex_geometry(normalize_polygon(vertices)[0]), triads)
    grid = sample_h(union, 32)
    assert grid.inside.sum() > 100
    assert not grid.touches_bounds
    wide = default_bounds(union)
    assert (grid.axes[:, -1] < wide[:, 1]).all()  # bounded well below the search range
    verts, faces = surface(grid)
    assert len(faces) > 0
    ball = inscribed_ball(union, grid)
    assert ball.radius > 0
    regions = placement_regions(union, ball.centre, samples=180)
    assert all(r.area > 0 for r in regions)
    # every finger's placement region lies in the union of that finger's regions
    for c, r in enumerate(regions):
        allowed = {t[c] for t in union.triads}
        pts = np.array(r.representative_point().coords)
        slack = max(float(union.geom.region_slack(i, pts)[0]) for i in allowed)
        assert slack >= -1e-9


def test_union_region_is_neither_union_nor_intersection():
    """Remark 4.3.2 on the two-triad example."""
    geom = convex_geometry(normalize_polygon(HEXAGON)[0])
    bounds = np.array([[0.5, 3.2], [0.8, 3.2], [0.05, 3.0]])
    h1 = sample_h(RobustUnion.of(geom, TWO_TRIADS[:1]), 32, bounds).inside
    h2 = sample_h(RobustUnion.of(geom, TWO_TRIADS[1:]), 32, bounds).inside
    hu = sample_h(RobustUnion.of(geom, TWO_TRIADS), 32, bounds).inside
    assert (hu & ~(h1 | h2)).any()  # not inside the union of the single-triad regions
    assert ((h1 & h2) & ~hu).any() or (h1 & ~hu).any()  # and not containing them
    assert hu.sum() > 0 and (hu != h1).any()


def test_most_robust_shape_tolerates_its_ball():
    union = RobustUnion.of(convex_geometry(normalize_polygon(NONAGON)[0]), EIGHT_TRIADS)
    grid = sample_h(union, 32)
    ball = inscribed_ball(union, grid, metric="chessboard")
    rng = np.random.default_rng(7)
    drift = rng.uniform(-ball.radius, ball.radius, (5000, 3))
    assert (union.classify(ball.centre + drift).verdict == CAGING).all()


def test_ranking_and_growing_unions():
    from solver.robust3.search import best_unions, rank_triads, spanning_triads

    geom = convex_geometry(normalize_polygon(HEXAGON)[0])
    ranked = rank_triads(geom, resolution=16)
    assert len(ranked) == len(spanning_triads(geom))
    keys = [sc.key for sc in ranked]
    assert keys == sorted(keys, reverse=True)
    assert ranked[0].volume > 0  # at a coarse grid the checked radius is often 0; volume then decides
    best, grown = best_unions(geom, top=2, resolution=16, max_triads=3)
    assert best.key >= ranked[0].key  # growing never makes the start worse
    assert len(grown) == 2
