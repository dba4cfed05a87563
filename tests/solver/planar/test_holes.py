"""Both fingers inside a hole (thesis Fig. 2.19a), against the free-space grid of the object with its holes.

The solver runs on the hole's boundary, clockwise (``solver.planar.holes``); the
reference (``reference.free_space_escape`` with ``holes``) labels the 4D free space of
the whole object, holes included, and knows nothing of contact space or orientation.
Escape openings must agree within the grid's stated error. Fingers outside an object
with holes must get the outer ring's answer (they never reach a hole), checked the same
way. Metamorphic: rotating, mirroring and scaling the object moves the answer with it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.ops import unary_union

from caging_cli.main import main
from solver.errors import GeometryError
from solver.planar.cage import cage2d
from solver.planar.holes import hole_polygon
from solver.planar.mergetree import build_merge_tree
from solver.polygon import normalize_polygon
from solver.readers2d import read_rings
from tests.datafiles import DATA_2D

from . import reference as ref
from .strategies import orthogonal_polygons, star_polygons

FRAME = [(-1, -1), (7, -1), (7, 7), (-1, 7)]
MUSHROOM = [
    (0, 0),
    (2.5, 0),
    (2.5, 2),
    (1.5, 2),
    (1.5, 3),
    (4.5, 3),
    (4.5, 2),
    (3.5, 2),
    (3.5, 0),
    (6, 0),
    (6, 6),
    (0, 6),
]
HANGING = [(x, 6 - y) for x, y in MUSHROOM][::-1]  # the mushroom hanging from the top wall
LEFT_CAP = [
    (0, 0),
    (2.5, 0),
    (2.5, 2),
    (1, 2),
    (1, 3),
    (3.5, 3),
    (3.5, 0),
    (6, 0),
    (6, 6),
    (0, 6),
]
NECK = [
    (0, 0),
    (2, 0),
    (2.5, 0.5),
    (2.5, 1.5),
    (1.5, 2.5),
    (1.5, 3),
    (4.5, 3),
    (4.5, 2.5),
    (3.5, 1.5),
    (3.5, 0.5),
    (4, 0),
    (6, 0),
    (6, 6),
    (0, 6),
]  # 45-degree neck under the cap
TWO_MUSHROOMS = [
    (0, 0),
    (1, 0),
    (1, 1.5),
    (0.5, 1.5),
    (0.5, 2.5),
    (2, 2.5),
    (2, 1.5),
    (1.5, 1.5),
    (1.5, 0),
    (4, 0),
    (4, 3),
    (3.5, 3),
    (3.5, 4),
    (5.5, 4),
    (5.5, 3),
    (4.5, 3),
    (4.5, 0),
    (6, 0),
    (6, 6),
    (0, 6),
]
SQUARE = [(0, 0), (6, 0), (6, 6), (0, 6)]
SMALL = [
    (-0.5, 6.25),
    (-0.5, 6.75),
    (6.5, 6.75),
    (6.5, 6.25),
]  # a second, plain hole above the first

CASES = [
    ("mushroom", FRAME, [MUSHROOM], 0),
    ("hanging mushroom", FRAME, [HANGING], 0),
    ("cap on one side", FRAME, [LEFT_CAP], 0),
    ("45-degree neck", FRAME, [NECK], 0),
    ("two mushrooms", FRAME, [TWO_MUSHROOMS], 0),
    ("two holes", [(-1, -1), (7, -1), (7, 7.5), (-1, 7.5)], [MUSHROOM, SMALL], 0),
    (
        "second of two holes",
        [(-1, -1), (7, -1), (7, 7.5), (-1, 7.5)],
        [SMALL, TWO_MUSHROOMS],
        1,
    ),
    ("square (convex) hole", FRAME, [SQUARE], 0),
]


def _grasps(outer, holes, k):
    poly, _ = hole_polygon(outer, holes, k)
    return poly, build_merge_tree(poly).immobilizing_grasps()


@pytest.mark.parametrize("name,outer,holes,k", CASES, ids=[c[0] for c in CASES])
def test_escape_openings_in_a_hole_match_the_free_space_grid(name, outer, holes, k) -> None:
    poly, grasps = _grasps(outer, holes, k)
    if name.startswith("square"):
        # Every chord of a convex hole lies in the hole: nothing to squeeze, so no grasp.
        assert grasps == []
        res = cage2d(poly, {"finger1": {"point": (0, 3)}, "finger2": {"point": (6, 3)}}).to_dict()
        assert not res["caged"] and res["immobilizing_grasp"] is None
        grid = ref.free_space_escape(outer, (0, 3), (6, 3), 0.5, holes=holes)
        assert grid.value == pytest.approx(6.0)  # the fingers pinch without ever opening wider
        return
    assert grasps, name
    h = 0.25
    for g in grasps:
        p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
        grid = ref.free_space_escape(outer, p1, p2, h, holes=holes)
        esc = g["escape_opening"]
        assert esc is not None
        assert -1e-9 <= grid.value - esc <= grid.bound + 1e-9, (
            name,
            p1,
            p2,
            esc,
            grid.value,
            grid.bound,
        )
        lazy = cage2d(poly, {"finger1": {"point": p1}, "finger2": {"point": p2}}).to_dict()
        assert lazy["escape_opening"] == pytest.approx(esc, abs=1e-9)


def test_the_mushroom_escapes_over_its_cap_at_sqrt5() -> None:
    """By hand: one finger waits at the stem's top corner while the other goes round the cap's far corner."""
    _, grasps = _grasps(FRAME, [MUSHROOM], 0)
    assert len(grasps) == 1 and grasps[0]["opening"] == pytest.approx(1.0)
    assert grasps[0]["escape_opening"] == pytest.approx(5**0.5, abs=1e-12)


def test_fingers_outside_an_object_with_holes_get_the_outer_rings_answer() -> None:
    outer = [
        (-1, -1),
        (7, -1),
        (7, 2),
        (4, 2),
        (4, 4),
        (7, 4),
        (7, 7.5),
        (-1, 7.5),
    ]  # a notch in the right side
    holes = [MUSHROOM[:1] + [(0.5, 0), (0.5, 1), (0, 1)]]  # a small hole near the corner
    poly, _ = normalize_polygon(outer)
    grasps = build_merge_tree(poly).immobilizing_grasps()
    assert grasps
    for g in grasps:
        if g["escape_opening"] is None:
            continue
        grid = ref.free_space_escape(outer, g["finger1"]["point"], g["finger2"]["point"], 0.5, holes=holes)
        assert -1e-9 <= grid.value - g["escape_opening"] <= grid.bound + 1e-9


@pytest.mark.parametrize("angle,mirror,scale", [(0.7, False, 1.0), (2.1, True, 3.5), (-1.2, True, 0.01)])
def test_hole_answers_move_with_the_object(angle: float, mirror: bool, scale: float) -> None:
    c, s = np.cos(angle), np.sin(angle)
    m = np.array([[c, -s], [s, c]]) @ (np.diag([-1.0, 1.0]) if mirror else np.eye(2)) * scale

    def moved(ring):
        return (np.asarray(ring, float) @ m.T + [10.0, -4.0]).tolist()

    _, base = _grasps(FRAME, [TWO_MUSHROOMS], 0)
    _, other = _grasps(moved(FRAME), [moved(TWO_MUSHROOMS)], 0)
    assert sorted(g["opening"] * scale for g in base) == pytest.approx(sorted(g["opening"] for g in other), rel=1e-9)
    assert sorted(g["escape_opening"] * scale for g in base) == pytest.approx(
        sorted(g["escape_opening"] for g in other), rel=1e-9
    )


def test_a_real_parts_hole_is_read_and_answered() -> None:
    """The wrench's slot: the solver and the grid (on a frame around the slot) agree that nothing cages there."""
    outer, holes = read_rings(str(DATA_2D / "wrench.dxf"))
    assert len(holes) == 1
    whole = shapely.Polygon(outer, holes)
    assert whole.is_valid and whole.area < shapely.Polygon(outer).area
    poly, _ = hole_polygon(outer, holes, 0)
    assert build_merge_tree(poly).immobilizing_grasps() == []
    slot = np.asarray(holes[0], float)
    far = np.hypot(*(slot[:, None, :] - slot[None, :, :]).transpose(2, 0, 1))
    i, j = np.unravel_index(np.argmax(far), far.shape)
    p1, p2 = slot[i], slot[j]
    res = cage2d(poly, {"finger1": {"point": p1}, "finger2": {"point": p2}}).to_dict()
    assert not res["caged"]
    lo, hi = slot.min(axis=0), slot.max(axis=0)
    m = 0.1 * float((hi - lo).max())
    frame = [
        (lo[0] - m, lo[1] - m),
        (hi[0] + m, lo[1] - m),
        (hi[0] + m, hi[1] + m),
        (lo[0] - m, hi[1] + m),
    ]
    grid = ref.free_space_escape(frame, p1, p2, float((hi - lo).max()) / 40, holes=[slot])
    # Squeezing never has to open wider than the start: the fingers pinch.
    assert grid.value == pytest.approx(float(np.hypot(*(p1 - p2))), abs=1e-9)


