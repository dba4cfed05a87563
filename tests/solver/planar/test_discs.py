"""Disc fingers (``solver.planar.discs``): closed forms, limits, invariance, and the disc grid.

The reference (:func:`reference.disc_free_space`) decides a disc centre's
freedom by its exact shapely distance to B (no polygonal CB) and escape by the
band ``|c1 - c2| <= 2 r``; it knows nothing of chords, tangents or the graph.
Placements are chosen with a cheap point-finger proxy (B buffered by shapely)
so that both caged and uncaged ones are checked; the verdict is the grid's.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from solver.errors import GraspError
from solver.planar import build_merge_tree, cage2d
from solver.planar.discs import cage_discs, centre_from_contact, grown_pair
from solver.planar.placement import cage_placement
from solver.polygon import normalize_polygon

from .reference import disc_free_space
from .shapes import SHAPES, Shape, by_name
from .strategies import orthogonal_polygons, star_polygons

H = 0.25
R = 0.125
SLACK = 1e-9
U_SLOT = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
C_MOUTH = [(0, 0), (8, 0), (8, 6), (5, 6), (5, 5), (7, 5), (7, 1), (1, 1), (1, 5), (3, 5), (3, 6), (0, 6)]
"""A C (cavity 6 x 4) whose mouth (between x = 3 and x = 5 at the top) is 2 wide: it closes for r >= 1."""


def _poly(vertices):
    return normalize_polygon(vertices)[0]


def _free_centre(body: shapely.Polygon, p: np.ndarray, r: float) -> bool:
    return bool(shapely.distance(shapely.Point(p), body) >= r)


def _nearby_centre(body: shapely.Polygon, f: np.ndarray, u: np.ndarray, r: float) -> np.ndarray:
    """A free centre within 4 r of the boundary point f, as close to the direction u as possible."""
    for dist in (1.5 * r, 2.5 * r, 4 * r):
        for turn in (0.0, 0.4, -0.4, 0.8, -0.8, 1.2, -1.2):
            c, s = math.cos(turn), math.sin(turn)
            w = np.array([c * u[0] - s * u[1], s * u[0] + c * u[1]])
            if _free_centre(body, f + dist * w, r):
                return f + dist * w
    raise AssertionError(f"no free centre near {f.tolist()}")


@functools.lru_cache(maxsize=32)
def _candidates(shape: Shape, r: float, seed: int, count: int = 400) -> list[tuple[np.ndarray, np.ndarray]]:
    """Pulled-back target grasps, then random centre pairs (caged ones first) by a point-finger proxy.

    Cached: several tests ask for the same shape's placements (treat the result as read-only)."""
    body = shapely.Polygon(shape.vertices)
    f1, f2 = np.asarray(shape.finger1, float), np.asarray(shape.finger2, float)
    u = (f1 - f2) / np.hypot(*(f1 - f2))
    out = [(_nearby_centre(body, f1, u, r), _nearby_centre(body, f2, -u, r))]
    c1, c2 = f1 + 0.6 * u, f2 - 0.6 * u
    if _free_centre(body, c1, r) and _free_centre(body, c2, r):
        out.append((c1, c2))
    proxy = _poly(np.asarray(shapely.buffer(body, r, quad_segs=16).exterior.coords))
    tree = build_merge_tree(proxy)
    rng = np.random.default_rng(seed)
    v = np.asarray(shape.vertices, float)
    pts = rng.uniform(v.min(axis=0) - r - 0.5, v.max(axis=0) + r + 0.5, size=(2 * count, 2))
    pts = pts[shapely.distance(shapely.points(pts), body) >= r + 1e-6]
    caged, free = [], []
    for k in range(len(pts) // 2):
        c1, c2 = pts[2 * k], pts[2 * k + 1]
        if np.hypot(*(c1 - c2)) < 2 * r:
            continue
        (caged if cage_placement(proxy, c1, c2, tree=tree).caged else free).append((c1, c2))
    return out[:2] + caged[:2] + free[:1]


# -- closed forms and limits --------------------------------------------------------------


@pytest.mark.parametrize("r", [0.05, 0.1, 0.2, 0.35])
def test_u_slot_closed_form(r):
    """Disc 1 in the slot's corner (1 + r, 1 + r), disc 2 rounds the corner (0, 0): sqrt 2 (1 + r) + r."""
    poly = _poly(U_SLOT)
    res = cage_discs(poly, r, (1.5, 1 + r + 0.05), (1.5, -r))
    exact = math.sqrt(2) * (1 + r) + r
    assert res.caged is True and res.converged
    assert res.escape_opening - SLACK <= exact <= res.escape_opening_upper + SLACK
    assert res.interval_width <= 1e-6 * poly.scale
    assert res.escape_gap == pytest.approx(res.escape_opening - 2 * r)
    assert res.immobilizing_grasp["opening"] == pytest.approx(1 + 2 * r)
    g = res.immobilizing_grasp
    # Either corner of the slot floor (the slot is symmetric): the disc touches floor and wall.
    x = g["finger1"]["centre"][0]
    wall = 1.0 if x < 1.5 else 2.0
    assert g["finger1"]["centre"] == pytest.approx([wall + (r if wall == 1.0 else -r), 1 + r], abs=1e-6)
    got = np.array(sorted(g["finger1"]["contacts"]))
    np.testing.assert_allclose(got, sorted([[wall, 1 + r], [x, 1.0]]), atol=1e-6)
    np.testing.assert_allclose(g["finger2"]["contacts"], [[x, 0.0]], atol=1e-6)


@pytest.mark.parametrize("shape", [s for s in SHAPES if s.caged], ids=lambda s: s.name)
def test_small_radius_tends_to_the_point_answer(shape):
    """r -> 0: the disc answer from the pulled-back grasp approaches sigma_esc of the point grasp."""
    poly = _poly(shape.vertices)
    point = cage2d(poly, shape.grasp()).escape_opening
    f1, f2 = np.asarray(shape.finger1, float), np.asarray(shape.finger2, float)
    u = (f1 - f2) / np.hypot(*(f1 - f2))
    gaps = []
    body = shapely.Polygon(shape.vertices)
    for r in (1e-2, 1e-3, 1e-4):
        res = cage_discs(poly, r, _nearby_centre(body, f1, u, r), _nearby_centre(body, f2, -u, r))
        assert res.caged is True
        gaps.append(abs(res.escape_opening - point))
    assert gaps[-1] <= 1e-3
    assert gaps[0] >= gaps[-1] - SLACK


@pytest.mark.parametrize("shape", [by_name("bottle_handle"), by_name("star6"), by_name("comb_e")], ids=lambda s: s.name)
def test_rigid_motion_and_scaling_with_the_radius(shape):
    poly = _poly(shape.vertices)
    angle, scale, shift = 1.1, 3.0, np.array([-2.0, 5.0])
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])

    def move(p):
        return scale * (rot @ np.asarray(p, float)) + shift

    moved = _poly([move(p) for p in shape.vertices])
    for c1, c2 in _candidates(shape, R, seed=3)[:3]:
        a = cage_discs(poly, R, c1, c2)
        b = cage_discs(moved, scale * R, move(c1), move(c2))
        tol = a.tolerance * scale + b.tolerance
        assert a.caged is b.caged
        assert b.escape_opening == pytest.approx(scale * a.escape_opening, abs=tol)
        assert b.escape_opening_upper == pytest.approx(scale * a.escape_opening_upper, abs=tol)
        swapped = cage_discs(poly, R, c2, c1)
        assert swapped.escape_opening == pytest.approx(a.escape_opening, abs=a.tolerance)


