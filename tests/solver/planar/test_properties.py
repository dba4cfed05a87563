"""Property tests of the planar solver on hypothesis-generated polygons.

* Random simple polygons (star-shaped with concavities, orthogonal unions of
  cells full of parallel edges and ties) and random point lists never crash
  the solver: the only exceptions allowed are ``CagingError`` subclasses.
* Openings are ordered: sigma_0 <= sigma_1 <= ... <= sigma_esc.
* Every reported immobilizing grasp is, from the definitions, a squeezing
  local minimum of d: sampled nearby boundary placements are never closer,
  and each finger's straight move toward the other enters the object.
* Merge-tree answers equal search answers, also after an npz-style round trip.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from schemas.cage2d import Cage2DResult, CriticalGrasp2D
from solver.errors import CagingError
from solver.planar import MergeTree, build_merge_tree, cage2d, immobilizing_grasps
from solver.polygon import normalize_polygon

from .reference import immobilizing_by_definition
from .strategies import orthogonal_polygons, star_polygons
from .shapes import LADDER, SHAPES, by_name

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
REL = 1e-9
"""Relative slack (of the object's size) for comparisons of computed distances."""


# -- polygons ---------------------------------------------------------------------------------


point_lists = st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=0, max_size=12).map(np.asarray)
any_polygon = st.one_of(star_polygons(), orthogonal_polygons())


@st.composite
def finger_specs(draw, n: int, perimeter: float, points: np.ndarray) -> dict:
    kind = draw(st.sampled_from(["point", "s", "vertex", "edge", "far_point"]))
    if kind == "point":
        k = draw(st.integers(0, len(points) - 1))
        return {"point": points[k].tolist()}
    if kind == "far_point":
        return {"point": [float(draw(st.floats(-1e4, 1e4))), float(draw(st.floats(-1e4, 1e4)))]}
    if kind == "s":
        return {"s": draw(st.floats(-2 * perimeter, 2 * perimeter))}
    return {kind: draw(st.integers(0, n + 2))}


def _boundary_points(v: np.ndarray, k: int = 16) -> np.ndarray:
    """Vertices and interior points of the edges (where finger points may land)."""
    t = np.linspace(0.0, 1.0, k, endpoint=False)[:, None, None]
    return (v[None] + t * (np.roll(v, -1, axis=0) - v)[None]).reshape(-1, 2)


def _point_at(v: np.ndarray, s: float) -> np.ndarray:
    """Boundary point at arc length s from vertex 0 (counter-clockwise ring v)."""
    e = np.roll(v, -1, axis=0) - v
    lengths = np.hypot(e[:, 0], e[:, 1])
    starts = np.concatenate([[0.0], np.cumsum(lengths)])
    s = float(np.mod(s, starts[-1]))
    i = min(int(np.searchsorted(starts, s, side="right")) - 1, len(v) - 1)
    return v[i] + (s - starts[i]) / lengths[i] * e[i]


def _room(v: np.ndarray, s: float) -> float:
    """How far a finger at s may slide either way and stay on the edges touching it.

    A local minimum only promises a neighbourhood; a foot very close to an
    edge's end may be beaten just beyond that end, which is no contradiction.
    """
    lengths = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
    starts = np.concatenate([[0.0], np.cumsum(lengths)])
    s = float(np.mod(s, starts[-1]))
    gaps = np.abs(starts - s)
    near = float(gaps.min())
    if near <= REL * starts[-1]:
        k = int(np.argmin(gaps)) % len(v)
        return float(min(lengths[k], lengths[k - 1]))
    return near


def _solve_all(poly, grasp) -> None:
    """Everything a client can ask about one polygon and grasp; only CagingError may escape."""
    res = cage2d(poly, grasp)
    Cage2DResult.model_validate(res.to_dict())
    cage2d(poly, grasp, tunnels=False).to_dict()
    tree = build_merge_tree(poly)
    Cage2DResult.model_validate(tree.query(grasp).to_dict())


# -- never crash ------------------------------------------------------------------------------


@SETTINGS
@given(st.data())
def test_random_simple_polygons_never_crash(data):
    v = data.draw(any_polygon)
    try:
        poly, _ = normalize_polygon(v)
    except CagingError:
        return
    pts = _boundary_points(poly.vertices)
    grasp = {
        "finger1": data.draw(finger_specs(poly.n, poly.perimeter, pts)),
        "finger2": data.draw(finger_specs(poly.n, poly.perimeter, pts)),
    }
    try:
        _solve_all(poly, grasp)
    except CagingError as exc:
        assert exc.code and exc.message
    for g in immobilizing_grasps(poly):
        CriticalGrasp2D.model_validate(g)


@SETTINGS
@given(point_lists)
def test_random_point_lists_are_solved_or_refused(points):
    try:
        poly, _ = normalize_polygon(points)
    except CagingError as exc:
        assert exc.code and exc.message
        return
    grasp = {"finger1": {"vertex": 0}, "finger2": {"s": poly.perimeter / 2}}
    try:
        _solve_all(poly, grasp)
    except CagingError as exc:
        assert exc.code and exc.message


