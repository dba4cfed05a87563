"""The planar solver against brute-force references written from the definitions.

First the references are validated on their own (closed-form answers, a
rotated copy under the general bound); then the solver's escape opening is
compared with the free-space reference on every shape of ``shapes.py``, and
the solver without tunnel edges with the contact-space reference.

Seeded random polyominoes (on the grid, two-sided check) and random stars
(off the grid, where only the upper bounds are rigorous) widen the comparison
to shapes nobody designed.

Resolutions: CI uses grid step ``H_CI`` = 1/4 (about a second per shape, error
window 0.71 on the grid); the ``slow`` tests repeat the comparison at
``H_SLOW`` = 1/6 (about 20 s and 0.7 GB per shape, window 0.47). Run them with
``python -m pytest -m slow tests/solver/planar``. ``compare.py`` prints the
comparison as a table.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver.planar import build_merge_tree, cage2d, immobilizing_grasps
from solver.polygon import normalize_polygon

from .reference import (
    ALIGNED_BOUND,
    GENERAL_BOUND,
    contact_space_escape,
    free_space_escape,
    free_space_punctures,
    memoised,
)
from .shapes import LADDER, SHAPES, Shape, by_name, random_polyomino, random_star

H_CI = 0.25
H_SLOW = 1 / 6
DS_CI = 0.05
DS_SLOW = 0.02
SLACK = 1e-9
"""Float slack on comparisons of exact values (object units, shapes of size ~10)."""

CAGED = [s for s in SHAPES if s.caged]


def _rotate(vertices, angle: float, centre=(0.0, 0.0)) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    v = np.asarray(vertices, float) - centre
    return v @ np.array([[c, s], [-s, c]]) + centre


def _free(shape: Shape, h: float = H_CI):
    return memoised(free_space_escape, shape.vertices, shape.finger1, shape.finger2, h)


def _contact(shape: Shape, ds: float = DS_CI) -> float:
    return memoised(contact_space_escape, shape.vertices, shape.finger1, shape.finger2, ds)


def _solve(shape: Shape, **kw):
    poly, _ = normalize_polygon(shape.vertices)
    return cage2d(poly, shape.grasp(), **kw)


# -- the references on their own ------------------------------------------------------------


@pytest.mark.parametrize(
    "vertices, p1, p2",
    [
        ([(0, 0), (4, 0), (4, 4), (0, 4)], (2, 0), (2, 4)),
        ([(0, 0), (6, 0), (6, 2), (0, 2)], (1, 0), (5, 2)),
        ([(0, 0), (5, -1), (8, 2), (7, 6), (3, 8), (-1, 4)], (0, 0), (3.8, 7.6)),
    ],
    ids=["square", "rectangle_diagonal", "hexagon"],
)
def test_reference_convex_escapes_at_its_own_opening(vertices, p1, p2):
    """Convex polygons: sigma_esc equals the grasp's opening (see shapes.CONVEX_HEXAGON)."""
    r = free_space_escape(vertices, p1, p2, H_CI)
    opening = math.dist(p1, p2)
    assert opening - SLACK <= r.value <= opening + r.bound + SLACK


@pytest.mark.parametrize("shape", [s for s in SHAPES if s.closed_form is not None], ids=lambda s: s.name)
def test_reference_reproduces_closed_forms(shape):
    """Hand-derived escape openings lie in the reference's window [value - bound, value]."""
    r = _free(shape)
    assert r.aligned, "closed-form shapes are on the grid, so the tight bound applies"
    assert r.value - r.bound - SLACK <= shape.closed_form <= r.value + SLACK


def test_reference_general_bound_holds_on_a_rotated_shape():
    """Off the grid (rotated by 0.5 rad) the dumbbell's sigma_esc = 5 stays in the general window."""
    shape = by_name("dumbbell_parallel")
    centre = (5.0, 3.0)
    v = _rotate(shape.vertices, 0.5, centre)
    p1, p2 = _rotate([shape.finger1, shape.finger2], 0.5, centre)
    r = free_space_escape(v, p1, p2, H_CI)
    assert not r.aligned
    assert r.bound == pytest.approx(GENERAL_BOUND * H_CI)
    assert r.value - r.bound - SLACK <= shape.closed_form <= r.value + SLACK


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.name)
def test_contact_space_reference_is_never_below_free_space(shape):
    """A path along the boundary is a path in free space: sigma_U >= sigma*."""
    r = _free(shape)
    assert _contact(shape) >= r.value - r.bound - SLACK


