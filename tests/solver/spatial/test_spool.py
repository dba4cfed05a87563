"""Spools: a 2D polygon's escape opening equals its spool's 3D one (docs/design.md#spatial-nodes).

Between two large, thick flanges every 3D path around the prism projects to
a 2D path around the polygon with no larger opening, and every 2D path lifts
to the groove's mid-height, so a grasp in the groove has the polygon's 2D
escape opening. The 2D side comes from the planar solver (chapter 2 with its
own tunnel edges); the 3D side never sees the polygon, only the spool mesh.
"""

import numpy as np
import pytest

from solver.planar import cage2d, immobilizing_grasps
from solver.polygon import normalize_polygon
from solver.spatial.cage import cage3d
from solver.spatial.contact import ContactSpace3D
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import spool

from .shapes import SPOOL_POLYGONS

HEIGHT = 1.0


def _grasps(name, limit):
    poly, _ = normalize_polygon(SPOOL_POLYGONS[name])
    found = [g for g in immobilizing_grasps(poly) if g.get("immobilizing", True)]
    return poly, found[:limit]


@pytest.mark.parametrize("name", sorted(SPOOL_POLYGONS))
def test_spool_escape_opening_equals_2d(name):
    poly, grasps = _grasps(name, 2)
    assert grasps, f"{name}: the planar solver lists no immobilizing grasp"
    mesh, _ = load_mesh(spool(np.asarray(SPOOL_POLYGONS[name], dtype=float), height=HEIGHT))
    space = ContactSpace3D(mesh)
    for g in grasps:
        p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
        r2 = cage2d(poly, {"finger1": {"point": p1}, "finger2": {"point": p2}})
        r3 = cage3d(mesh, {"finger1": {"point": (*p1, HEIGHT / 2)}, "finger2": {"point": (*p2, HEIGHT / 2)}},
                    space=space)
        assert r2.caged and r3.caged
        assert r3.immobilizing_grasp["opening"] == pytest.approx(r2.immobilizing_grasp["opening"], rel=1e-12)
        assert r3.escape_opening == pytest.approx(r2.escape_opening, rel=1e-12, abs=1e-12)
        assert r3.immobilizing_grasp["critical"]["type"] == "immobilizing"
        levels = [c["max_opening"] for c in r3.caging_sets]
        assert levels == sorted(levels) and levels[-1] == pytest.approx(r3.escape_opening)


def test_spool_comparison_covers_every_grasp_of_one_shape():
    """All immobilizing grasps of the comb, not just the first two."""
    poly, grasps = _grasps("comb", 100)
    mesh, _ = load_mesh(spool(np.asarray(SPOOL_POLYGONS["comb"], dtype=float), height=HEIGHT))
    space = ContactSpace3D(mesh)
    for g in grasps:
        p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
        r2 = cage2d(poly, {"finger1": {"point": p1}, "finger2": {"point": p2}})
        r3 = cage3d(mesh, {"finger1": {"point": (*p1, 0.3)}, "finger2": {"point": (*p2, 0.3)}}, space=space)
        assert r3.escape_opening == pytest.approx(r2.escape_opening, rel=1e-12)
