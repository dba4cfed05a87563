"""Metamorphic relations: rigid motions, re-ordering, re-triangulation, scaling."""

import numpy as np
import pytest
import trimesh

from solver.spatial.cage import cage3d
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import spool

from .conftest import DATA, random_rigid
from .shapes import SPOOL_POLYGONS

# A grasp of each object (an immobilizing grasp of the untransformed mesh) and its answer.
CASES = {
    "h_spool": (lambda: spool(np.asarray(SPOOL_POLYGONS["h_shape"], dtype=float)), ((1.5, 1.0, 0.5), (1.5, 2.0, 0.5))),
    "angle_block": (lambda: trimesh.load(f"{DATA}/3d/angle_block.STL"), None),
}


def _angle_block_grasp(mesh):
    from solver.spatial.contact import ContactSpace3D
    from solver.spatial.grasps import immobilizing_grasps

    sp = ContactSpace3D(mesh)
    p = mesh.vertices[np.argmin(mesh.vertices[:, 0])]
    g = next(g for g in immobilizing_grasps(sp, near=p, radius=0.3 * sp.feat.scale)["grasps"]
             if cage3d(mesh, _spec(g["finger1"]["point"], g["finger2"]["point"]), space=sp).caged)
    return g["finger1"]["point"], g["finger2"]["point"]


def _spec(p1, p2):
    return {"finger1": {"point": tuple(p1)}, "finger2": {"point": tuple(p2)}}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    build, grasp = CASES[request.param]
    mesh, _ = load_mesh(build())
    if grasp is None:
        grasp = _angle_block_grasp(mesh)
    base = cage3d(mesh, _spec(*grasp))
    assert base.caged
    return mesh, np.asarray(grasp, dtype=float), base


def _same(res, base, k=1.0):
    assert res.caged == base.caged
    assert res.immobilizing_grasp["opening"] == pytest.approx(k * base.immobilizing_grasp["opening"], rel=1e-7)
    assert res.escape_opening == pytest.approx(k * base.escape_opening, rel=1e-7)
    assert len(res.caging_sets) == len(base.caging_sets)
    for a, b in zip(res.caging_sets, base.caging_sets):
        assert a["max_opening"] == pytest.approx(k * b["max_opening"], rel=1e-7)


@pytest.mark.parametrize("seed", [11, 12])
def test_rigid_motion(case, seed):
    mesh, grasp, base = case
    m = random_rigid(seed)
    moved = mesh.copy()
    moved.apply_transform(m)
    g = trimesh.transform_points(grasp, m)
    _same(cage3d(load_mesh(moved)[0], _spec(*g)), base)


def test_mirror(case):
    mesh, grasp, base = case
    m = np.diag([-1.0, 1.0, 1.0, 1.0])
    moved = mesh.copy()
    moved.apply_transform(m)  # trimesh flips the winding of a reflected mesh
    g = trimesh.transform_points(grasp, m)
    _same(cage3d(load_mesh(moved)[0], _spec(*g)), base)


def test_reordered_vertices_and_faces(case):
    mesh, grasp, base = case
    rng = np.random.default_rng(5)
    perm = rng.permutation(len(mesh.vertices))
    inv = np.argsort(perm)
    faces = inv[mesh.faces][rng.permutation(len(mesh.faces))]
    faces = np.roll(faces, 1, axis=1)  # each triangle starts at another corner
    shuffled, _ = load_mesh({"vertices": mesh.vertices[perm], "faces": faces})
    _same(cage3d(shuffled, _spec(*grasp)), base)


def test_retriangulated_flat_regions(case):
    mesh, grasp, base = case
    finer = mesh.subdivide()  # every triangle split in four: same surface, new flat edges and vertices
    assert len(finer.faces) == 4 * len(mesh.faces)
    _same(cage3d(load_mesh(finer)[0], _spec(*grasp)), base)


def test_scaling(case):
    mesh, grasp, base = case
    k = 3.7
    big = mesh.copy()
    big.apply_scale(k)
    _same(cage3d(load_mesh(big)[0], _spec(*(grasp * k))), base, k)
