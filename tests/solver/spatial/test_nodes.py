"""Nodes against brute force: closest pairs sampled on the features themselves."""

import numpy as np
import pytest
import trimesh

from solver.spatial.contact import ContactSpace3D
from solver.spatial.features import EDGE, FACE, VERTEX
from solver.spatial.mesh import load_mesh
from solver.spatial.nodes import polychoron_nodes

from .conftest import random_rigid


def _samples(feat, fid, n=40):
    """Points densely covering a feature's closure, (k, 3) float."""
    kind, i = feat.kind(fid)
    X = feat.vertices
    if kind == VERTEX:
        return X[i][None]
    if kind == EDGE:
        t = np.linspace(0, 1, 4 * n)[:, None]
        a, b = X[feat.edges[i]]
        return a + t * (b - a)
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    keep = u + v <= 1
    u, v = u[keep], v[keep]
    a, b, c = X[feat.faces[i]]
    return a + u[:, None] * (b - a) + v[:, None] * (c - a)


def _mesh(seed):
    ball = trimesh.creation.icosphere(1, radius=0.9).apply_translation((1.4, 0.6, 0.7))
    body = trimesh.creation.box((3, 2, 1.5)).difference(ball)
    body.apply_transform(random_rigid(seed))
    mesh, _ = load_mesh(body)
    return mesh


@pytest.mark.parametrize("seed", [0, 1])
def test_node_values_are_the_minimum_over_the_feature_pair(seed):
    mesh = _mesh(seed)
    sp = ContactSpace3D(mesh)
    feat = sp.feat
    rng = np.random.default_rng(seed)
    fi = rng.integers(0, feat.n_faces, 40)
    fj = rng.integers(0, feat.n_faces, 40)
    keys, vals = polychoron_nodes(feat, fi, fj)
    checked = 0
    for k, v in zip(keys.ravel().tolist(), vals.ravel().tolist()):
        if not np.isfinite(v):
            continue
        a, b = sp.features_of(k)
        p1, p2 = sp.points(k)
        assert np.linalg.norm(p1 - p2) == pytest.approx(v, abs=1e-12)
        A, B = _samples(feat, a), _samples(feat, b)
        brute = np.min(np.linalg.norm(A[:, None] - B[None], axis=2))
        # The node is a pair of points on the features, and nothing sampled is closer.
        assert v <= brute + 1e-12
        assert np.min(np.linalg.norm(A - p1, axis=1)) < 0.05 * feat.scale
        checked += 1
    assert checked > 200


def test_every_candidate_pair_kind_occurs():
    mesh = _mesh(3)
    sp = ContactSpace3D(mesh)
    F = sp.feat.n_faces
    keys, vals = polychoron_nodes(sp.feat, np.repeat(np.arange(F), F)[:20000], np.tile(np.arange(F), F)[:20000])
    kinds = {sp.node_type(k) for k in keys[np.isfinite(vals)].tolist()}
    assert kinds == {"VV", "VE", "EV", "VF", "FV", "EE"}


def test_invalid_pairs_are_excluded():
    mesh = _mesh(4)
    sp = ContactSpace3D(mesh)
    feat = sp.feat
    F = feat.n_faces
    keys, vals = polychoron_nodes(feat, np.arange(F), np.arange(F))
    ok = np.isfinite(vals)
    for k, v in zip(keys[ok].tolist(), vals[ok].tolist()):
        a, b = sp.features_of(k)
        if a == b:
            assert feat.kind(a)[0] == VERTEX and v == 0.0
        else:
            # On one triangle, only distinct vertices or a vertex and the opposite side form nodes.
            assert feat.kind(a)[0] != FACE and feat.kind(b)[0] != FACE
            assert v > 0
