"""Fingers anywhere, stretching (``solver.planar.stretch_placement``) against the 4D superlevel grid.

The reference (``reference_stretch.stretch_escape``) starts its grid search from the placement
itself (the joining segments counted) with "one finger on the grid's frame" as infinity, and
knows nothing of the outward cast or of contact space. S(P) must lie in the grid's window, and
the verdict must agree wherever the window does not hold the placement's own opening.
Placements: each shape's target grasp with its fingers pushed 0.1 toward each other, and
seeded random placements in the shape's bounding box.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from solver.errors import GraspError
from solver.planar.stretch import cage2d_stretch
from solver.planar.stretch_placement import cage_stretch_placement
from solver.polygon import normalize_polygon

from .reference_stretch import stretch_escape
from .shapes_stretch import STRETCH_SHAPES

H = 0.25
SLACK = 1e-9
CUP = [(0, 0), (5, 0), (5, 3), (3, 3), (4, 1), (1, 1), (2, 3), (0, 3)]
"""The cup of reference_stretch's example: inner walls lean in, bottom corners 3 apart, escape 6 / sqrt 5."""


def _random(shape, poly, seed: int, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    v = np.asarray(shape.vertices, float)
    lo, hi = v.min(axis=0), v.max(axis=0)
    pts = rng.uniform(lo, hi, size=(40 * count, 2))
    core = shapely.buffer(poly.shape, 1e-6)
    pts = pts[~shapely.contains_xy(core, pts[:, 0], pts[:, 1])]
    pairs = [(pts[2 * i], pts[2 * i + 1]) for i in range(len(pts) // 2)]
    return [(a, b) for a, b in pairs if np.hypot(*(a - b)) > 0.5][:count]


def _pushed_together(shape, poly) -> tuple[np.ndarray, np.ndarray]:
    """The target grasp with its fingers moved toward each other by a quarter of its caging range each
    (selection by the solver, verdict by the grid)."""
    grasp = {"finger1": {"point": list(shape.finger1)}, "finger2": {"point": list(shape.finger2)}}
    res = cage2d_stretch(poly, grasp, trace=False, extent=False)
    f1, f2 = np.asarray(shape.finger1, float), np.asarray(shape.finger2, float)
    delta = min(0.1, 0.25 * (np.hypot(*(f1 - f2)) - res.escape_opening))
    u = (f1 - f2) / np.hypot(*(f1 - f2))
    return f1 - delta * u, f2 + delta * u


@pytest.mark.parametrize("shape", STRETCH_SHAPES, ids=lambda s: s.name)
def test_placements_match_the_superlevel_grid(shape) -> None:
    poly, _ = normalize_polygon(shape.vertices)
    placements = [_pushed_together(shape, poly)] + _random(shape, poly, seed=len(shape.name), count=3)
    caged = 0
    for p1, p2 in placements:
        res = cage_stretch_placement(poly, p1, p2)
        ref = stretch_escape(shape.vertices, p1, p2, H)
        where = (shape.name, p1.tolist(), p2.tolist(), res["escape_opening"], ref)
        assert ref.lower - SLACK <= res["escape_opening"] <= ref.upper + ref.bound + SLACK, where
        assert res["escape_opening"] <= res["opening"] + SLACK
        if ref.upper + ref.bound < res["opening"] - SLACK:
            assert res["caged"], where
        if ref.lower > res["opening"] - SLACK:
            assert not res["caged"], where
        caged += res["caged"]
    assert caged >= 1, shape.name


def test_the_cup_by_hand() -> None:
    """Pushed apart inside the cup the fingers reach its bottom corners (opening 3), which escape at 6 / sqrt 5."""
    poly, _ = normalize_polygon(CUP)
    res = cage_stretch_placement(poly, (1.05, 1.05), (3.95, 1.05))
    assert res["caged"] and res["immobilizing_grasp"]["opening"] == pytest.approx(3.0)
    assert res["escape_opening"] == pytest.approx(6 / 5**0.5, abs=1e-9)
    assert res["first_contact"]["travel"] == pytest.approx(0.025)
    assert all(c["min_opening"] < res["opening"] for c in res["caging_sets"]) and res["caging_sets"]
    outside = cage_stretch_placement(poly, (-0.5, 1.5), (5.5, 1.5))
    assert not outside["caged"] and outside["first_contact"] is None and outside["escape_opening"] == 6.0


def test_bad_placements_are_refused() -> None:
    poly, _ = normalize_polygon(CUP)
    for p1, p2, code in [((2.5, 0.5), (3.0, 2.0), "finger_inside_object"), ((2.0, 2.0), (2.0, 2.0), "bad_grasp")]:
        with pytest.raises(GraspError) as err:
            cage_stretch_placement(poly, p1, p2)
        assert err.value.code == code
