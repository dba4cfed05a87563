"""Stretching cages (thesis Section 2.11) against the 4D free-space reference and by definition.

The reference (``reference_stretch.py``) labels superlevel sets of the finger distance on the
4D occupancy grid of free finger placements, with "one finger on the grid box's frame" as
infinity; it knows nothing of contact space or the graph. The solver's escape opening must lie
in the reference's window ``[lower, upper + bound]`` on every shape of ``shapes_stretch.py``;
its immobilizing grasps must be those found by brute force from the definition; its caging-set
limits must match the reference's level by level. ``C131`` shows that the thesis's modified
graph is not superlevel equivalent to contact space. Metamorphic relations (rigid motions,
mirror, scale, start vertex) and hypothesis-generated polygons complete the checks.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.planar.contact import ContactSpace
from solver.planar.stretch import cage2d_stretch, stretch_table_for, stretching_grasps
from solver.polygon import normalize_polygon

from .reference import memoised
from .reference_stretch import contact_superlevel_joined, stretch_escape, stretch_punctures, stretching_by_definition
from .shapes_stretch import C131, C138, CUP45, STRETCH_SHAPES, random_c_shape, stretch_by_name
from .strategies import orthogonal_polygons, star_polygons

H = 0.25
SLACK = 1e-9


def _solve(vertices, p1, p2, **kw):
    poly, _ = normalize_polygon(vertices)
    return cage2d_stretch(poly, {"finger1": {"point": list(p1)}, "finger2": {"point": list(p2)}}, **kw)


def _ref(shape):
    return memoised(stretch_escape, shape.vertices, shape.finger1, shape.finger2, H)


def _pairs(grasps) -> set[tuple]:
    return {tuple(sorted((tuple(np.round(a, 6)), tuple(np.round(b, 6))))) for a, b in grasps}


@pytest.mark.parametrize("shape", STRETCH_SHAPES, ids=lambda s: s.name)
def test_escape_opening_matches_free_space_reference(shape):
    res = _solve(shape.vertices, shape.finger1, shape.finger2)
    ref = _ref(shape)
    assert res.grasp_caged
    assert ref.lower - SLACK <= res.escape_opening <= ref.upper + ref.bound + SLACK
    if shape.closed_form is not None:
        assert res.escape_opening == pytest.approx(shape.closed_form, abs=1e-9)
        assert ref.lower - SLACK <= shape.closed_form <= ref.upper + ref.bound


@pytest.mark.parametrize("shape", STRETCH_SHAPES, ids=lambda s: s.name)
def test_stretching_grasps_are_those_of_the_definition(shape):
    poly, _ = normalize_polygon(shape.vertices)
    found = stretching_grasps(poly)
    solver = _pairs((np.array(g["finger1"]["point"]), np.array(g["finger2"]["point"])) for g in found)
    assert solver == _pairs(stretching_by_definition(shape.vertices))
    assert all(g["escape_opening"] < g["opening"] for g in found)


def test_caging_set_limits_match_the_reference_level_by_level():
    shape = C138
    res = _solve(shape.vertices, shape.finger1, shape.finger2)
    own = _pairs([(np.array(shape.finger1, float), np.array(shape.finger2, float))])
    others = [[(a, b), (b, a)] for a, b in stretching_by_definition(shape.vertices) if _pairs([(a, b)]) != own]
    levels, bound = stretch_punctures(shape.vertices, shape.finger1, shape.finger2, H, others)
    solver = [c["min_opening"] for c in res.caging_sets]
    assert len(solver) >= 2
    # The grid may resolve two close punctures as one level; each solver level lies in the window of
    # the grid level at or below which it falls.
    for value in solver:
        assert any(lo - SLACK <= value <= up + bound + SLACK for lo, up in levels)
    assert levels[-1][0] - SLACK <= res.escape_opening <= levels[-1][1] + bound + SLACK


@pytest.mark.parametrize(
    "vertices, p1, p2",
    [
        ([(0, 0), (4, 0), (4, 4), (0, 4)], (2, 0), (2, 4)),
        ([(0, 0), (5, -1), (8, 2), (7, 6), (3, 8), (-1, 4)], (0, 0), (7, 6)),
    ],
    ids=["square", "hexagon"],
)
def test_reference_convex_escapes_at_its_own_opening(vertices, p1, p2):
    """Round a convex polygon each finger can move straight away from the other to infinity."""
    ref = stretch_escape(vertices, p1, p2, H)
    opening = math.dist(p1, p2)
    assert ref.lower - SLACK <= opening <= ref.upper + ref.bound


@pytest.mark.parametrize("name", ["cup45", "vase45"])
def test_reference_is_within_two_grid_diagonals_of_the_closed_forms(name):
    shape = stretch_by_name(name)
    ref = _ref(shape)
    assert ref.upper - ref.lower < 0.02
    assert ref.lower - SLACK <= shape.closed_form <= ref.upper + 2 * math.sqrt(2) * H


def test_thesis_graph_is_not_superlevel_equivalent_to_contact_space():
    shape = C131
    poly, _ = normalize_polygon(shape.vertices)
    space = ContactSpace(poly)
    exact = _solve(shape.vertices, shape.finger1, shape.finger2)
    thesis = _solve(shape.vertices, shape.finger1, shape.finger2, edges="thesis")
    grasp = exact.immobilizing_grasp
    # The grasp is immobilizing by the definition, so it is caged for openings just below its own.
    assert _pairs([(np.array(grasp["finger1"]["point"]), np.array(grasp["finger2"]["point"]))]) <= _pairs(
        stretching_by_definition(shape.vertices)
    )
    assert exact.escape_opening < grasp["opening"] - 0.3
    # The thesis graph reports an escape at the grasp's own opening: no cage at all.
    assert thesis.escape_opening == pytest.approx(grasp["opening"], abs=1e-9)
    assert not thesis.grasp_caged
    # Its first step is the edge from the grasp's corner node to the foot on the far side of their
    # rectangle; in contact space they are apart at every level above 6.34 (sampled at 6.3, ds 0.02).
    foot = space.node(2, 10, 17)
    x1, y1, x2, y2 = space.points(foot)
    assert min(space.value(foot), grasp["opening"]) > 6.5
    joined = contact_superlevel_joined(
        shape.vertices, (grasp["finger1"]["point"], grasp["finger2"]["point"]), ((x1, y1), (x2, y2)), 6.3, 0.02
    )
    assert not joined
    ref = _ref(shape)
    assert ref.lower - SLACK <= exact.escape_opening


def test_thesis_graph_never_reports_a_smaller_escape_than_the_exact_graph():
    """The thesis graph has every edge of the skeleton's paths (it only adds), so max-min can only rise."""
    for shape in STRETCH_SHAPES:
        a = _solve(shape.vertices, shape.finger1, shape.finger2)
        b = _solve(shape.vertices, shape.finger1, shape.finger2, edges="thesis")
        assert b.escape_opening >= a.escape_opening - SLACK


