"""Fingers anywhere inside a hole (``cage_placement`` on the hole's boundary) against the 4D free-space grid.

The reference (:func:`reference.free_space_placement` with ``holes``) labels the free space of
the whole object, holes included, and knows nothing of rings, orientation or contact space; the
solver casts the segment against the hole's clockwise boundary and squeezes in the hole's
contact space. Shapes: the holes of ``test_holes.py`` (a mushroom-shaped peninsula, two of
them, the second of two holes), with the stem pinch pulled apart by hand and seeded random
placements in the hole.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from solver.errors import GraspError
from solver.planar import build_merge_tree
from solver.planar.holes import hole_polygon
from solver.planar.placement import cage_placement, object_inside_ring

from .reference import free_space_placement
from .test_holes import FRAME, MUSHROOM, SMALL, TWO_MUSHROOMS

H = 0.5
SLACK = 1e-9
CASES = [
    ("mushroom", FRAME, [MUSHROOM], 0),
    ("two mushrooms", FRAME, [TWO_MUSHROOMS], 0),
    ("second of two holes", [(-1, -1), (7, -1), (7, 7.5), (-1, 7.5)], [SMALL, MUSHROOM], 1),
]


def _random_in_hole(outer, holes, k: int, seed: int, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Seeded placements with both fingers in hole k's free region (not in the object)."""
    rng = np.random.default_rng(seed)
    region = shapely.buffer(shapely.Polygon(holes[k]), -1e-6)
    lo, hi = np.asarray(holes[k], float).min(axis=0), np.asarray(holes[k], float).max(axis=0)
    pts = rng.uniform(lo, hi, size=(40 * count, 2))
    pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]
    return [(pts[2 * i], pts[2 * i + 1]) for i in range(min(count, len(pts) // 2))]


def test_a_holes_boundary_has_the_object_outside_it() -> None:
    poly, _ = hole_polygon(FRAME, [MUSHROOM], 0)
    assert not object_inside_ring(poly)
    outer = hole_polygon(FRAME, [MUSHROOM[::-1]], 0)[0]  # the hole's own orientation does not matter
    assert not object_inside_ring(outer)


@pytest.mark.parametrize("delta, caged", [(0.2, True), (0.55, True), (1.0, False)])
def test_the_stem_pinch_pulled_apart(delta: float, caged: bool) -> None:
    """By hand: the fingers close onto the stem (opening 1), which escapes over the cap at sqrt 5."""
    poly, _ = hole_polygon(FRAME, [MUSHROOM], 0)
    p1, p2 = (2.5 - delta, 1.0), (3.5 + delta, 1.0)
    res = cage_placement(poly, p1, p2)
    assert res.caged is caged
    assert res.immobilizing_grasp["opening"] == pytest.approx(1.0)
    assert res.grasp_escape_opening == pytest.approx(5**0.5, abs=1e-12)
    assert res.escape_opening == pytest.approx(max(1.0 + 2 * delta, 5**0.5), abs=1e-12)
    assert res.first_contact["travel"] == pytest.approx(delta)


def test_a_finger_in_the_peninsula_is_inside_the_object() -> None:
    poly, _ = hole_polygon(FRAME, [MUSHROOM], 0)
    with pytest.raises(GraspError) as err:
        cage_placement(poly, (3.0, 1.0), (1.0, 1.0))
    assert err.value.code == "finger_inside_object"


@pytest.mark.parametrize("name, outer, holes, k", CASES, ids=[c[0] for c in CASES])
def test_placements_in_a_hole_match_the_free_space_reference(name, outer, holes, k) -> None:
    """B(P) within the grid's window, the verdict where the grid is certain, the tree lookup equal to the search."""
    poly, _ = hole_polygon(outer, holes, k)
    tree = build_merge_tree(poly)
    placements = _random_in_hole(outer, holes, k, seed=len(name), count=6)
    # The most caged grasp of the hole with its fingers pulled 0.2 apart along their line.
    g = max((g for g in tree.immobilizing_grasps() if g["escape_opening"] is not None),
            key=lambda g: g["escape_opening"] - g["opening"])
    f1, f2 = np.asarray(g["finger1"]["point"]), np.asarray(g["finger2"]["point"])
    u = (f1 - f2) / np.hypot(*(f1 - f2))
    placements.append((f1 + 0.2 * u, f2 - 0.2 * u))
    checked_caged = 0
    for p1, p2 in placements:
        res = cage_placement(poly, p1, p2)
        ref = free_space_placement(outer, p1, p2, H, holes=holes)
        where = (name, p1.tolist(), p2.tolist(), res.escape_opening, ref)
        assert ref.value - ref.bound - SLACK <= res.escape_opening <= ref.value + SLACK, where
        if ref.caged is not None:
            assert res.caged is ref.caged, where
        checked_caged += bool(res.caged)
        looked_up = cage_placement(poly, p1, p2, tree=tree)
        assert looked_up.caged is res.caged
        assert looked_up.escape_opening == pytest.approx(res.escape_opening, abs=SLACK)
    assert checked_caged >= 1
