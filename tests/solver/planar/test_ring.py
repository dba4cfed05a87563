"""One finger in a hole, the other outside (thesis Fig. 2.19b), against the free-space grid.

The solver (``solver.planar.ring``) sweeps the contact-space graph of (hole boundary) x
(outer boundary) with a union-find carrying turn counts; the reference
(``reference_ring.free_space_rotation``) searches the 4D grid of finger placements, finger 1
in the hole and finger 2 outside, carrying the lifted angle of ``p2 - p1``, and knows nothing
of contact space. Rotation openings must agree within the grid's stated error on every
immobilizing grasp of every shape. Metamorphic: rigid motions, mirrors, scaling and
re-ordering the rings move the answers with the object. Properties on random holed
polygons: no crash, openings ordered, the placement query agrees with the listing.
"""

from __future__ import annotations

import itertools
import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from caging_cli.main import main
from solver.errors import GeometryError
from solver.planar.ring import build_ring_tree, ring_cage
from solver.readers2d import read_rings
from tests.datafiles import DATA_2D

from . import reference_ring as ref
from .strategies import star_polygons
from .test_holes import FRAME, MUSHROOM, mushroom_holes


def box(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float]]:
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


PENINSULA_HOLE = [(1, 1), (7, 1), (7, 6), (5, 6), (5, 2.5), (3, 2.5), (3, 6), (1, 6)]
"""A U-shaped hole: a peninsula hangs from the hole's top wall to 2.5 above its floor."""

CASES = [
    ("ring", box(0, 0, 4, 4), [box(1, 1, 3, 3)], 0),
    ("offset hole", box(0, 0, 6, 4), [box(1, 1, 2.5, 3)], 0),
    (
        "annulus with a notch",
        [(0, 0), (6, 0), (6, 2.5), (4.5, 2.5), (4.5, 3.5), (6, 3.5), (6, 6), (0, 6)],
        [box(1.5, 1.5, 3.5, 4.5)],
        0,
    ),
    ("hole with a peninsula", box(0, 0, 8, 7), [PENINSULA_HOLE], 0),
    ("two holes, finger in the second", box(0, 0, 8, 4), [box(1, 1, 3, 3), box(5, 1, 7, 3)], 1),
    ("two holes, finger in the long one", box(0, 0, 9, 4), [box(1, 1, 3, 3), box(4, 1, 8, 3)], 1),
    (
        "L-shaped ring",
        [(0, 0), (6, 0), (6, 3), (3, 3), (3, 6), (0, 6)],
        [[(1, 1), (5, 1), (5, 2), (2, 2), (2, 5), (1, 5)]],
        0,
    ),
    (
        "octagon round a square hole",
        [(2, 0), (4, 0), (6, 2), (6, 4), (4, 6), (2, 6), (0, 4), (0, 2)],
        [box(2, 2, 4, 4)],
        0,
    ),
    ("mushroom in the hole", FRAME, [MUSHROOM], 0),
]

H = 0.25


@pytest.mark.parametrize("name,outer,holes,k", CASES, ids=[c[0] for c in CASES])
def test_rotation_openings_match_the_free_space_grid(name, outer, holes, k) -> None:
    tree = build_ring_tree(outer, holes, k)
    grasps = tree.immobilizing_grasps()
    assert grasps, name
    for g in grasps:
        p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
        rot = g["rotation_opening"]
        assert rot is not None and g["rotation_winding"] != 0
        grid = ref.free_space_rotation(outer, holes, k, p1, p2, H)
        assert grid.aligned and grid.pieces == (1, 1)
        assert -1e-9 <= grid.value - rot <= grid.bound + 1e-9, (name, p1, p2, rot, grid.value, grid.bound)
        res = ring_cage(tree, {"finger1": {"point": p1}, "finger2": {"point": p2}})
        assert res.caged and not res.squeezed  # the grasp itself, below its rotation opening
        assert res.rotation_opening == pytest.approx(rot, abs=1e-12)
        limits = [c["max_opening"] for c in res.caging_sets]
        assert limits == sorted(limits) and limits[-1] == pytest.approx(rot)


def test_the_square_ring_turns_at_sqrt2() -> None:
    """By hand: finger 1 waits in an inner corner while finger 2 goes round the outer corner, at sqrt 2."""
    tree = build_ring_tree(box(0, 0, 4, 4), [box(1, 1, 3, 3)], 0)
    grasps = tree.immobilizing_grasps()
    assert len(grasps) == 4  # one plateau per wall
    assert {round(g["rotation_opening"], 12) for g in grasps} == {round(math.sqrt(2), 12)}
    assert all(g["opening"] == pytest.approx(1.0) and g["punctures"] == [] for g in grasps)
    res = ring_cage(tree, {"finger1": {"point": (2, 1)}, "finger2": {"point": (2, 0)}})
    (only,) = res.caging_sets
    # Below sqrt 2 the fingers stay on the bottom wall: its plateau's two end grasps, no other wall's.
    assert sorted(g["finger1"]["point"] for g in only["grasps"]) == [(1.0, 1.0), (3.0, 1.0)]