def test_geojson_and_wkt_holes_are_kept() -> None:
    geo = json.dumps({"type": "Polygon", "coordinates": [FRAME + FRAME[:1], MUSHROOM + MUSHROOM[:1]]})
    wkt = shapely.Polygon(FRAME, [MUSHROOM]).wkt
    for text in (geo, wkt):
        _, holes = read_rings(text)
        assert len(holes) == 1 and shapely.Polygon(holes[0]).equals(shapely.Polygon(MUSHROOM))


def test_bad_holes_are_refused() -> None:
    with pytest.raises(GeometryError) as err:
        hole_polygon(FRAME, [MUSHROOM], 1)
    assert err.value.code == "bad_hole"
    for broken in ([(0, 0), (1,)], [(0, 0), (1, 1)], [("a", 0), (1, 1), (2, 0)]):
        with pytest.raises(GeometryError) as err:
            hole_polygon(FRAME, [broken], 0)
        assert err.value.code == "invalid_hole"
    crossing = [(5, 5), (9, 5), (9, 6), (5, 6)]
    with pytest.raises(GeometryError) as err:
        hole_polygon(FRAME, [crossing], 0)
    assert err.value.code == "invalid_hole"


def test_cli_hole_option(capsys, tmp_path) -> None:
    path = tmp_path / "part.geojson"
    path.write_text(
        json.dumps(
            {
                "type": "Polygon",
                "coordinates": [FRAME + FRAME[:1], MUSHROOM + MUSHROOM[:1]],
            }
        )
    )
    assert main(["cage2d", str(path), "--hole", "0", "--grasp", "2.5,1,3.5,1", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["caged"] and res["escape_opening"] == pytest.approx(5**0.5)
    assert any("inside hole 0" in note for note in res["notes"])
    # File numbering of the hole's ring: edge 2 runs (2.5, 0)-(2.5, 2), edge 8 (3.5, 2)-(3.5, 0).
    assert (
        main(
            [
                "cage2d",
                str(path),
                "--hole",
                "0",
                "--features",
                "edge:2,edge:8",
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["escape_opening"] == pytest.approx(5**0.5)
    assert main(["cage2d", str(path), "--hole", "3", "--grasp", "2.5,1,3.5,1"]) != 0
    assert "bad_hole" in capsys.readouterr().err
    # Fingers anywhere in the hole: pulled 0.5 apart from the stem pinch, caged below sqrt 5.
    assert main(["cage2d", str(path), "--hole", "0", "--at", "2,1,4,1", "--json"]) == 0
    placed = json.loads(capsys.readouterr().out)
    assert placed["caged"] and placed["escape_opening"] == pytest.approx(5**0.5)
    assert main(["cage2d", str(path), "--at", "2,1,4,1"]) != 0
    err = capsys.readouterr().err
    assert "finger_in_hole" in err and "--hole 0" in err
    assert main(["cage2d", str(path), "--hole", "0", "--radius", "0.1", "--at", "2,1,4,1"]) != 0
    assert "finger_in_hole" in capsys.readouterr().err


def _frame_around(ring: np.ndarray) -> list[tuple[float, float]]:
    lo, hi = ring.min(axis=0), ring.max(axis=0)
    m = float((hi - lo).max())
    return [
        (lo[0] - m, lo[1] - m),
        (hi[0] + m, lo[1] - m),
        (hi[0] + m, hi[1] + m),
        (lo[0] - m, hi[1] + m),
    ]


@st.composite
def mushroom_holes(draw) -> np.ndarray:
    """A rectangular hole with 1 to 3 mushrooms (stem and wider cap) standing on its floor, turned at random.

    Star-shaped and orthogonal rings have no overhang to squeeze from inside (a wedge lets the
    fingers slide off its tip), so these are what makes a hole hold immobilizing grasps.
    """
    width = 10.0
    parts = []
    x = 0.5
    for _ in range(draw(st.integers(1, 3))):
        stem = draw(st.floats(0.2, 0.8))
        cap = stem + draw(st.floats(0.2, 1.2))
        left = x + cap / 2 - stem / 2
        if x + cap > width - 0.5:
            break
        height, thick = draw(st.floats(0.5, 3.0)), draw(st.floats(0.2, 1.5))
        parts += [
            shapely.box(left, -1.0, left + stem, height),
            shapely.box(x, height, x + cap, height + thick),
        ]
        x += cap + draw(st.floats(0.3, 2.0))
    hole = shapely.box(0, 0, width, 6.0).difference(unary_union(parts))
    assume(hole.geom_type == "Polygon" and not hole.interiors)
    angle = draw(st.floats(0, 2 * np.pi))
    c, s_ = np.cos(angle), np.sin(angle)
    ring = np.asarray(hole.exterior.coords)[:-1]
    return ring @ np.array([[c, -s_], [s_, c]]).T * 10.0 ** draw(st.integers(-2, 2))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(mushroom_holes(), star_polygons(), orthogonal_polygons()))
def test_random_holes_never_crash_and_their_openings_are_ordered(
    hole: np.ndarray,
) -> None:
    """Any simple ring as a hole: grasps, escape openings and caging sets are consistent, two algorithms agree."""
    poly, grasps = _grasps(_frame_around(hole), [hole], 0)
    for g in grasps:
        assert g["escape_opening"] is not None and g["escape_opening"] >= g["opening"] - poly.eps
        res = cage2d(
            poly,
            {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}},
        ).to_dict()
        assert res["escape_opening"] == pytest.approx(g["escape_opening"], rel=1e-9, abs=poly.eps)
        limits = [c["max_opening"] for c in res["caging_sets"]]
        assert limits == sorted(limits) and (not limits or limits[-1] == pytest.approx(res["escape_opening"]))