# -- ordering of openings -------------------------------------------------------------------


def _assert_ordered(res: dict, slack: float) -> None:
    if not res["caged"]:
        assert res["caging_sets"] == [] and res["escape_opening"] is None
        return
    sigma0 = res["immobilizing_grasp"]["opening"]
    limits = [c["max_opening"] for c in res["caging_sets"]]
    assert limits, "a caged grasp has at least its maximal caging set"
    chain = [sigma0, *limits]
    assert all(b >= a - slack for a, b in zip(chain, chain[1:])), chain
    assert limits[-1] == pytest.approx(res["escape_opening"], abs=slack)
    assert res["caging_sets"][-1]["kind"] == "maximal"
    assert res["caging_sets"][0]["kind"] in ("initial", "maximal")
    assert res["escape_opening"] > sigma0 - slack
    for c in res["caging_sets"]:
        assert c["puncture"]["opening"] == pytest.approx(c["max_opening"], abs=slack)
    trace = res["trace"]
    if trace:
        # Algorithm 2.1: the largest value closed before the escape node is sigma_esc,
        # and the puncture records of the closed list are the caging sets' limits.
        assert trace[0]["role"] == "start" and trace[-1]["role"] == "escape"
        assert trace[-1]["opening"] <= slack
        assert max(t["opening"] for t in trace) == pytest.approx(res["escape_opening"], abs=slack)
        punctures = [t["opening"] for t in trace if t["role"] == "puncture"]
        assert punctures == pytest.approx(limits, abs=slack)


@SETTINGS
@given(any_polygon)
def test_openings_are_ordered_for_every_immobilizing_grasp(v):
    poly, _ = normalize_polygon(v)
    slack = REL * poly.scale
    for g in immobilizing_grasps(poly)[:6]:
        grasp = {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}
        res = cage2d(poly, grasp).to_dict()
        _assert_ordered(res, slack)
        assert res["escape_opening"] == pytest.approx(g["escape_opening"], abs=slack)
        punctures = g["punctures"]
        assert all(b >= a - slack for a, b in zip(punctures, punctures[1:]))


# -- immobilizing grasps are local minima, from the definition --------------------------------


def _assert_local_minimum(v: np.ndarray, shape: shapely.Polygon, g: dict, scale: float) -> None:
    s1, s2 = g["finger1"]["s"], g["finger2"]["s"]
    p1, p2 = _point_at(v, s1), _point_at(v, s2)
    assert np.allclose(p1, g["finger1"]["point"], atol=REL * scale * 10)
    assert np.allclose(p2, g["finger2"]["point"], atol=REL * scale * 10)
    d0 = float(np.hypot(*(p1 - p2)))
    assert d0 == pytest.approx(g["opening"], abs=REL * scale * 10)
    room1, room2 = _room(v, s1), _room(v, s2)
    for frac in (1e-6, 1e-3, 0.3):
        for a in (-1, 0, 1):
            for b in (-1, 0, 1):
                q1, q2 = _point_at(v, s1 + a * frac * room1), _point_at(v, s2 + b * frac * room2)
                assert np.hypot(*(q1 - q2)) >= d0 - REL * scale, (g, a, b, frac)
    # Squeezing: each finger, moved straight toward the other, enters the object.
    u = (p2 - p1) / d0
    step = min(1e-4 * scale, 1e-3 * d0)
    assert shapely.contains_xy(shape, *(p1 + step * u)), "finger 1 could move toward finger 2"
    assert shapely.contains_xy(shape, *(p2 - step * u)), "finger 2 could move toward finger 1"


@SETTINGS
@given(any_polygon)
def test_every_immobilizing_grasp_is_a_squeezing_local_minimum(v):
    poly, _ = normalize_polygon(v)
    shape = shapely.Polygon(poly.vertices)
    for g in immobilizing_grasps(poly):
        assert g["immobilizing"] and g["critical"] == "minimum" and g["squeezing"]
        _assert_local_minimum(poly.vertices, shape, g, poly.scale)
        for other in g.get("plateau", []):
            _assert_local_minimum(poly.vertices, shape, {**g, **other}, poly.scale)


def _matched(pairs_a, pairs_b, tol: float) -> bool:
    """Every unordered finger pair of a has one of b within tol."""
    for p1, p2 in pairs_a:
        if not any(
            (np.allclose(p1, q1, atol=tol) and np.allclose(p2, q2, atol=tol))
            or (np.allclose(p1, q2, atol=tol) and np.allclose(p2, q1, atol=tol))
            for q1, q2 in pairs_b
        ):
            return False
    return True


