"""Capture regions: the sampling check, and invariance under rigid motions.

Each placement drawn with p1 in finger 1's region, p2 in finger 2's and opening below the
set's limit is decided independently by the free-space placement query on the merge tree
(`solver.planar.placement`): caged below the limit, closing onto a grasp of the set.
Default run: 400 placements per shape; ``-m slow``: 10,000 (the issue's count).
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import shapely.affinity

from solver.planar import build_merge_tree
from solver.plan.capture import capture_regions, verify_regions
from solver.readers2d import from_vertices, read_polygon
from tests.datafiles import WRENCH

U_SLOT = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]


def _best_set(poly):
    tree = build_merge_tree(poly)
    grasp = max((g for g in tree.immobilizing_grasps() if g["escape_opening"] is not None),
                key=lambda g: g["escape_opening"] - g["opening"])
    res = tree.query({"finger1": {"s": grasp["finger1"]["s"]}, "finger2": {"s": grasp["finger2"]["s"]}}).to_dict()
    return tree, res["caging_sets"][0]


def _shape(name):
    return from_vertices(U_SLOT)[0] if name == "u_slot" else read_polygon(str(WRENCH))[0]


def _check(name: str, samples: int) -> dict:
    poly = _shape(name)
    tree, cset = _best_set(poly)
    regions = capture_regions(poly, cset)
    assert regions["finger1"]["area"] > 0 and regions["finger2"]["area"] > 0
    out = verify_regions(poly, tree, cset, regions, samples, seed=5)
    assert out["inside_total"] == samples
    assert out["inside_ok"] == out["inside_total"], out
    assert out["coverage"] is not None and 0 < out["coverage"] <= 1
    return out


@pytest.mark.parametrize("name", ["u_slot", "wrench"])
def test_every_sampled_placement_in_the_regions_retracts_to_the_grasp(name):
    _check(name, 400)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["u_slot", "wrench"])
def test_ten_thousand_placements_in_the_regions_retract_to_the_grasp(name):
    out = _check(name, 10_000)
    print(name, out)


def test_regions_move_with_the_object():
    poly = _shape("u_slot")
    _, cset = _best_set(poly)
    base = capture_regions(poly, cset)
    moved_vertices = np.asarray(shapely.affinity.translate(shapely.affinity.rotate(
        shapely.Polygon(U_SLOT), 37.0, origin=(0, 0)), 5.0, -2.0).exterior.coords)[:-1]
    moved = from_vertices(moved_vertices)[0]
    _, mset = _best_set(moved)
    other = capture_regions(moved, mset)
    for k in ("finger1", "finger2"):
        a = shapely.affinity.translate(shapely.affinity.rotate(base["shapes"][0 if k == "finger1" else 1], 37.0,
                                                               origin=(0, 0)), 5.0, -2.0)
        b = other["shapes"][0 if k == "finger1" else 1]
        # Equal up to the buffers' chords (8 a quarter circle), which turn with the axes, not the object.
        assert other[k]["area"] == pytest.approx(base[k]["area"], rel=1e-3)
        assert a.symmetric_difference(b).area <= 1e-3 * a.area
