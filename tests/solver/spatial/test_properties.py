"""Properties: convex solids have no squeezing cage; random placements never crash."""

import numpy as np
import pytest
import trimesh

from solver.errors import CagingError
from solver.spatial.cage import cage3d
from solver.spatial.contact import ContactSpace3D
from solver.spatial.grasps import immobilizing_grasps
from solver.spatial.mesh import load_mesh


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_convex_hulls_have_no_two_finger_cage(seed):
    """On a generic convex polytope the surface near one finger always approaches the other."""
    rng = np.random.default_rng(seed)
    hull = trimesh.convex.convex_hull(rng.normal(size=(30, 3)) * [3.0, 2.0, 1.0])
    mesh, _ = load_mesh(hull)
    sp = ContactSpace3D(mesh)
    assert immobilizing_grasps(sp)["grasps"] == []
    points, _ = trimesh.sample.sample_surface(mesh, 20, seed=seed)
    for p, q in zip(points[::2], points[1::2]):
        res = cage3d(mesh, {"finger1": {"point": p}, "finger2": {"point": q}}, space=sp, trace=False)
        assert not res.caged and res.escape_point is not None


def test_random_surface_placements_never_crash(angle_block):
    rng = np.random.default_rng(3)
    points, _ = trimesh.sample.sample_surface(angle_block, 40, seed=3)
    sp = ContactSpace3D(angle_block)
    for _ in range(20):
        i, j = rng.choice(len(points), 2, replace=False)
        try:
            res = cage3d(angle_block, {"finger1": {"point": points[i]}, "finger2": {"point": points[j]}},
                         space=sp, trace=False, max_nodes=2000)
        except CagingError:
            continue
        assert res.caged in (True, False)
        if res.caged:
            levels = [c["max_opening"] for c in res.caging_sets]
            assert levels == sorted(levels)
            assert res.immobilizing_grasp["opening"] < levels[0] <= res.escape_opening + sp.eps