def test_inner_and_outer_polygons_bracket_the_grown_object():
    poly = _poly(by_name("star6").vertices)
    k = np.full(poly.n, 16)
    inner, outer = grown_pair(poly, 0.3, k, [[] for _ in range(poly.n)])
    exact = shapely.buffer(poly.shape, 0.3, quad_segs=512)
    # ``exact`` is itself inscribed (chord error 0.3 (1 - cos(pi / 2048)) < 1e-6).
    assert inner.buffer(-1e-6).within(exact)
    assert exact.buffer(-1e-9).within(outer)
    err = 0.3 * (1 / math.cos(math.pi / 16) - 1)
    assert outer.within(shapely.buffer(poly.shape, 0.3 + err + 1e-6, quad_segs=512))
    assert not outer.within(shapely.buffer(poly.shape, 0.3 + 0.5 * err, quad_segs=512))


def test_refinement_narrows_the_interval():
    poly = _poly(by_name("star6").vertices)
    shape = by_name("star6")
    c1, c2 = _candidates(shape, 0.3, seed=1)[0]
    coarse = cage_discs(poly, 0.3, c1, c2, max_rounds=1)
    fine = cage_discs(poly, 0.3, c1, c2)
    assert fine.interval_width <= coarse.interval_width + SLACK
    assert coarse.escape_opening - SLACK <= fine.escape_opening <= fine.escape_opening_upper
    assert fine.escape_opening_upper <= coarse.escape_opening_upper + SLACK
    assert fine.converged


def test_contact_points_give_centres():
    poly = _poly(U_SLOT)
    c = centre_from_contact(poly, (1.5, 0.0), 0.2)
    assert c.tolist() == pytest.approx([1.5, -0.2])
    with pytest.raises(GraspError) as exc:
        centre_from_contact(poly, (0.0, 0.0), 0.2)
    assert exc.value.code == "ambiguous_contact"


@pytest.mark.parametrize(
    "radius, c1, c2, code",
    [
        (0.0, (1.5, 1.2), (1.5, -0.2), "bad_radius"),
        (float("nan"), (1.5, 1.2), (1.5, -0.2), "bad_radius"),
        (0.2, (1.5, 1.1), (1.5, -0.2), "finger_inside_object"),
        (0.2, (0.5, 0.5), (1.5, -0.2), "finger_inside_object"),
        (0.2, (-0.3, -0.3), (-0.3, -0.6), "discs_overlap"),
    ],
)
def test_bad_disc_input_is_refused(radius, c1, c2, code):
    with pytest.raises(GraspError) as exc:
        cage_discs(_poly(U_SLOT), radius, c1, c2)
    assert exc.value.code == code


