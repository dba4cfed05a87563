"""Disc fingers from cached merge trees (``solver.planar.disc_trees``).

The tree answer is checked against the lazy search run on the very same approximations (so the
band walk of the merge tree, not the bracket, is what is compared), the certified intervals
against the U-slot closed form and the disc grid of :func:`reference.disc_free_space` (exact
distances to B, no polygonal CB), and the state against itself: an npz round trip answers the
same, and refining never widens an interval.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.errors import GraspError
from solver.planar import build_merge_tree
from solver.planar.disc_trees import DiscTrees, cage_discs_cached, tree_side
from solver.planar.discs import cage_discs, search_side
from solver.polygon import normalize_polygon
from solver.readers2d import read_polygon
from tests.datafiles import WRENCH

from .reference import disc_free_space
from .shapes import by_name
from .strategies import orthogonal_polygons, star_polygons
from .test_discs import C_MOUTH, U_SLOT, _candidates

SLACK = 1e-9
H = 0.25


def _poly(vertices):
    return normalize_polygon(vertices)[0]


def _placements(poly, r: float, seed: int, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Random pairs of free centres (distance to B at least r, at least 2 r apart) around B."""
    rng = np.random.default_rng(seed)
    lo, hi = poly.vertices.min(axis=0) - 3 * r, poly.vertices.max(axis=0) + 3 * r
    pts = rng.uniform(lo, hi, size=(8 * count, 2))
    pts = pts[shapely.distance(shapely.points(pts), poly.shape) >= r * (1 + 1e-6)]
    out = []
    for k in range(len(pts) // 2):
        c1, c2 = pts[2 * k], pts[2 * k + 1]
        if np.hypot(*(c1 - c2)) >= 2 * r * (1 + 1e-6):
            out.append((c1, c2))
    return out[:count]


def _slot_pairs(r: float) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """U slot: one disc in the slot at several heights and offsets, the other below the floor or outside."""
    return [
        ((x, 1 + r + dy), (x2, -r - dz))
        for x in (1.3, 1.5, 1.7)
        for dy in (0.05, 0.8)
        for x2, dz in ((1.5, 0.0), (0.4, 0.3))
    ]


def _wrench():
    return read_polygon(str(WRENCH))[0]


CASES = [
    ("u_slot", lambda: _poly(U_SLOT), 0.1),
    ("c_mouth", lambda: _poly(C_MOUTH), 0.5),
    ("bottle_handle", lambda: _poly(by_name("bottle_handle").vertices), 0.125),
    ("comb_e", lambda: _poly(by_name("comb_e").vertices), 0.125),
    ("wrench", _wrench, None),
]


@pytest.mark.parametrize("name, make, radius", CASES, ids=[c[0] for c in CASES])
def test_tree_walk_equals_the_search_on_the_same_approximations(name, make, radius):
    """Both sides of a state: the band walk of the merge tree gives the search's bottleneck."""
    poly = make()
    r = radius if radius is not None else 0.02 * poly.scale
    trees = DiscTrees.build(poly, r)
    band = 2.0 * r
    pairs = _placements(poly, r, seed=len(name), count=14)
    if name == "u_slot":
        pairs += [(np.array(a), np.array(b)) for a, b in _slot_pairs(r)]
    walked = checked = 0
    for c1, c2 in pairs:
        if not (trees.approx.is_free(c1) and trees.approx.is_free(c2)):
            continue
        for tree in (trees.inner, trees.outer):
            got = tree_side(tree, c1, c2, band)
            want = search_side(tree.poly, c1, c2, band)
            where = (name, c1.tolist(), c2.tolist(), got.bottleneck, want.bottleneck)
            assert got.bottleneck == pytest.approx(want.bottleneck, abs=tree.poly.eps), where
            assert (got.grasp is None) is (want.grasp is None), where
            checked += 1
            walked += got.grasp is not None
    assert checked >= 16, name
    assert walked >= 4, name  # the band walk itself ran, not only the cast


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(star_polygons(), orthogonal_polygons()), st.floats(0.01, 0.2), st.integers(0, 2**16))
def test_tree_walk_equals_the_search_on_random_polygons(vertices, rel_radius, seed):
    """Random polygons, radii and centres: the same bottleneck from the tree as from the search, side by side."""
    poly = _poly(vertices)
    r = rel_radius * poly.scale
    trees = DiscTrees.build(poly, r, steps=16)
    for c1, c2 in _placements(poly, r, seed=seed, count=4):
        if not (trees.approx.is_free(c1) and trees.approx.is_free(c2)):
            continue
        for tree in (trees.inner, trees.outer):
            got = tree_side(tree, c1, c2, 2 * r).bottleneck
            want = search_side(tree.poly, c1, c2, 2 * r).bottleneck
            assert got == pytest.approx(want, abs=tree.poly.eps), (c1.tolist(), c2.tolist())