def test_contact_space_alone_misses_the_bottle_escape():
    """Independently of the solver: without leaving the boundary the bottle needs 7.5, in free
    space 4.61 -- the gap is far beyond both references' errors (tunnel curves matter)."""
    shape = by_name("bottle_handle")
    u = _contact(shape)
    r = _free(shape)
    assert shape.contact_only - 2 * DS_CI - SLACK <= u <= shape.contact_only + SLACK
    assert r.value + SLACK < u - 2 * DS_CI


# -- the solver against them ----------------------------------------------------------------


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
def test_escape_opening_matches_free_space_reference(shape):
    r = _free(shape)
    res = _solve(shape).to_dict()
    assert res["caged"] is True
    sigma = res["escape_opening"]
    assert sigma is not None
    # sigma* <= reference (rigorous) and reference <= sigma* + bound.
    assert r.value - r.bound - SLACK <= sigma <= r.value + SLACK, (sigma, r)
    # A boundary-only path is a free-space path, so the true answer is also <= sigma_U.
    assert sigma <= _contact(shape) + SLACK
    assert sigma > shape.opening + SLACK, "a caged grasp opens before it escapes"


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.name)
def test_without_tunnels_solver_matches_contact_space_reference(shape):
    """Theorem 2.6.4 without tunnels: the caging graph equals contact space's sublevel sets."""
    res = _solve(shape, tunnels=False).to_dict()
    u = _contact(shape)
    if not shape.caged:
        assert res["caged"] is False
        assert u <= shape.opening + 2 * DS_CI + SLACK
        return
    assert u - 2 * DS_CI - SLACK <= res["escape_opening"] <= u + SLACK


def test_bottle_is_wrong_without_tunnels_and_right_with_them():
    shape = by_name("bottle_handle")
    r = _free(shape)
    with_t = _solve(shape).to_dict()["escape_opening"]
    without = _solve(shape, tunnels=False).to_dict()["escape_opening"]
    assert with_t == pytest.approx(shape.closed_form, abs=SLACK)
    assert without == pytest.approx(shape.contact_only, abs=SLACK)
    # The tunnel-less answer is outside the reference's window; the tunnelled one inside.
    assert without > r.value + SLACK
    assert r.value - r.bound <= with_t <= r.value + SLACK


def test_convex_polygon_has_no_squeezing_cage():
    shape = by_name("convex_hexagon")
    poly, _ = normalize_polygon(shape.vertices)
    assert immobilizing_grasps(poly) == []
    assert build_merge_tree(poly).immobilizing_grasps() == []
    res = _solve(shape).to_dict()
    assert res["caged"] is False
    assert res["escape_opening"] is None and res["caging_sets"] == []
    r = _free(shape)
    assert r.value <= shape.opening + r.bound + SLACK, "the reference agrees: it escapes at its own opening"


@pytest.mark.parametrize(
    "vertices",
    [
        [(0, 0), (6, 0), (6, 2), (0, 2)],
        [(math.cos(2 * math.pi * k / 9), math.sin(2 * math.pi * k / 9)) for k in range(9)],
        [(0, 0), (4, 0), (5, 3), (2, 5), (-1, 2)],
    ],
    ids=["rectangle", "regular_9gon", "pentagon"],
)
def test_convex_polygons_have_no_immobilizing_grasps(vertices):
    """Parallel edges give degenerate minima, but no strict (immobilizing) squeezing grasp."""
    poly, _ = normalize_polygon(vertices)
    assert immobilizing_grasps(poly) == []
    v = np.asarray(vertices, float)
    grasp = {"finger1": {"point": v[0].tolist()}, "finger2": {"point": ((v[2] + v[3]) / 2).tolist()}}
    assert cage2d(poly, grasp).to_dict()["caged"] is False


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
def test_merge_tree_equals_search_on_reference_shapes(shape):
    poly, _ = normalize_polygon(shape.vertices)
    search = cage2d(poly, shape.grasp()).to_dict()
    tree = build_merge_tree(poly).query(shape.grasp()).to_dict()
    assert tree["stats"]["method"] == "merge_tree"
    assert tree["escape_opening"] == pytest.approx(search["escape_opening"], abs=SLACK)
    assert [c["max_opening"] for c in tree["caging_sets"]] == pytest.approx(
        [c["max_opening"] for c in search["caging_sets"]], abs=SLACK
    )


def _most_caged(poly, k: int = 2) -> list[dict]:
    """The k immobilizing grasps whose escape opening exceeds their opening the most."""
    grasps = build_merge_tree(poly).immobilizing_grasps()
    assert grasps, "the seeds are chosen so that the shape has a cage to check"
    return sorted(grasps, key=lambda g: g["opening"] - g["escape_opening"])[:k]