def _tolerance_shallow(v: np.ndarray, tie: float):
    """Predicate: is a grasp a minimum only up to the solver's tolerances?

    Two ways a minimum can be arbitrarily shallow: a foot a distance e from
    its edge's end, where d is only e^2 / (2 d) below its value at that end
    (and may fall beyond it); and a finger at a vertex whose edge is almost
    perpendicular to the segment between the fingers: with slope g along the
    edge, d dips at most g^2 d / 2 below its value there before rising again
    (d is convex along the edge), so when that dip is within the tolerance the
    vertex is a minimum or not by rounding (either side of zero). Both use the
    same threshold, 100 ``tie``. Whether such a point is an immobilizing grasp
    is a tolerance decision, not a fact, so these grasps are left out of the
    comparison on both sides.
    """
    t_out = np.roll(v, -1, axis=0) - v
    t_out /= np.hypot(*t_out.T)[:, None]
    t_back = -np.roll(t_out, 1, axis=0)

    def shallow(pair) -> bool:
        p1, p2 = np.asarray(pair[0], float), np.asarray(pair[1], float)
        d0 = float(np.hypot(*(p1 - p2)))
        near = math.sqrt(200.0 * tie * d0)
        for p, q in ((p1, p2), (p2, p1)):
            dist = np.hypot(*(v - p).T)
            k = int(np.argmin(dist))
            if 1e3 * tie < dist[k] < near:
                return True
            if dist[k] <= 1e3 * tie:
                g = (p - q) / d0
                slope = min(abs(g @ t_out[k]), abs(g @ t_back[k]))
                if slope * slope * d0 / 2.0 < 100.0 * tie:
                    return True
        return False

    return shallow


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons())
def test_listing_equals_brute_force_on_generic_polygons(v):
    """Soundness and completeness: without parallel edges every minimum is isolated, and the
    listing must be exactly the squeezing local minima found by brute force."""
    poly, _ = normalize_polygon(v)
    shallow = _tolerance_shallow(poly.vertices, REL * poly.scale)
    brute = [p for p in immobilizing_by_definition(poly.vertices) if not shallow(p)]
    grasps = immobilizing_grasps(poly)
    listed = [(np.asarray(g["finger1"]["point"]), np.asarray(g["finger2"]["point"])) for g in grasps]
    # A grasp reported as a tie plateau (a foot a rounding distance from an edge's end and the
    # vertex pair there) counts as found at each of its end points.
    reported = listed + [(np.asarray(m["finger1"]["point"]), np.asarray(m["finger2"]["point"]))
                         for g in grasps for m in g.get("plateau", [])]
    listed = [p for p in listed if not shallow(p)]
    # A foot within rounding distance of an edge's end is the same grasp as the vertex
    # pair there (their openings tie within the solver's tolerance): match by position.
    tol = 1e-4 * poly.scale
    assert _matched(brute, reported, tol), "a squeezing local minimum is missing from the listing"
    assert _matched(listed, brute, tol), "the listing holds a grasp that is not a squeezing local minimum"


@pytest.mark.parametrize(
    "name",
    [s.name for s in SHAPES if s.caged] + [LADDER.name],
)
def test_shape_grasps_are_local_minima(name):
    poly, _ = normalize_polygon(by_name(name).vertices)
    grasps = immobilizing_grasps(poly)
    assert grasps, "every test shape with a cage has an immobilizing grasp"
    shape = shapely.Polygon(poly.vertices)
    for g in grasps:
        _assert_local_minimum(poly.vertices, shape, g, poly.scale)


# -- merge tree == search ---------------------------------------------------------------------


def _same_answer(a: dict, b: dict, slack: float) -> None:
    assert a["caged"] == b["caged"]
    if a["escape_opening"] is None:
        assert b["escape_opening"] is None
    else:
        assert b["escape_opening"] == pytest.approx(a["escape_opening"], abs=slack)
    assert [c["max_opening"] for c in b["caging_sets"]] == pytest.approx(
        [c["max_opening"] for c in a["caging_sets"]], abs=slack
    )
    if a["immobilizing_grasp"] is not None:
        assert b["immobilizing_grasp"]["opening"] == pytest.approx(a["immobilizing_grasp"]["opening"], abs=slack)


@SETTINGS
@given(st.data())
def test_merge_tree_answers_equal_search_answers(data):
    poly, _ = normalize_polygon(data.draw(any_polygon))
    slack = REL * poly.scale
    tree = build_merge_tree(poly)
    rebuilt = MergeTree.from_arrays(poly, {k: np.array(a) for k, a in tree.to_arrays().items()})
    pts = _boundary_points(poly.vertices, 4)
    grasps = [
        {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}
        for g in tree.immobilizing_grasps()[:4]
    ]
    for _ in range(3):
        i, j = data.draw(st.integers(0, len(pts) - 1)), data.draw(st.integers(0, len(pts) - 1))
        assume(i != j)
        grasps.append({"finger1": {"point": pts[i].tolist()}, "finger2": {"point": pts[j].tolist()}})
    for grasp in grasps:
        search = cage2d(poly, grasp).to_dict()
        _same_answer(search, tree.query(grasp).to_dict(), slack)
        _same_answer(search, rebuilt.query(grasp).to_dict(), slack)
        swapped = {"finger1": grasp["finger2"], "finger2": grasp["finger1"]}
        _same_answer(search, cage2d(poly, swapped).to_dict(), slack)
