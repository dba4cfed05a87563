"""The matrix-product pair scan against the per-pair geometry it replaces.

The reference takes every pair of features of two kinds with
:func:`solver.spatial.grasps.scan_pairs` (closest points computed pair by
pair, as the node definitions say) and applies the receding test to each;
the scan of :mod:`solver.spatial.receding` must give exactly the same pairs.
"""

import numpy as np
import pytest
import trimesh

from solver.spatial.contact import ContactSpace3D
from solver.spatial.grasps import scan_pairs, surface_directions
from solver.spatial.mesh import load_mesh
from solver.spatial.receding import Receding, receding_keys
from solver.spatial.synthetic import dimpled_slab, spool
from solver.tolerance import TOL

from .conftest import DATA, random_rigid
from .shapes import SPOOL_POLYGONS

COMBINATIONS = [(0, "V", True), (0, "E", True), (0, "F", True), (1, "E", True), (1, "V", False), (2, "V", False)]


def _reference(space: ContactSpace3D, S: np.ndarray, A: np.ndarray, kind: str, after: bool) -> set[int]:
    fa, fb, p1, p2 = scan_pairs(space, A, kind, after)
    r = p2 - p1
    d = np.linalg.norm(r, axis=1)
    big = d > space.eps
    fa, fb, w = fa[big], fb[big], r[big] / d[big, None]
    keep = (np.einsum("mkj,mj->mk", S[fa], w).max(axis=1) <= TOL.mesh_angle) & (
        np.einsum("mkj,mj->mk", S[fb], -w).max(axis=1) <= TOL.mesh_angle)
    return set((fa[keep] * space.nf + fb[keep]).tolist())


def _rows(feat, row_kind: int) -> np.ndarray:
    start = (0, feat.n_vertices, feat.n_vertices + feat.n_edges)[row_kind]
    count = (feat.n_vertices, feat.n_edges, feat.n_faces)[row_kind]
    return start + np.arange(count)


def _tilted_angle_block():
    mesh = trimesh.load(f"{DATA}/3d/angle_block.STL")
    mesh.apply_transform(random_rigid(4))
    return mesh


MESHES = {
    "angle_block": lambda: trimesh.load(f"{DATA}/3d/angle_block.STL"),
    "angle_block_tilted": _tilted_angle_block,
    "cube_7_8": lambda: trimesh.load(f"{DATA}/3d/7_8ths_cube.stl"),
    "dimpled_slab": lambda: dimpled_slab(6.0, 1.0, 0.3, 1.0),
    "c_spool": lambda: spool(np.asarray(SPOOL_POLYGONS["c_shape"], dtype=float)),
}


@pytest.fixture(scope="module", params=sorted(MESHES))
def space(request):
    mesh, _ = load_mesh(MESHES[request.param]())
    return ContactSpace3D(mesh)


@pytest.mark.parametrize("row_kind,kind,after", COMBINATIONS)
def test_scan_equals_pairwise_reference(space, row_kind, kind, after):
    feat = space.feat
    S = surface_directions(feat)
    A = _rows(feat, row_kind)
    expected = _reference(space, S, A, kind, after)
    got = receding_keys(feat, S, A, kind, after, Receding(feat, S))
    assert len(got) == len(set(got))
    assert set(got) == expected


def test_a_subset_of_rows_gives_the_pairs_of_those_rows(space):
    feat = space.feat
    S = surface_directions(feat)
    rng = np.random.default_rng(0)
    scan = Receding(feat, S)
    for row_kind, kind, _ in COMBINATIONS:
        A = _rows(feat, row_kind)
        some = np.sort(rng.choice(A, size=min(len(A), 7), replace=False))
        assert set(receding_keys(feat, S, some, kind, False, scan)) == _reference(space, S, some, kind, False)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["busted.STL", "idler_riser.STL"])
def test_scan_equals_reference_on_larger_parts(name):
    mesh, _ = load_mesh(f"{DATA}/3d/{name}")
    sp = ContactSpace3D(mesh)
    S = surface_directions(sp.feat)
    scan = Receding(sp.feat, S)
    for row_kind, kind, after in COMBINATIONS:
        A = _rows(sp.feat, row_kind)
        assert set(receding_keys(sp.feat, S, A, kind, after, scan)) == _reference(sp, S, A, kind, after)
