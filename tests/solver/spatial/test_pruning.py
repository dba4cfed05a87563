"""Spatial pruning of the pair scan and rays cut at the other finger change no answer (issue 13).

The pruned scan (:mod:`solver.spatial.pruning`) is compared with the
unpruned one, pair for pair and in order, on meshes with flat regions,
curved ones, a mesh far from the origin and a subdivided one; each
rule-out decision is checked against the exact test it claims to imply;
whole tunnel tables are compared with the reference path (every pair, whole
rays) with ``==``; and rays cut at a reach are compared with whole rays.
"""

import numpy as np
import pytest
import trimesh

from solver.spatial.contact import ContactSpace3D
from solver.spatial.grasps import surface_directions, surface_minima
from solver.spatial.mesh import load_mesh
from solver.spatial.receding import Receding, confirm, receding_keys
from solver.spatial.retraction import RayCaster
from solver.spatial.synthetic import dimpled_slab, spool
from solver.spatial.tunnels import build_tunnel_table

from .conftest import DATA, c_clamp, random_rigid
from .shapes import SPOOL_POLYGONS

COMBINATIONS = [(0, "V", True), (0, "E", True), (0, "F", True), (1, "E", True), (1, "V", False), (2, "V", False)]


def _far_block():
    mesh = trimesh.load(f"{DATA}/3d/angle_block.STL")
    mesh.apply_transform(random_rigid(7))
    mesh.apply_translation((4.0e4, -2.5e4, 1.0e4))  # rounding of large coordinates is in the margin
    return mesh


MESHES = {
    "angle_block": lambda: trimesh.load(f"{DATA}/3d/angle_block.STL"),
    "angle_block_far": _far_block,
    "angle_block_subdivided": lambda: trimesh.load(f"{DATA}/3d/angle_block.STL").subdivide(),
    "octagonal_pocket": lambda: trimesh.load(f"{DATA}/3d/octagonal_pocket.stl"),
    "dimpled_slab": lambda: dimpled_slab(6.0, 1.0, 0.3, 1.0),
    "c_spool": lambda: spool(np.asarray(SPOOL_POLYGONS["c_shape"], dtype=float)),
    "c_clamp": c_clamp,
    "sphere": lambda: trimesh.creation.icosphere(3),
}


@pytest.fixture(scope="module", params=sorted(MESHES))
def space(request):
    mesh, _ = load_mesh(MESHES[request.param]())
    return ContactSpace3D(mesh)


def _rows(feat, row_kind: int) -> np.ndarray:
    start = (0, feat.n_vertices, feat.n_vertices + feat.n_edges)[row_kind]
    count = (feat.n_vertices, feat.n_edges, feat.n_faces)[row_kind]
    return start + np.arange(count)


def test_pruned_scan_is_the_unpruned_scan_in_order(space):
    feat = space.feat
    S = surface_directions(feat)
    pruned, full = Receding(feat, S), Receding(feat, S, prune=False)
    for row_kind, kind, after in COMBINATIONS:
        A = _rows(feat, row_kind)
        assert receding_keys(feat, S, A, kind, after, pruned) == receding_keys(feat, S, A, kind, after, full)


def test_pruned_candidates_are_a_subset_of_the_unpruned_ones(space):
    """Before the exact test too: pruning only removes candidates."""
    feat = space.feat
    S = surface_directions(feat)
    pruned, full = Receding(feat, S), Receding(feat, S, prune=False)
    rows = np.arange(feat.n_vertices)
    got = set(zip(*(x.tolist() for x in pruned.vertex_edge(rows))))
    every = set(zip(*(x.tolist() for x in full.vertex_edge(rows))))
    assert got <= every


