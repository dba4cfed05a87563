"""Every real mesh in data/3d is solved from at least one of its immobilizing grasps."""

import glob
import os

import numpy as np
import pytest

from schemas.cage3d import Cage3DResult
from solver.spatial.cage import cage3d
from solver.spatial.contact import ContactSpace3D
from solver.spatial.grasps import immobilizing_grasps
from solver.spatial.mesh import load_mesh

from .conftest import DATA


def _first_grasps(sp, mesh):
    """Immobilizing grasps near the extreme vertices, then near where centroid rays leave the mesh."""
    points = [mesh.vertices[pick(mesh.vertices[:, k])] for k in range(3) for pick in (np.argmin, np.argmax)]
    c = mesh.centroid
    for ray in np.vstack([np.eye(3), np.array([[1, 1, 1], [1, -1, 1], [-1, 1, 1], [1, 1, -1]]) / np.sqrt(3)]):
        hits, _, _ = mesh.ray.intersects_location([c - 2 * sp.feat.scale * ray], [ray])
        points.extend(hits)
    # The listing keeps grasps with a finger (not merely a feature) within the radius: widen it until one is found.
    for radius in (0.04, 0.12, 0.3):
        for p in points:
            found = immobilizing_grasps(sp, near=p, radius=radius * sp.feat.scale)["grasps"]
            if found:
                return found
    return []


@pytest.mark.parametrize("path", sorted(glob.glob(f"{DATA}/3d/*")), ids=os.path.basename)
def test_solved_from_an_immobilizing_grasp(path):
    mesh, report = load_mesh(path)
    sp = ContactSpace3D(mesh)
    grasps = _first_grasps(sp, mesh)
    assert grasps, "no immobilizing grasp found near the extreme vertices"
    g = grasps[0]
    res = cage3d(mesh, {"finger1": {"point": g["finger1"]["point"]}, "finger2": {"point": g["finger2"]["point"]}},
                 space=sp, mesh_report=report.to_dict())
    assert not res.squeezed
    assert res.immobilizing_grasp["opening"] == pytest.approx(g["opening"], rel=1e-9)
    assert res.immobilizing_grasp["critical"]["type"] == "immobilizing"
    assert res.escape_opening is not None and res.escape_opening >= g["opening"] - sp.eps
    Cage3DResult.model_validate(res.to_dict())