def test_band_walk_at_zero_band_is_the_diagonal_escape():
    """With the band at the tolerance the band escape is the point fingers' escape opening."""
    for name in ("bottle_handle", "comb_e", "star6"):
        tree = build_merge_tree(_poly(by_name(name).vertices))
        nodes = tree.immobilizing_nodes()
        assert nodes.size, name
        for node in nodes.tolist():
            want = tree.escape_opening(node)
            got, saddle = tree.band_escape(node, tree.poly.eps)
            assert got == pytest.approx(want, abs=tree.poly.eps), (name, node)
            assert saddle is not None


@pytest.mark.parametrize("r", [0.05, 0.2])
def test_u_slot_closed_form_from_the_cached_state(r):
    """sqrt 2 (1 + r) + r lies in the interval; a second query on the returned state is one lookup."""
    poly = _poly(U_SLOT)
    exact = math.sqrt(2) * (1 + r) + r
    res, trees = cage_discs_cached(DiscTrees.build(poly, r), (1.5, 1 + r + 0.05), (1.5, -r))
    assert res.caged is True and res.converged and res.stats["method"] == "merge_tree"
    assert res.escape_opening - SLACK <= exact <= res.escape_opening_upper + SLACK
    assert res.immobilizing_grasp["opening"] == pytest.approx(1 + 2 * r)
    again, same = cage_discs_cached(trees, (1.5, 1 + r + 0.05), (1.5, -r))
    assert same is trees and again.stats["rounds"] == 1 and again.stats["tree_build_s"] == 0.0
    assert (again.escape_opening, again.escape_opening_upper) == (res.escape_opening, res.escape_opening_upper)


def _grid_cases():
    bottle = by_name("bottle_handle")
    c1, c2 = _candidates(bottle, 0.125, seed=len(bottle.name))[0]
    return [
        (bottle.vertices, 0.125, c1, c2),
        (C_MOUTH, 0.5, (4.0, 1.5), (4.0, -0.5)),
        (C_MOUTH, 1.1, (4.0, 7.2), (4.0, -1.2)),
        (U_SLOT, 0.1, (1.5, 1.15), (1.5, -0.1)),
    ]


def test_cached_and_searched_intervals_hold_the_grid_value():
    """lo <= grid value and hi >= grid value - bound, for the tree answer and the search alike."""
    for vertices, r, c1, c2 in _grid_cases():
        poly = _poly(vertices)
        ref = disc_free_space(vertices, r, c1, c2, H)
        cached, _ = cage_discs_cached(DiscTrees.build(poly, r), c1, c2)
        searched = cage_discs(poly, r, c1, c2)
        for res in (cached, searched):
            where = (r, list(c1), list(c2), res.stats["method"], res.escape_opening, res.escape_opening_upper, ref)
            assert res.converged, where
            assert res.escape_opening <= ref.value + SLACK, where
            assert res.escape_opening_upper >= ref.value - ref.bound - SLACK, where
            if ref.caged is not None:
                assert res.caged is ref.caged, where
        assert cached.stats["method"] == "merge_tree"
        # Two certified intervals of one B(P) overlap.
        assert cached.escape_opening <= searched.escape_opening_upper + poly.eps
        assert searched.escape_opening <= cached.escape_opening_upper + poly.eps


