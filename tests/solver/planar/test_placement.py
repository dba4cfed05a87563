"""Fingers anywhere (``solver.planar.placement``) against the 4D free-space grid.

The reference (:func:`reference.free_space_placement`) decides B(P) from its
definition, independently of the straight-line cast and the contact-space
graph. Placements per shape: the target grasp with both fingers pulled back
along their line (caged or not depending on how far), and seeded random
placements in the grid box, of which the solver's answer picks up to two
caged and one uncaged to check (selection by the solver, verdict by the grid).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from solver.errors import GraspError
from solver.planar import build_merge_tree, cage2d
from solver.planar.placement import cage_placement, segment_entry
from solver.polygon import normalize_polygon

from .reference import free_space_placement
from .shapes import SHAPES, Shape, by_name

H = 0.25
SLACK = 1e-9
U_SLOT = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]


def _poly(vertices):
    return normalize_polygon(vertices)[0]


def _pulled_back(shape: Shape, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """The target grasp with each finger moved ``delta`` away from the other."""
    f1, f2 = np.asarray(shape.finger1, float), np.asarray(shape.finger2, float)
    u = (f1 - f2) / np.hypot(*(f1 - f2))
    return f1 + delta * u, f2 - delta * u


def _random_placements(shape: Shape, poly, seed: int, count: int = 300):
    """Seeded placements in the bounding box grown by 1, both fingers outside the interior."""
    rng = np.random.default_rng(seed)
    v = np.asarray(shape.vertices, float)
    lo, hi = v.min(axis=0) - 1.0, v.max(axis=0) + 1.0
    pts = rng.uniform(lo, hi, size=(4 * count, 2))
    core = shapely.buffer(poly.shape, -1e-6)
    pts = pts[~shapely.contains_xy(core, pts[:, 0], pts[:, 1])]
    return [(pts[2 * k], pts[2 * k + 1]) for k in range(min(count, len(pts) // 2))]


def _chosen(shape: Shape) -> list[tuple[np.ndarray, np.ndarray]]:
    poly = _poly(shape.vertices)
    out = [_pulled_back(shape, d) for d in (0.1, 0.6)]
    caged, free = [], []
    for p1, p2 in _random_placements(shape, poly, seed=len(shape.name)):
        res = cage_placement(poly, p1, p2)
        (caged if res.caged else free).append((p1, p2))
    return out + caged[:2] + free[:1]


# -- the cast on its own ------------------------------------------------------------------


def test_segment_entry_through_the_slot_floor():
    poly = _poly(U_SLOT)
    t_in, t_out = segment_entry(poly, np.array([1.5, 2.0]), np.array([1.5, -1.0]))
    assert t_in == pytest.approx(1 / 3) and t_out == pytest.approx(2 / 3)


@pytest.mark.parametrize(
    "p1, p2",
    [((-1, 4), (4, 4)), ((-1, 1), (1, -1)), ((0, -1), (0, 4)), ((1, 1), (2, 1)), ((1.5, 2), (1.5, 2))],
    ids=["above", "touching_a_corner", "along_an_edge", "along_the_slot_floor", "same_point"],
)
def test_segment_entry_free_segments(p1, p2):
    """Touching a vertex or running along an edge stays in free space (the fingers meet)."""
    poly = _poly(U_SLOT)
    assert segment_entry(poly, np.array(p1, float), np.array(p2, float)) is None
    res = cage_placement(poly, p1, p2)
    assert res.caged is False and res.first_contact is None
    assert res.escape_opening == pytest.approx(math.dist(p1, p2))


def test_segment_entry_through_a_concave_corner_then_out_and_in_again():
    """Two pieces of interior on the line: first entry and last exit are reported."""
    poly = _poly(U_SLOT)
    t_in, t_out = segment_entry(poly, np.array([-1.0, 2.0]), np.array([4.0, 2.0]))
    assert t_in == pytest.approx(0.2) and t_out == pytest.approx(0.8)


def test_finger_inside_is_refused():
    poly = _poly(U_SLOT)
    with pytest.raises(GraspError) as exc:
        cage_placement(poly, (0.5, 0.5), (1.5, 2))
    assert exc.value.code == "finger_inside_object" and exc.value.location["finger"] == 1
    with pytest.raises(GraspError) as exc:
        cage_placement(poly, (1.5, 2), (float("nan"), 0))
    assert exc.value.code == "bad_grasp"


def test_first_contact_is_the_finger_that_travels_less():
    poly = _poly(U_SLOT)
    res = cage_placement(poly, (1.5, 1.2), (1.5, -0.1))
    assert res.first_contact["finger"] == 2 and res.first_contact["travel"] == pytest.approx(0.1)
    assert res.contact["finger1"]["point"] == pytest.approx((1.5, 1.0))
    assert res.contact["finger2"]["point"] == pytest.approx((1.5, 0.0))
    swapped = cage_placement(poly, (1.5, -0.1), (1.5, 1.2))
    assert swapped.first_contact["finger"] == 1
    assert swapped.escape_opening == pytest.approx(res.escape_opening)


def test_placement_on_the_boundary_is_the_contact_space_query():
    """Fingers already at an immobilizing grasp: B(P) = sigma_esc of that grasp."""
    for shape in (s for s in SHAPES if s.caged):
        poly = _poly(shape.vertices)
        res = cage_placement(poly, shape.finger1, shape.finger2)
        ref = cage2d(poly, shape.grasp())
        assert res.caged is True, shape.name
        assert res.escape_opening == pytest.approx(ref.escape_opening, abs=SLACK)
        assert res.first_contact["travel"] == pytest.approx(0.0, abs=1e-9)


def test_caged_exactly_below_the_grasp_escape_opening():
    """Pulling the fingers of the U slot back: caged iff the opening stays below sqrt 2."""
    poly = _poly(U_SLOT)
    for delta, caged in ((0.1, True), (0.2, True), (0.21, False), (0.5, False)):
        res = cage_placement(poly, (1.5, 1 + delta), (1.5, -delta))
        assert res.caged is caged, delta
        assert res.grasp_escape_opening == pytest.approx(math.sqrt(2))
        assert res.escape_opening == pytest.approx(max(1 + 2 * delta, math.sqrt(2)))
        assert all(c["max_opening"] > 1 + 2 * delta for c in res.caging_sets)
        assert bool(res.caging_sets) is caged


# -- metamorphic relations --------------------------------------------------------------------


@pytest.mark.parametrize("shape", [by_name("bottle_handle"), by_name("comb_e"), by_name("star6")], ids=lambda s: s.name)
def test_rigid_motion_scaling_and_swap(shape):
    poly = _poly(shape.vertices)
    angle, scale, shift = 0.7, 2.5, np.array([3.0, -1.0])
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])

    def move(p):
        return scale * (rot @ np.asarray(p, float)) + shift

    moved = _poly([move(p) for p in shape.vertices])
    for p1, p2 in _chosen(shape):
        a = cage_placement(poly, p1, p2)
        b = cage_placement(moved, move(p1), move(p2))
        c = cage_placement(poly, p2, p1)
        assert a.caged is b.caged is c.caged
        assert b.escape_opening == pytest.approx(scale * a.escape_opening, rel=1e-9)
        assert c.escape_opening == pytest.approx(a.escape_opening, rel=1e-12)


# -- against the free-space reference ---------------------------------------------------------


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.name)
def test_placements_match_the_free_space_reference(shape):
    """B(P) in the reference window, the verdict where the grid is certain, and the grasp reached
    in P's sublevel component; the merge tree lookup gives the same answer as the search."""
    poly = _poly(shape.vertices)
    tree = build_merge_tree(poly)
    for p1, p2 in _chosen(shape):
        res = cage_placement(poly, p1, p2)
        g = res.immobilizing_grasp
        grasps = [(g["finger1"]["point"], g["finger2"]["point"])] if res.caged else []
        ref = free_space_placement(shape.vertices, p1, p2, H, grasps)
        where = (shape.name, p1.tolist(), p2.tolist(), res.escape_opening, ref)
        assert ref.value - ref.bound - SLACK <= res.escape_opening <= ref.value + SLACK, where
        if ref.caged is not None:
            assert res.caged is ref.caged, where
        assert all(j is not False for j in ref.joins), where
        looked_up = cage_placement(poly, p1, p2, tree=tree)
        assert looked_up.caged is res.caged
        assert looked_up.escape_opening == pytest.approx(res.escape_opening, abs=SLACK)
        assert looked_up.stats["method"] == "merge_tree"
