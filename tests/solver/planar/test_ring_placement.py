"""Fingers anywhere with finger 1 in a hole and finger 2 outside (``solver.planar.ring_placement``).

Against the free-space grid of ``reference_ring.free_space_rotation``, which starts its search
from the placement itself (finger 1 on the free grid points of the hole, finger 2 outside the
outer ring, the joining segments counted in its value) and knows nothing of the cast or of
contact space: R(P) must lie within the grid's stated error. Placements: every shape's grasps
with their fingers pulled apart along their line, and seeded random ones (finger 2 within the
grid's frame around the outer ring).
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from solver.errors import GraspError
from solver.planar.ring import build_ring_tree, ring_cage
from solver.planar.ring_placement import cage_ring_placement

from . import reference_ring as ref
from .test_ring import CASES, H, box

SHAPES = [c for c in CASES if c[0] in ("ring", "offset hole", "hole with a peninsula", "two holes, finger in the second")]
FRAME_REACH = 0.4
"""How far outside the outer ring finger 2 is placed: inside the reference grid's frame (2 steps of H)."""


def _random(outer, holes, k: int, seed: int, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    hole = shapely.buffer(shapely.Polygon(holes[k]), -1e-6)
    ring = shapely.Polygon(outer)
    band = shapely.difference(shapely.buffer(ring, FRAME_REACH, join_style="mitre"), shapely.buffer(ring, 1e-6))
    out = []
    for region in (hole, band):
        lo, hi = np.asarray(region.bounds[:2]), np.asarray(region.bounds[2:])
        pts = rng.uniform(lo, hi, size=(60 * count, 2))
        out.append(pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])][:count])
    return list(zip(out[0], out[1]))


def _pulled_apart(tree, delta: float) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for g in tree.immobilizing_grasps()[:3]:
        f1, f2 = np.asarray(g["finger1"]["point"]), np.asarray(g["finger2"]["point"])
        u = (f1 - f2) / np.hypot(*(f1 - f2))
        out.append((f1 + delta * u, f2 - delta * u))
    return out


@pytest.mark.parametrize("name,outer,holes,k", SHAPES, ids=[c[0] for c in SHAPES])
def test_rotation_openings_of_placements_match_the_free_space_grid(name, outer, holes, k) -> None:
    tree = build_ring_tree(outer, holes, k)
    placements = _pulled_apart(tree, 0.1) + _random(outer, holes, k, seed=len(name), count=4)
    caged = 0
    for p1, p2 in placements:
        res = cage_ring_placement(tree, p1, p2)
        grid = ref.free_space_rotation(outer, holes, k, p1, p2, H)
        where = (name, p1.tolist(), p2.tolist(), res["rotation_opening"], grid.value, grid.bound)
        assert res["rotation_opening"] is not None, where
        assert -1e-9 <= grid.value - res["rotation_opening"] <= grid.bound + 1e-9, where
        assert res["rotation_opening"] >= res["opening"] - 1e-12
        assert res["caged"] is (res["grasp_rotation_opening"] > res["opening"] + tree.eps)
        caged += res["caged"]
        # The contact placement is a ring placement whose own answer closes onto the same grasp.
        again = ring_cage(tree, {f: {"point": res["contact"][f]["point"]} for f in ("finger1", "finger2")})
        assert again.immobilizing_grasp == res["immobilizing_grasp"]
    assert caged >= 1, name


def test_the_square_ring_by_hand() -> None:
    """Walls 2 thick turn round at 2 sqrt 2; a placement straight across a wall closes onto it."""
    tree = build_ring_tree(box(-2, -2, 4, 4), [box(0, 0, 2, 2)], 0)
    near = cage_ring_placement(tree, (1.0, 0.2), (1.0, -2.3))
    assert near["caged"] and near["opening"] == pytest.approx(2.5)
    assert near["rotation_opening"] == pytest.approx(2 * 2**0.5, abs=1e-12)
    assert near["first_contact"] == {"finger": 1, "point": [1.0, 0.0], "s": near["first_contact"]["s"],
                                     "ring": "hole", "travel": pytest.approx(0.2)}
    far = cage_ring_placement(tree, (1.0, 1.0), (1.0, -3.0))
    assert not far["caged"] and far["rotation_opening"] == pytest.approx(4.0) and far["caging_sets"] == []


def test_fingers_on_the_wrong_side_are_refused() -> None:
    tree = build_ring_tree(box(-2, -2, 4, 4), [box(0, 0, 2, 2)], 0)
    cases = [((1.0, -1.0), (1.0, -3.0), "finger_outside_hole"), ((1.0, 1.0), (1.0, -1.0), "finger_inside_object"),
             ((1.0, 1.0), (float("nan"), 0.0), "bad_grasp")]
    for p1, p2, code in cases:
        with pytest.raises(GraspError) as err:
            cage_ring_placement(tree, p1, p2)
        assert err.value.code == code, (p1, p2)
