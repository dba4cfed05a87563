"""Shapes inside H cage; shapes just across an external puncture manifold escape.

Checked with the brute-force fixed-shape cage test of ``reference.py``: an
occupancy grid over the hand's configuration ``(x, y, theta)`` labelled into
connected components. It knows nothing of triads or transitions.
"""

import numpy as np
import pytest

from solver.polygon import normalize_polygon
from solver.robust3.feasibility import canonical_in_triad, relaxed_feasible
from solver.robust3.geometry import convex_geometry
from solver.robust3.shape_space import inscribed_ball, sample_h
from solver.robust3.union import CAGING, ESCAPE, RobustUnion

from .polygons import EIGHT_TRIADS, HEXAGON, NONAGON, ONE_TRIAD, TRIANGLE, TWO_TRIADS
from .reference import fixed_shape_cage


def _union(vertices, triads):
    poly, _ = normalize_polygon(vertices)
    return poly, RobustUnion.of(convex_geometry(poly), triads)


def _start(union, sigma):
    """A placement of ``sigma`` inside some triad of the union, as (x, y, theta)."""
    s = np.asarray(sigma, dtype=float)[None, :]
    for triad in union.triads:
        tf = union.feasibility_data(triad)
        ok, _, theta = relaxed_feasible(tf, s, union.geom.eps)
        inside, fingers = canonical_in_triad(union.geom, tf, s, theta, union.geom.eps)
        if ok[0] and inside[0]:
            f = fingers[0]
            return (f[0, 0], f[0, 1], float(np.arctan2(*(f[1] - f[0])[::-1])))
    raise AssertionError("no canonical placement in the union")


@pytest.mark.parametrize(
    "vertices, triads",
    [(TRIANGLE, [(0, 1, 2)]), (HEXAGON, ONE_TRIAD), (HEXAGON, TWO_TRIADS), (NONAGON, EIGHT_TRIADS)],
    ids=["triangle", "hexagon-1", "hexagon-2", "nonagon-8"],
)
def test_shapes_in_h_cage(vertices, triads):
    poly, union = _union(vertices, triads)
    grid = sample_h(union, 24)
    ball = inscribed_ball(union, grid, checks=400)
    assert ball.radius > 0
    rng = np.random.default_rng(0)
    dirs = rng.normal(size=(2, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    shapes = [ball.centre] + [ball.centre + 0.9 * ball.radius * d for d in dirs]
    for sigma in shapes:
        assert union.classify(np.asarray(sigma)[None, :]).verdict[0] == CAGING
        caged, _ = fixed_shape_cage(poly.vertices, sigma, _start(union, sigma), n_xy=110, n_theta=120)
        assert caged, sigma


@pytest.mark.parametrize(
    "beyond, inner, n_xy, n_theta",
    [
        pytest.param(0.08, 0.5, 110, 120, id="coarse"),
        pytest.param(0.03, 0.8, 170, 200, id="fine", marks=pytest.mark.slow),
    ],
)
def test_shapes_across_an_external_puncture_escape(beyond, inner, n_xy, n_theta):
    """``beyond``: distance past the puncture manifold, ``inner``: fraction of the way to it (x diameter)."""
    # Every transition of the triangle's triad leads to a triad whose normals do not span
    # the plane, so leaving the union is escaping.
    poly, union = _union(TRIANGLE, [(0, 1, 2)])
    grid = sample_h(union, 24)
    ball = inscribed_ball(union, grid, checks=400)
    rng = np.random.default_rng(1)
    found = 0
    for d in rng.normal(size=(12, 3)):
        d = np.abs(d) / np.linalg.norm(d)  # grow the hand
        lo, hi = 0.0, 3.0 * poly.scale
        if union.classify((ball.centre + hi * d)[None, :]).verdict[0] != ESCAPE:
            continue
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            v = union.classify((ball.centre + mid * d)[None, :]).verdict[0]
            lo, hi = (mid, hi) if v == CAGING else (lo, mid)
        inside = ball.centre + inner * lo * d  # inside, by more than the grid resolves
        across = ball.centre + (hi + beyond * poly.scale) * d
        if union.classify(across[None, :]).verdict[0] != ESCAPE:
            continue
        try:
            start = _start(union, across)
        except AssertionError:
            continue
        caged_in, _ = fixed_shape_cage(poly.vertices, inside, _start(union, inside), n_xy=n_xy, n_theta=n_theta)
        caged_out, _ = fixed_shape_cage(poly.vertices, across, start, n_xy=n_xy, n_theta=n_theta)
        assert caged_in
        assert not caged_out, across
        found += 1
        if found == 3:
            break
    assert found >= 2