def test_covering_both_boundaries_is_not_yet_turning() -> None:
    """The thesis's reading fires too early when a peninsula keeps finger 1 from following finger 2 round.

    At opening sqrt 2 finger 2 can go all round the outside (finger 1 follows along the hole's
    outer walls) and turn the object through 450 degrees, but finger 1 cannot get from one
    side of the peninsula to the other; every vertex of both rings is touched at 2.5 (finger 1
    on the peninsula's lower corners, finger 2 below); the object turns round and round only at
    4.5, when finger 1 can pass under the peninsula while finger 2 is above it.
    """
    outer, holes = box(0, 0, 8, 7), [PENINSULA_HOLE]
    tree = build_ring_tree(outer, holes, 0)
    g = tree.immobilizing_grasps()[0]
    assert g["coverage_opening"] == pytest.approx(2.5)
    assert g["rotation_opening"] == pytest.approx(4.5)
    grid = ref.free_space_rotation(outer, holes, 0, g["finger1"]["point"], g["finger2"]["point"], H, sweep=True)
    assert grid.value - grid.bound > g["coverage_opening"]  # the grid agrees: no winding at 2.5
    assert grid.sweep == pytest.approx(math.sqrt(2))  # but a full turn through (not round) at sqrt 2


@pytest.mark.parametrize(
    "angle,mirror,scale,shift,reverse",
    [(0.7, False, 1.0, 0, False), (2.1, True, 3.5, 3, True), (-1.2, True, 0.01, 5, False)],
)
def test_answers_move_with_the_object(angle, mirror, scale, shift, reverse) -> None:
    c, s = np.cos(angle), np.sin(angle)
    m = np.array([[c, -s], [s, c]]) @ (np.diag([-1.0, 1.0]) if mirror else np.eye(2)) * scale

    def moved(ring):
        r = (np.asarray(ring, float) @ m.T + [10.0, -4.0]).tolist()
        r = r[shift % len(r) :] + r[: shift % len(r)]
        return r[::-1] if reverse else r

    for _, outer, holes, k in CASES[2:5]:
        base = build_ring_tree(outer, holes, k).immobilizing_grasps()
        other = build_ring_tree(moved(outer), [moved(x) for x in holes], k).immobilizing_grasps()
        for key in ("opening", "rotation_opening", "coverage_opening"):
            assert sorted(g[key] * scale for g in base) == pytest.approx(sorted(g[key] for g in other), rel=1e-9)
        assert sorted(len(g["punctures"]) for g in base) == sorted(len(g["punctures"]) for g in other)


def test_the_order_of_the_holes_does_not_matter() -> None:
    outer, holes = box(0, 0, 9, 4), [box(1, 1, 3, 3), box(4, 1, 8, 3)]
    a = build_ring_tree(outer, holes, 1).immobilizing_grasps()
    b = build_ring_tree(outer, holes[::-1], 0).immobilizing_grasps()
    assert [g["rotation_opening"] for g in a] == pytest.approx([g["rotation_opening"] for g in b], rel=1e-12)


def test_bad_rings_are_refused() -> None:
    with pytest.raises(GeometryError) as err:
        build_ring_tree(FRAME, [MUSHROOM], 2)
    assert err.value.code == "bad_hole"
    with pytest.raises(GeometryError) as err:
        build_ring_tree(FRAME, [[(5, 5), (9, 5), (9, 6), (5, 6)]], 0)
    assert err.value.code == "invalid_hole"


