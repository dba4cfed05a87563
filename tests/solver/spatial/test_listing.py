"""The 3D grasp listing (issue 16, items 4 and 11).

* ``near``/``radius`` filters by finger position: every listed grasp has a
  finger within the radius, and every grasp of the full listing with a
  finger within it is listed.
* Each listed grasp carries its escape opening and whether it cages, equal
  to what ``cage3d`` answers from that grasp; ``caging_only`` keeps exactly
  the caging ones; the shared graph gives the same answers as a fresh search
  per grasp.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.spatial.cage import caging_graph, cage3d, grasp_escape
from solver.spatial.contact import ContactSpace3D
from solver.spatial.grasps import immobilizing_grasps
from solver.spatial.listing import list_grasps

NEAR = np.array([-0.3, 0.08, -0.4])
RADIUS = 0.1


def _finger_distance(g: dict, p: np.ndarray) -> float:
    return min(float(np.linalg.norm(np.asarray(g[f]["point"]) - p)) for f in ("finger1", "finger2"))


def _key(g: dict) -> tuple:
    return (tuple(np.round(g["finger1"]["point"], 9)), tuple(np.round(g["finger2"]["point"], 9)))


def test_near_filters_by_finger_position(angle_block):
    space = ContactSpace3D(angle_block)
    near = immobilizing_grasps(space, near=NEAR, radius=RADIUS)["grasps"]
    assert near  # a long edge of a far grasp passes within RADIUS too: that one must not be listed
    assert all(_finger_distance(g, NEAR) <= RADIUS for g in near)
    everything = immobilizing_grasps(space)["grasps"]
    expected = {_key(g) for g in everything if _finger_distance(g, NEAR) <= RADIUS}
    assert {_key(g) for g in near} == expected


def test_listed_escapes_equal_cage3d(angle_block):
    space = ContactSpace3D(angle_block)
    listed = list_grasps(space)
    grasps = listed["grasps"]
    assert grasps and listed["stats"]["tunnels"] == "complete"
    caging = [g for g in grasps if g["caged"]]
    assert caging and len(caging) < len(grasps)
    sample = grasps[:6] + caging[:6]
    for g in sample:
        spec = {f: {"point": g[f]["point"]} for f in ("finger1", "finger2")}
        res = cage3d(angle_block, spec, space=space, trace=False)
        assert res.escape_opening == pytest.approx(g["escape_opening"], abs=space.eps)
        assert res.grasp_caged == g["caged"]
        assert g["caged"] == (g["escape_opening"] > g["opening"] + space.eps)
    only = list_grasps(space, caging_only=True)["grasps"]
    assert [_key(g) for g in only] == [_key(g) for g in caging]


def test_shared_graph_equals_one_search_per_grasp(angle_block):
    listed = list_grasps(ContactSpace3D(angle_block))["grasps"]
    space = ContactSpace3D(angle_block)
    out = immobilizing_grasps(space, with_keys=True)
    for key, g in zip(out["keys"], listed):
        graph, _, _ = caging_graph(space)  # a fresh graph per grasp: nothing carried between searches
        esc, caged, _ = grasp_escape(graph, key)
        assert esc == pytest.approx(g["escape_opening"], abs=space.eps)
        assert caged == g["caged"]


def test_listing_without_escapes_says_unknown(angle_block):
    space = ContactSpace3D(angle_block)
    res = list_grasps(space, near=NEAR, radius=RADIUS, escapes=False)
    assert res["stats"]["searches"] == 0
    assert all(g["escape_opening"] is None and g["caged"] is None for g in res["grasps"])