def _transformed(vertices, angle=0.0, mirror=False, scale=1.0, shift=(0.0, 0.0), roll=0):
    v = np.asarray(vertices, float)
    if mirror:
        v = v * np.array([-1.0, 1.0])
    c, s = math.cos(angle), math.sin(angle)
    v = v @ np.array([[c, s], [-s, c]]) * scale + np.asarray(shift)
    return np.roll(v, roll, axis=0)


def _spectrum(vertices) -> list[tuple[float, float, tuple]]:
    poly, _ = normalize_polygon(vertices)
    return sorted((g["opening"], g["escape_opening"], tuple(g["punctures"])) for g in stretching_grasps(poly))


@pytest.mark.parametrize("name", ["cup45", "c_lips_stretch", "c138"])
@pytest.mark.parametrize(
    "kw",
    [
        {"angle": 0.7, "shift": (3.0, -2.0)},
        {"mirror": True},
        {"scale": 2.5},
        {"roll": 3},
        {"angle": -2.1, "mirror": True, "scale": 0.3, "roll": 5},
    ],
    ids=["rigid", "mirror", "scale", "start_vertex", "all"],
)
def test_metamorphic_relations(name, kw):
    shape = stretch_by_name(name)
    base = _spectrum(shape.vertices)
    moved = _spectrum(_transformed(shape.vertices, **kw))
    k = kw.get("scale", 1.0)
    assert len(moved) == len(base) and base
    for (o1, e1, p1), (o2, e2, p2) in zip(base, moved):
        assert o2 == pytest.approx(k * o1, rel=1e-9)
        assert e2 == pytest.approx(k * e1, rel=1e-9)
        assert p2 == pytest.approx(tuple(k * p for p in p1), rel=1e-9)