def test_cli_ring_option(capsys, tmp_path) -> None:
    path = tmp_path / "ring.wkt"
    path.write_text(shapely.Polygon(box(0, 0, 4, 4), [box(1, 1, 3, 3)]).wkt)
    assert main(["grasps2d", str(path), "--ring", "0", "--json"]) == 0
    grasps = json.loads(capsys.readouterr().out)["grasps"]
    assert len(grasps) == 4 and grasps[0]["rotation_opening"] == pytest.approx(math.sqrt(2))
    assert main(["cage2d", str(path), "--ring", "0", "--grasp", "2,1,2.2,0", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["caged"] and res["squeezed"] and res["rotation_opening"] == pytest.approx(math.sqrt(2))
    assert any("inside hole 0" in note for note in res["notes"])
    assert main(["cage2d", str(path), "--ring", "0", "--grasp", "2,1,2.2,0"]) == 0
    assert "rotation opening: 1.41421" in capsys.readouterr().out
    assert main(["cage2d", str(path), "--ring", "0", "--hole", "0", "--grasp", "2,1,2.2,0"]) == 2
    assert "bad_grasp" in capsys.readouterr().err
    assert main(["cage2d", str(path), "--ring", "1", "--grasp", "2,1,2.2,0"]) == 2
    assert "bad_hole" in capsys.readouterr().err
    svg = tmp_path / "ring.svg"
    assert main(["cage2d", str(path), "--ring", "0", "--grasp", "2,1,2.2,0", "--svg", str(svg)]) == 0
    titles = [t.text or "" for t in ET.fromstring(svg.read_text()).iter("{http://www.w3.org/2000/svg}title")]
    assert "the object turns round from opening 1.41421" in titles and "start placement" in titles
    assert main(["grasps2d", str(path), "--ring", "0", "--svg", str(svg)]) == 2
    assert "no drawing yet" in capsys.readouterr().err


@st.composite
def holed_polygons(draw) -> tuple[np.ndarray, np.ndarray]:
    """An outer ring and one hole inside it: a random star or mushroom hole in a frame, or a
    star-shaped outer ring with a shrunken star hole."""
    if draw(st.booleans()):
        hole = draw(mushroom_holes())
        lo, hi = hole.min(axis=0), hole.max(axis=0)
        pad = float((hi - lo).max()) * draw(st.floats(0.05, 0.5))
        outer = np.array(
            [
                (lo[0] - pad, lo[1] - pad),
                (hi[0] + pad, lo[1] - pad),
                (hi[0] + pad, hi[1] + pad),
                (lo[0] - pad, hi[1] + pad),
            ]
        )
        return outer, hole
    outer = draw(star_polygons())
    centre = np.asarray(shapely.Polygon(outer).centroid.coords[0])
    hole = draw(star_polygons())
    hole = hole - hole.mean(axis=0)
    reach = np.abs(hole).max()
    hole = centre + hole / reach * draw(st.floats(0.05, 0.4)) * float(np.ptp(outer, axis=0).min())
    return outer, hole


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(holed_polygons())
def test_random_holed_polygons_never_crash_and_their_openings_are_ordered(rings) -> None:
    outer, hole = rings
    whole = shapely.Polygon(outer, [hole])
    assume(whole.is_valid and shapely.Polygon(outer).contains(shapely.Polygon(hole)))
    tree = build_ring_tree(outer, [hole], 0)
    for g in tree.immobilizing_grasps():
        rot = g["rotation_opening"]
        # The whole torus holds finger 2 going round: every grasp turns at some opening.
        assert rot is not None and g["rotation_winding"] != 0
        levels = [g["opening"], *g["punctures"], rot]
        assert all(b >= a - tree.eps for a, b in itertools.pairwise(levels)), levels
        res = ring_cage(tree, {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}})
        assert res.rotation_opening == pytest.approx(rot, abs=tree.eps)
        limits = [c["max_opening"] for c in res.caging_sets]
        assert limits == sorted(limits) and limits[-1] == pytest.approx(rot, abs=tree.eps)
        held = [{(h["finger1"]["s"], h["finger2"]["s"]) for h in c["grasps"]} for c in res.caging_sets]
        assert all(a <= b for a, b in itertools.pairwise(held))  # caging sets are nested
        assert (g["finger1"]["s"], g["finger2"]["s"]) in held[0]


def test_the_wrenchs_slot_with_one_finger_outside_moves_with_the_part() -> None:
    """Real data: the wrench's slot holds grasps with the other finger outside; a turned copy gives the same openings."""
    outer, holes = read_rings(str(DATA_2D / "wrench.dxf"))
    base = build_ring_tree(outer, holes, 0).immobilizing_grasps()
    assert base and all(g["rotation_opening"] is not None for g in base)
    c, s = np.cos(0.9), np.sin(0.9)
    m = np.array([[c, -s], [s, c]])
    turned = build_ring_tree(np.asarray(outer) @ m.T, [np.asarray(holes[0]) @ m.T], 0).immobilizing_grasps()
    for key in ("opening", "rotation_opening"):
        assert sorted(g[key] for g in base) == pytest.approx(sorted(g[key] for g in turned), rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name,outer,holes,k", [CASES[0], CASES[3], CASES[4]], ids=[CASES[i][0] for i in (0, 3, 4)])
def test_turned_shapes_match_the_grid_off_its_axes(name, outer, holes, k) -> None:
    """Turned 30 degrees the rings leave the grid, and the general (estimated) bound applies."""
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    m = np.array([[c, -s], [s, c]])
    outer_t, holes_t = (np.asarray(outer) @ m.T).tolist(), [(np.asarray(x) @ m.T).tolist() for x in holes]
    for g in build_ring_tree(outer_t, holes_t, k).immobilizing_grasps():
        grid = ref.free_space_rotation(outer_t, holes_t, k, g["finger1"]["point"], g["finger2"]["point"], H)
        assert not grid.aligned
        assert -1e-9 <= grid.value - g["rotation_opening"] <= grid.bound + 1e-9, (
            name,
            g["rotation_opening"],
            grid.value,
        )
