"""Is the start placement caged at its own opening? (issue 16, item 1)

By definition (docs/design.md#free-space-placements) a placement P on the boundary is caged
when its bottleneck B(P) -- the least, over paths to the coincident-finger
set, of the largest opening on the path -- exceeds its own opening |P|. The
solver reports ``caged`` (the start), ``grasp_caged`` (the grasp it squeezes
onto) and ``caged_below`` (that grasp's escape opening); its implied
bottleneck is ``max(|P|, caged_below)``.

* Against the independent 4D free-space grid reference (written from the
  definition, ``reference.free_space_escape`` from the start placement
  itself): the solver's bottleneck lies in the reference's window, and the
  start is caged exactly when that bottleneck exceeds |P|.
* Properties on hypothesis polygons: every placement reported caged has an
  opening below its escape opening; a caged grasp whose start is below its
  escape opening is a caged start; the merge tree agrees with the search.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.planar import build_merge_tree, cage2d
from solver.polygon import normalize_polygon

from .reference import free_space_escape
from .shapes import by_name
from .strategies import orthogonal_polygons, star_polygons

H = 0.25
SLACK = 1e-9


def _boundary_grid_points(vertices, h: float) -> np.ndarray:
    """Points on the boundary at multiples of ``h`` along each (axis-parallel) edge."""
    v = np.asarray(vertices, dtype=float)
    out = []
    for a, b in zip(v, np.roll(v, -1, axis=0)):
        k = int(round(np.linalg.norm(b - a) / h))
        out.extend(a + (b - a) * t for t in np.arange(k) / k)
    return np.asarray(out)


def _solver_bottleneck(res: dict) -> float:
    opening = res["start"]["opening"]
    return max(opening, res["caged_below"]) if res["grasp_caged"] else opening


@pytest.mark.parametrize("name", ["c_lips", "comb_e"])
def test_start_verdict_matches_the_free_space_reference(name):
    shape = by_name(name)
    poly, _ = normalize_polygon(shape.vertices)
    pts = _boundary_grid_points(shape.vertices, H)
    rng = np.random.default_rng(16)
    decided_caged = decided_free = 0
    pairs = [(shape.finger1, shape.finger2)] + [tuple(pts[rng.choice(len(pts), 2, replace=False)]) for _ in range(10)]
    for p1, p2 in pairs:
        res = cage2d(poly, {"finger1": {"point": list(p1)}, "finger2": {"point": list(p2)}}, trace=False).to_dict()
        opening = math.dist(p1, p2)
        assert res["start"]["opening"] == pytest.approx(opening, abs=SLACK)
        ref = free_space_escape(shape.vertices, p1, p2, H)
        b = _solver_bottleneck(res)
        assert ref.value - ref.bound - SLACK <= b <= ref.value + SLACK, (p1, p2, b, ref.value)
        assert res["caged"] == (b > opening + poly.eps), (p1, p2)
        if ref.value - ref.bound > opening + SLACK:
            assert res["caged"], (p1, p2)  # the reference proves B(P) > |P|
            decided_caged += 1
        if not res["caged"]:
            decided_free += 1
    assert decided_caged >= 1 and decided_free >= 1, "the sample must exercise both verdicts"


def test_a_start_above_the_escape_opening_is_not_caged():
    """c_lips: the lower-jaw grasp escapes at 2.5; a start on the jaw at opening 3.354 is not caged."""
    poly, _ = normalize_polygon(by_name("c_lips").vertices)
    above = cage2d(poly, {"finger1": {"point": [3, 1.5]}, "finger2": {"point": [6, 0]}}).to_dict()
    assert above["grasp_caged"] and not above["caged"]
    assert above["caged_below"] == pytest.approx(2.5)
    assert any("not below the escape opening" in n for n in above["notes"])
    below = cage2d(poly, {"finger1": {"point": [3, 1.5]}, "finger2": {"point": [4, 0]}}).to_dict()
    assert below["caged"] and below["caged_below"] == pytest.approx(2.5)
    tree = build_merge_tree(poly)
    for res, spec in ((above, ([3, 1.5], [6, 0])), (below, ([3, 1.5], [4, 0]))):
        looked_up = tree.query({"finger1": {"point": spec[0]}, "finger2": {"point": spec[1]}}).to_dict()
        assert (looked_up["caged"], looked_up["grasp_caged"]) == (res["caged"], res["grasp_caged"])
        assert looked_up["caged_below"] == pytest.approx(res["caged_below"])


any_polygon = st.one_of(star_polygons(), orthogonal_polygons())


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(any_polygon, st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=5))
def test_every_caged_placement_is_below_its_escape_opening(v, params):
    poly, _ = normalize_polygon(v)
    tree = build_merge_tree(poly)
    for u1, u2 in params:
        spec = {"finger1": {"s": u1 * poly.perimeter}, "finger2": {"s": u2 * poly.perimeter}}
        res = cage2d(poly, spec, trace=False).to_dict()
        opening = res["start"]["opening"]
        if res["caged"]:
            assert res["grasp_caged"]
            assert opening < res["escape_opening"] - poly.eps
            assert res["caged_below"] == res["escape_opening"]
        elif res["grasp_caged"]:
            assert opening >= res["escape_opening"] - poly.eps
        looked_up = tree.query(spec, extent=False).to_dict()
        assert looked_up["caged"] == res["caged"] and looked_up["grasp_caged"] == res["grasp_caged"]