def test_swapping_the_fingers_changes_nothing():
    shape = CUP45
    a = _solve(shape.vertices, shape.finger1, shape.finger2)
    b = _solve(shape.vertices, shape.finger2, shape.finger1)
    assert a.escape_opening == pytest.approx(b.escape_opening, abs=1e-12)


def test_a_start_off_the_grasp_opens_onto_it():
    shape = CUP45
    res = _solve(shape.vertices, (2, 1), (4.5, 1.5))
    assert res.opened and res.grasp_caged
    assert res.immobilizing_grasp["opening"] == pytest.approx(4.0)
    assert res.escape_opening == pytest.approx(math.sqrt(10.0))


def test_convex_polygon_has_no_stretching_grasp():
    poly, _ = normalize_polygon([(0, 0), (5, -1), (8, 2), (7, 6), (3, 8), (-1, 4)])
    assert stretching_grasps(poly) == []
    assert stretch_table_for(ContactSpace(poly)).candidates.size == 0


PROPERTY = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _check_ordered(vertices) -> None:
    poly, _ = normalize_polygon(vertices)
    for g in stretching_grasps(poly):
        assert g["escape_opening"] is not None
        assert g["escape_opening"] < g["opening"]
        p = g["punctures"]
        assert all(a > b for a, b in itertools.pairwise(p))
        assert p[-1] == g["escape_opening"]
        res = cage2d_stretch(poly, {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}})
        assert [c["min_opening"] for c in res.caging_sets] == p
        for c in res.caging_sets:
            for name in ("finger1", "finger2"):
                iv = c["extent"][name]
                assert all(lo <= hi for lo, hi in iv) and all(a[1] < b[0] for a, b in itertools.pairwise(iv))


@st.composite
def c_shapes(draw) -> np.ndarray:
    """C shapes (a thick ring with a mouth and a jagged inner wall): cavities hold stretching grasps."""
    gap = draw(st.floats(0.3, 0.9))
    # Six or more outer vertices keep every outer chord outside the inner wall (radius 4.8).
    n_out, n_in = draw(st.integers(6, 10)), draw(st.integers(3, 14))
    t_out = np.linspace(gap, 2 * math.pi - gap, n_out)
    t_in = np.linspace(2 * math.pi - gap, gap, n_in + 2)
    r_out = np.array(draw(st.lists(st.floats(6.0, 7.0), min_size=n_out, max_size=n_out)))
    r_in = np.array(draw(st.lists(st.floats(2.5, 4.8), min_size=n_in + 2, max_size=n_in + 2)))
    outer = np.column_stack([r_out * np.cos(t_out), r_out * np.sin(t_out)])
    inner = np.column_stack([r_in * np.cos(t_in), r_in * np.sin(t_in)])
    scale = 10.0 ** draw(st.integers(-2, 2))
    return scale * np.concatenate([outer, inner])


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(c_shapes())
def test_random_c_shapes_never_crash_and_grasps_are_those_of_the_definition(vertices):
    _check_ordered(vertices)
    poly, _ = normalize_polygon(vertices)
    found = stretching_grasps(poly)
    solver = _pairs((np.array(g["finger1"]["point"]), np.array(g["finger2"]["point"])) for g in found)
    assert solver == _pairs(stretching_by_definition(poly.vertices))


def test_c_shape_strategy_produces_stretching_grasps():
    """The strategy above is not vacuous: its simplest examples already hold stretching grasps."""
    example = 0
    for seed in range(5):
        poly, _ = normalize_polygon(random_c_shape(seed))
        example += len(stretching_grasps(poly))
    assert example > 0


@PROPERTY
@given(star_polygons())
def test_random_star_polygons_never_crash_and_openings_are_ordered(vertices):
    _check_ordered(vertices)