def test_every_ruled_out_pair_fails_the_exact_test(space):
    """The claim pruning rests on, checked pair by pair: a feature's rule-out of a box holding one partner
    implies that :func:`confirm` rejects the pair (with the partner's box as tight as it gets)."""
    feat = space.feat
    S = surface_directions(feat)
    scan = Receding(feat, S)
    V, E = feat.n_vertices, feat.n_edges
    rng = np.random.default_rng(1)
    ruled = 0
    for (row_kind, col_kind), offsets in {(0, 0): (0, 0), (0, 1): (0, V), (0, 2): (0, V + E), (1, 1): (V, V)}.items():
        rows_g, cols_g = scan.groups[row_kind], scan.groups[col_kind]
        n_rows, n_cols = len(rows_g.centre), len(cols_g.centre)
        rows = rng.choice(n_rows, size=min(n_rows, 40), replace=False)
        cols = rng.choice(n_cols, size=min(n_cols, 300), replace=False)
        lo, hi = cols_g.boxes([np.array([c]) for c in cols])
        out = rows_g.rules_out(rows, 0.5 * (lo + hi), 0.5 * (hi - lo))
        # The partner's own constraints against the row feature's box.
        rlo, rhi = rows_g.boxes([np.array([r]) for r in rows])
        back = np.stack(
            [cols_g.rules_out(cols, 0.5 * (a + b)[None], 0.5 * (b - a)[None])[:, 0] for a, b in zip(rlo, rhi)]
        )
        r, c = np.nonzero(out | back)
        fa, fb = rows[r] + offsets[0], cols[c] + offsets[1]
        keep = fa != fb
        ruled += int(keep.sum())
        assert not confirm(feat, S, fa[keep], fb[keep]).any()
    assert ruled > 0


@pytest.mark.parametrize("name", ["angle_block", "angle_block_far", "dimpled_slab", "c_spool", "c_clamp", "sphere"])
def test_tunnel_table_is_the_reference_table(name):
    mesh, _ = load_mesh(MESHES[name]())
    new = build_tunnel_table(ContactSpace3D(mesh))
    ref = build_tunnel_table(ContactSpace3D(mesh), reference=True)
    assert np.array_equal(new.sources, ref.sources)
    assert np.array_equal(new.targets, ref.targets)


def test_the_c_clamp_table_is_not_empty():
    """So that the table comparison above compares tunnels, not two empty tables."""
    mesh, _ = load_mesh(c_clamp())
    assert len(build_tunnel_table(ContactSpace3D(mesh)).sources) > 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["angle_block_subdivided", "octagonal_pocket"])
def test_tunnel_table_is_the_reference_table_on_larger_meshes(name):
    mesh, _ = load_mesh(MESHES[name]())
    new = build_tunnel_table(ContactSpace3D(mesh))
    ref = build_tunnel_table(ContactSpace3D(mesh), reference=True)
    assert np.array_equal(new.sources, ref.sources)
    assert np.array_equal(new.targets, ref.targets)


def test_surface_minima_keeps_its_order(space):
    """The listing of grasps reads the scan in order (plateau representatives)."""
    assert surface_minima(space) == surface_minima(space, prune=False)


@pytest.mark.parametrize("name", ["angle_block", "c_clamp", "sphere"])
def test_rays_within_reach_are_the_whole_rays(name):
    mesh, _ = load_mesh(MESHES[name]())
    sp = ContactSpace3D(mesh)
    rng = np.random.default_rng(3)
    n = 400
    # Rays from vertices and from face centres (a ray through an edge or a vertex is common there).
    starts = np.r_[
        mesh.vertices[rng.integers(len(mesh.vertices), size=n // 2)],
        mesh.triangles_center[rng.integers(len(mesh.faces), size=n // 2)],
    ]
    directions = np.r_[rng.normal(size=(n // 2, 3)), -mesh.face_normals[rng.integers(len(mesh.faces), size=n // 2)]]
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    reach = rng.uniform(0.05, 1.0, size=n) * sp.feat.scale
    rays = RayCaster(mesh, sp.feat.scale)
    t_all, f_all = rays.first_hits(starts, directions)
    t_cut, f_cut = rays.first_hits(starts, directions, reach)
    within = t_all < reach
    assert within.sum() > n // 4
    assert np.array_equal(t_cut[within], t_all[within])
    assert np.array_equal(f_cut[within], f_all[within])
    assert np.all(t_cut[~within] >= reach[~within])
