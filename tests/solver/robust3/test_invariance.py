"""Metamorphic relations: rigid motions, renumbering and scaling."""

import numpy as np
import pytest

from solver.polygon import normalize_polygon
from solver.robust3.geometry import convex_geometry
from solver.robust3.shape_space import sample_h
from solver.robust3.union import RobustUnion

from .polygons import EIGHT_TRIADS, HEXAGON, NONAGON, TWO_TRIADS


def _union(vertices, triads):
    return RobustUnion.of(convex_geometry(normalize_polygon(vertices)[0]), triads)


def _shapes(seed, scale, count=3000):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.05, 1.6, (count, 3)) * scale


CASES = [(HEXAGON, TWO_TRIADS), (NONAGON, EIGHT_TRIADS)]


@pytest.mark.parametrize("vertices, triads", CASES, ids=["hexagon", "nonagon"])
def test_rigid_motions_leave_verdicts_unchanged(vertices, triads):
    base = _union(vertices, triads)
    shapes = _shapes(0, base.geom.polygon.scale)
    want = base.classify(shapes).verdict
    rng = np.random.default_rng(1)
    for _ in range(4):
        a = rng.uniform(0, 2 * np.pi)
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        moved = vertices @ rot.T + rng.uniform(-50, 50, 2)
        got = _union(moved, triads).classify(shapes).verdict
        assert (got == want).mean() >= 0.999
        assert (got != want).sum() <= 2


@pytest.mark.parametrize("vertices, triads", CASES, ids=["hexagon", "nonagon"])
def test_renumbering_vertices_renumbers_regions(vertices, triads):
    base = _union(vertices, triads)
    shapes = _shapes(2, base.geom.polygon.scale)
    want = base.classify(shapes).verdict
    n = len(vertices)
    for k in (1, 3, n - 1):
        rolled = np.roll(vertices, -k, axis=0)  # new vertex i is old vertex i + k
        moved = [tuple((r - k) % n for r in t) for t in triads]
        got = _union(rolled, moved).classify(shapes).verdict
        assert (got != want).sum() <= 2


def test_scaling_the_polygon_scales_h():
    k = 3.5
    base = _union(HEXAGON, TWO_TRIADS)
    big = _union(HEXAGON * k, TWO_TRIADS)
    shapes = _shapes(3, base.geom.polygon.scale)
    assert (big.classify(k * shapes).verdict != base.classify(shapes).verdict).sum() <= 2
    bounds = np.array([[0.5, 3.2], [0.8, 3.2], [0.05, 3.0]])
    h1 = sample_h(base, 24, bounds)
    hk = sample_h(big, 24, k * bounds)
    assert hk.volume == pytest.approx(k**3 * h1.volume, rel=1e-3)
    assert (hk.inside != h1.inside).sum() <= 2