def _npz(arrays):
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    with np.load(io.BytesIO(buf.getvalue()), allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _answer(res):
    d = res.to_dict()
    d["stats"] = {k: v for k, v in d["stats"].items() if k not in ("elapsed_s", "tree_build_s")}
    return d


def test_round_trip_through_npz_answers_the_same():
    poly = _poly(by_name("bottle_handle").vertices)
    r = 0.125
    pairs = _placements(poly, r, seed=5, count=6) + list(_candidates(by_name("bottle_handle"), r, seed=13))
    _, trees = cage_discs_cached(DiscTrees.build(poly, r), *pairs[-2])
    assert trees.approx.steps.max() > 32  # a refined state is what gets stored
    loaded = DiscTrees.from_arrays(poly, r, _npz(trees.to_arrays()))
    np.testing.assert_array_equal(loaded.approx.steps, trees.approx.steps)
    for c1, c2 in pairs:
        a, ta = cage_discs_cached(trees, c1, c2, max_rounds=1)
        b, tb = cage_discs_cached(loaded, c1, c2, max_rounds=1)
        assert ta is trees and tb is loaded
        assert _answer(a) == _answer(b)
    with pytest.raises(ValueError):
        DiscTrees.from_arrays(poly, 0.2, _npz(trees.to_arrays()))
    with pytest.raises(ValueError):
        DiscTrees.from_arrays(_poly(U_SLOT), r, _npz(trees.to_arrays()))


def test_a_refined_state_never_widens_an_interval():
    """Steps only double, so P_in grows and P_out shrinks: every interval narrows or stays."""
    poly = _poly(by_name("comb_e").vertices)
    r = 0.125
    coarse = DiscTrees.build(poly, r, steps=16)
    some = coarse.refined(range(0, poly.n, 2))
    every = some.refined(range(poly.n))
    pairs = _placements(poly, r, seed=2, count=10) + list(_candidates(by_name("comb_e"), r, seed=6))
    narrowed = 0
    for c1, c2 in pairs:
        prev = None
        for state in (coarse, some, every):
            res, _ = cage_discs_cached(state, c1, c2, max_rounds=1)
            if prev is not None:
                assert res.escape_opening >= prev.escape_opening - poly.eps
                assert res.escape_opening_upper <= prev.escape_opening_upper + poly.eps
                narrowed += res.interval_width < prev.interval_width - poly.eps
            prev = res
    assert narrowed >= 1


def test_refinement_returns_a_finer_state_that_then_answers_by_lookup():
    poly = _poly(by_name("comb_e").vertices)
    r = 0.125
    c1, c2 = _candidates(by_name("comb_e"), r, seed=6)[0]
    start = DiscTrees.build(poly, r)
    res, finer = cage_discs_cached(start, c1, c2)
    assert res.converged and res.stats["rounds"] > 1 and res.stats["tree_build_s"] > 0.0
    assert finer is not start and (finer.approx.steps >= start.approx.steps).all()
    again, same = cage_discs_cached(finer, c1, c2)
    assert same is finer and again.stats["rounds"] == 1
    assert again.interval_width <= res.tolerance


def test_centre_on_an_arc_falls_back_to_the_search():
    """A disc touching the convex corner (0, 0) in a direction off the angle grid: its centre is inside
    the tangent corner of P_out, so the query runs the search (same answer as cage_discs)."""
    poly = _poly(U_SLOT)
    r = 0.1
    trees = DiscTrees.build(poly, r)
    t = math.radians(200.0)
    c1, c2 = (1.5, 1.15), (r * math.cos(t), r * math.sin(t))
    res, same = cage_discs_cached(trees, c1, c2)
    assert same is trees and res.stats["method"] == "search"
    direct = cage_discs(poly, r, c1, c2)
    assert (res.escape_opening, res.escape_opening_upper) == (direct.escape_opening, direct.escape_opening_upper)
    assert "tangent corner" in res.notes[0]


def test_closed_cavity_and_bad_input_are_refused():
    poly = _poly(C_MOUTH)
    trees = DiscTrees.build(poly, 1.1)
    with pytest.raises(GraspError) as exc:
        cage_discs_cached(trees, (4.0, 3.0), (4.0, -1.1))
    assert exc.value.code == "finger_in_hole"
    with pytest.raises(GraspError) as exc:
        cage_discs_cached(trees, (4.0, 7.2), (1.0, 6.5))
    assert exc.value.code == "finger_inside_object"


def test_refinement_past_the_tree_limit_finishes_with_the_search(monkeypatch):
    """With the limit at the coarse state's size, the refinement cannot build trees: the last rounds search
    the finer approximations, the answer is still certified, and the state returned is the one given."""
    import solver.planar.disc_trees as disc_trees

    poly = _poly(U_SLOT)
    r = 0.1
    coarse = DiscTrees.build(poly, r)
    monkeypatch.setattr(disc_trees, "MAX_TREE_VERTICES", max(coarse.approx.inner.n, coarse.approx.outer.n))
    res, same = cage_discs_cached(coarse, (1.5, 1.15), (1.5, -0.1))
    assert same is coarse and res.stats["method"] == "search" and res.stats["rounds"] > 1
    assert res.converged and any("more than" in note for note in res.notes)
    exact = math.sqrt(2) * (1 + r) + r
    assert res.escape_opening - SLACK <= exact <= res.escape_opening_upper + SLACK
    with pytest.raises(disc_trees.TreesTooLarge):
        coarse.refined(range(poly.n))