def test_c_whose_mouth_closes_for_large_discs():
    """r = 0.5: the mouth (width 2) is open and the slot grasp cages; r = 1.1: the mouth is shut,
    a disc inside the cavity is refused, and discs across the outside escape at their opening."""
    poly = _poly(C_MOUTH)
    small = cage_discs(poly, 0.5, (4.0, 1.5), (4.0, -0.5))
    assert small.caged is True
    with pytest.raises(GraspError) as exc:
        cage_discs(poly, 1.1, (4.0, 3.0), (4.0, -1.1))
    assert exc.value.code == "finger_in_hole"
    for c1, c2 in (((4.0, 7.2), (4.0, -1.2)), ((4.0, 6.6), (4.0, -1.1))):
        outside = cage_discs(poly, 1.1, c1, c2)
        ref = disc_free_space(C_MOUTH, 1.1, c1, c2, H)
        assert outside.escape_opening <= ref.value + SLACK
        assert outside.escape_opening_upper >= ref.value - ref.bound - SLACK
        if ref.caged is not None:
            assert outside.caged is ref.caged


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(star_polygons(), orthogonal_polygons()), st.floats(0.001, 0.3), st.data())
def test_random_polygons_and_radii_never_crash(vertices, rel_radius, data):
    """Any polygon, any radius, two free centres: an answer (or a clear GraspError), lo <= hi."""
    poly = _poly(vertices)
    r = rel_radius * poly.scale
    body = poly.shape
    lo, hi = poly.vertices.min(axis=0) - 2 * r, poly.vertices.max(axis=0) + 2 * r
    fx = st.floats(0.0, 1.0)
    pts = [lo + (hi - lo) * np.array([data.draw(fx), data.draw(fx)]) for _ in range(2)]
    assume(all(shapely.distance(shapely.Point(p), body) >= r * (1 + 1e-6) for p in pts))
    assume(np.hypot(*(pts[0] - pts[1])) >= 2 * r * (1 + 1e-6))
    try:
        res = cage_discs(poly, r, pts[0], pts[1], max_rounds=4)
    except GraspError as exc:
        assert exc.code == "finger_in_hole"
        return
    assert res.escape_opening <= res.escape_opening_upper
    assert res.escape_opening >= res.opening - 1e-9 * poly.scale
    assert res.escape_gap == pytest.approx(res.escape_opening - 2 * r)
    assert res.caged in (True, False, None)


# -- against the disc grid ----------------------------------------------------------------------


DISC_SHAPES = [*SHAPES, by_name("ladder_of_waists")]


@pytest.mark.parametrize("shape", DISC_SHAPES, ids=lambda s: s.name)
def test_discs_match_the_grid_reference(shape):
    """The certified interval [lo, hi] holds B(P); the grid holds it within its bound:
    lo <= grid value and hi >= grid value - bound; the verdicts agree where the grid is certain."""
    poly = _poly(shape.vertices)
    for c1, c2 in _candidates(shape, R, seed=len(shape.name)):
        res = cage_discs(poly, R, c1, c2)
        ref = disc_free_space(shape.vertices, R, c1, c2, H)
        where = (shape.name, c1.tolist(), c2.tolist(), res.escape_opening, res.escape_opening_upper, ref)
        assert res.converged, where
        assert res.escape_opening <= ref.value + SLACK, where
        assert res.escape_opening_upper >= ref.value - ref.bound - SLACK, where
        if ref.caged is not None:
            assert res.caged is ref.caged, where


def _arc_grasps(poly, approx, r: float) -> list[float]:
    """Depth (escape opening minus opening) of the approximation's grasps with a finger on an arc of B."""
    p, _ = normalize_polygon(np.asarray(approx.exterior.coords))
    depths = []
    for g in build_merge_tree(p).immobilizing_grasps():
        for f in ("finger1", "finger2"):
            s, d, e = poly.project(np.asarray(g[f]["point"])[None])
            t = (s[0] - poly.arc[e[0]]) % poly.perimeter
            if d[0] > 0.5 * r and (t < 1e-9 or poly.edge_lengths[e[0]] - t < 1e-9):
                depths.append(g["escape_opening"] - g["opening"])
                break
    return depths


def test_approximations_add_shallow_grasps_on_arcs():
    """The design notes (docs/design.md#disc-fingers) say the approximations have the same immobilizing grasps as CB; they do
    not: a finger on a tangent (or chord) has a perpendicular foot, a local minimum CB lacks (on the
    true arc d has a local maximum there). These grasps are shallow and flatten under refinement, so
    B(P) is certified but caging-set lists of an approximation are not those of CB."""
    poly = _poly(by_name("bottle_handle").vertices)
    r = 0.3
    depths = []
    for k in (8, 32, 128):
        _, outer = grown_pair(poly, r, np.full(poly.n, k), [[] for _ in range(poly.n)])
        found = _arc_grasps(poly, outer, r)
        assert found, k
        depths.append(max(found))
    assert depths[0] > depths[1] > depths[2]
    assert depths[2] < 1e-4