def _point_grasp(g: dict) -> tuple[tuple, tuple, dict]:
    p1, p2 = tuple(g["finger1"]["point"]), tuple(g["finger2"]["point"])
    return p1, p2, {"finger1": {"point": list(p1)}, "finger2": {"point": list(p2)}}


@pytest.mark.parametrize("seed", range(8))
def test_random_polyominoes_match_the_references(seed):
    """Shapes nobody designed: the solver's most caged grasps against both references."""
    v = random_polyomino(seed)
    if v is None:
        pytest.skip("cells touching at a corner only")
    poly, _ = normalize_polygon(v)
    for g in _most_caged(poly):
        p1, p2, grasp = _point_grasp(g)
        r = free_space_escape(poly.vertices, p1, p2, H_CI)
        assert r.aligned
        sigma = cage2d(poly, grasp).to_dict()["escape_opening"]
        assert r.value - r.bound - SLACK <= sigma <= r.value + SLACK
        u = contact_space_escape(poly.vertices, p1, p2, DS_CI)
        assert u - 2 * DS_CI - SLACK <= cage2d(poly, grasp, tunnels=False).to_dict()["escape_opening"] <= u + SLACK


@pytest.mark.parametrize("seed", [0, 3, 9, 10, 12])
def test_random_stars_never_exceed_the_references(seed):
    """Off the grid only the upper bounds are rigorous: sigma_esc <= both references.
    The contact-space comparison without tunnels is two-sided."""
    poly, _ = normalize_polygon(random_star(seed))
    for g in _most_caged(poly):
        p1, p2, grasp = _point_grasp(g)
        sigma = cage2d(poly, grasp).to_dict()["escape_opening"]
        r = free_space_escape(poly.vertices, p1, p2, H_CI)
        u = contact_space_escape(poly.vertices, p1, p2, DS_CI)
        assert sigma <= min(r.value, u) + SLACK
        assert u - 2 * DS_CI - SLACK <= cage2d(poly, grasp, tunnels=False).to_dict()["escape_opening"] <= u + SLACK


def _placements(g: dict) -> list[tuple]:
    """Every placement that makes up a listed grasp: plateau ends, both finger orders."""
    pts = [(g["finger1"]["point"], g["finger2"]["point"])]
    pts += [(p["finger1"]["point"], p["finger2"]["point"]) for p in g.get("plateau", [])]
    return pts + [(b, a) for a, b in pts]


def _caging_sets_against_reference(shape: Shape, h: float) -> None:
    poly, _ = normalize_polygon(shape.vertices)
    res = _solve(shape).to_dict()
    own, others = None, []
    for g in immobilizing_grasps(poly):
        members = _placements(g)
        if any(np.allclose(a, shape.finger1) and np.allclose(b, shape.finger2) for a, b in members):
            own = g
        else:
            others.append(members)
    assert own is not None, "the target grasp is one of the listed immobilizing grasps"
    levels, bound = free_space_punctures(shape.vertices, shape.finger1, shape.finger2, h, others)
    limits = [c["max_opening"] for c in res["caging_sets"]]
    kinds = [c["kind"] for c in res["caging_sets"]]
    assert kinds == ["initial"] + ["intermediate"] * (len(kinds) - 2) + ["maximal"]
    assert len(limits) == len(levels), (limits, levels)
    for sigma, ref in zip(limits, levels):
        assert ref - bound - SLACK <= sigma <= ref + SLACK, (limits, levels)
    assert limits[-1] == pytest.approx(shape.closed_form, abs=SLACK)


def test_caging_set_limits_match_the_reference():
    """Initial, intermediate and maximal sets level by level, from the definition (step 1/2)."""
    _caging_sets_against_reference(LADDER, 0.5)


# -- finer resolution -----------------------------------------------------------------------


@pytest.mark.slow
def test_caging_set_limits_match_the_fine_reference():
    _caging_sets_against_reference(LADDER, H_CI)


@pytest.mark.slow
@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: s.name)
def test_escape_opening_matches_fine_reference(shape):
    r = free_space_escape(shape.vertices, shape.finger1, shape.finger2, H_SLOW)
    assert r.bound == pytest.approx((ALIGNED_BOUND if r.aligned else GENERAL_BOUND) * H_SLOW)
    res = _solve(shape).to_dict()
    if not shape.caged:
        assert res["caged"] is False
        assert r.value <= shape.opening + r.bound + SLACK
        return
    assert r.value - r.bound - SLACK <= res["escape_opening"] <= r.value + SLACK
    u = contact_space_escape(shape.vertices, shape.finger1, shape.finger2, DS_SLOW)
    nt = _solve(shape, tunnels=False).to_dict()["escape_opening"]
    assert u - 2 * DS_SLOW - SLACK <= nt <= u + SLACK