@PROPERTY
@given(orthogonal_polygons())
def test_random_orthogonal_polygons_never_crash_and_openings_are_ordered(vertices):
    _check_ordered(vertices)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_random_c_shapes_match_the_reference(seed):
    v = random_c_shape(seed)
    for a, b in stretching_by_definition(v)[:2]:
        res = _solve(v, a, b)
        ref = stretch_escape(v, a, b, H)
        assert ref.lower - SLACK <= res.escape_opening <= ref.upper + ref.bound + SLACK


def _rectangle_edge_failures(rng: np.random.Generator, grid: int = 121) -> tuple[set, set]:
    """Thesis edges of one random rectangle that are not superlevel paths inside it, and the skeleton's.

    Two random non-crossing segments a (finger 1) and b (finger 2); d sampled on the rectangle;
    an edge (u, v) is a superlevel path at level min(d(u), d(v)) when u and v are in one component
    of the sampled ``{d >= level - 0.02}`` (the slack covers the sampling). Corners A (a0, b0),
    B (a1, b0), C (a1, b1), D (a0, b1); feet F1 on AB, F2 on BC, F3 on CD, F4 on DA.
    """
    from scipy import ndimage

    def cross(p, q):
        return float(p[0] * q[1] - p[1] * q[0])

    while True:
        a0, a1, b0, b1 = rng.uniform(-3, 3, (4, 2))
        den = cross(a1 - a0, b1 - b0)
        if abs(den) < 1e-12:
            continue
        t = cross(b0 - a0, b1 - b0) / den
        u = cross(b0 - a0, a1 - a0) / den
        if not (0 < t < 1 and 0 < u < 1):
            break
    s = np.linspace(0, 1, grid)
    pa, pb = a0 + s[:, None] * (a1 - a0), b0 + s[:, None] * (b1 - b0)
    d = np.hypot(pa[:, None, 0] - pb[None, :, 0], pa[:, None, 1] - pb[None, :, 1])
    last = grid - 1
    nodes = {"A": (0, 0), "B": (last, 0), "C": (last, last), "D": (0, last)}
    side_of = {}
    for name, q, p0, p1, side, at in (
        ("F1", b0, a0, a1, "AB", lambda k: (k, 0)),
        ("F2", a1, b0, b1, "BC", lambda k: (last, k)),
        ("F3", b1, a0, a1, "CD", lambda k: (k, last)),
        ("F4", a0, b0, b1, "DA", lambda k: (0, k)),
    ):
        f = float(np.dot(q - p0, p1 - p0) / np.dot(p1 - p0, p1 - p0))
        if 0.05 < f < 0.95:
            nodes[name] = at(round(f * last))
            side_of[name] = side
    sides = {"AB", "BC", "CD", "DA"}
    thesis, skeleton = set(), set()
    names = sorted(nodes)
    for i, u in enumerate(names):
        for v in names[i + 1 :]:
            pair = "".join(sorted(u + v))
            level = min(d[nodes[u]], d[nodes[v]])
            labels, _ = ndimage.label(d >= level - 0.02)
            bad = labels[nodes[u]] != labels[nodes[v]]
            corners = u in "ABCD" and v in "ABCD"
            side = {"AB": "AB", "BC": "BC", "CD": "CD", "AD": "DA"}.get(pair) if corners else None
            if corners and (pair in ("AC", "BD") or side in side_of.values()):
                continue  # removed by the thesis
            if bad:
                thesis.add((u, v))
            # Skeleton edges: consecutive nodes along one side.
            on_side = {side} if side else set()
            for x, y in ((u, v), (v, u)):
                if x in "ABCD" and y in side_of and x in side_of[y]:
                    on_side.add(side_of[y])
            if on_side & sides and bad:
                skeleton.add((u, v))
    return thesis, skeleton


def test_thesis_edges_that_fail_in_a_rectangle_are_corner_to_foot_off_the_corners_sides():
    rng = np.random.default_rng(1)
    failures = set()
    for _ in range(150):
        thesis, skeleton = _rectangle_edge_failures(rng)
        assert not skeleton
        failures |= thesis
    assert failures, "no failing thesis edge in 150 rectangles"
    for u, v in failures:
        corner, foot = (u, v) if u in "ABCD" else (v, u)
        assert corner in "ABCD" and foot.startswith("F")
        side = {"F1": "AB", "F2": "BC", "F3": "CD", "F4": "DA"}[foot]
        assert corner not in side
