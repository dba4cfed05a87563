"""Medial regions against brute force: winding numbers and sampled hemispheres.

The reference classifies a direction by the generalised winding number of
the whole mesh at a point a tiny step away along it (independent of the
link and pseudonormal machinery), and counts the components of the free
part of the hemisphere toward the other finger on a fine spherical grid
with ``scipy.ndimage.label``.
"""

import numpy as np
import pytest
import trimesh
from scipy import ndimage

from solver.spatial.contact import ContactSpace3D
from solver.spatial.features import VERTEX
from solver.spatial.graph import CagingGraph3D
from solver.spatial.medial import direction_states, medial_class
from solver.spatial.mesh import load_mesh
from solver.spatial.nodes import polychoron_nodes

from .conftest import random_rigid


def winding(mesh, q):
    """Generalised winding number of the mesh at points q (k, 3)."""
    tri = mesh.triangles[None] - q[:, None, None, :]
    a, b, c = tri[:, :, 0], tri[:, :, 1], tri[:, :, 2]
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    num = np.einsum("kij,kij->ki", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("kij,kij->ki", a, b) * lc + np.einsum("kij,kij->ki", b, c) * la \
        + np.einsum("kij,kij->ki", c, a) * lb
    return (2 * np.arctan2(num, den)).sum(axis=1) / (4 * np.pi)


def _step(sp, fid):
    """A step much smaller than every edge near the feature."""
    X = sp.feat.vertices
    faces = sp.feat.incident_faces(fid)
    tri = X[sp.feat.faces[faces]]
    return 1e-3 * np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).min()


def _point(sp, fid):
    kind, i = sp.feat.kind(fid)
    X = sp.feat.vertices
    if kind == VERTEX:
        return X[i]
    if kind == 1:
        return X[sp.feat.edges[i]].mean(axis=0)
    return X[sp.feat.faces[i]].mean(axis=0)


@pytest.fixture(scope="module")
def body():
    shape = trimesh.creation.box((3, 2, 1.5)).difference(
        trimesh.creation.box((1.0, 0.8, 3.0)).apply_translation((0.4, 0.2, 0.0)))
    shape = shape.union(trimesh.creation.icosphere(1, radius=0.7).apply_translation((-1.2, -0.8, 0.6)))
    shape.apply_transform(random_rigid(7))
    mesh, _ = load_mesh(shape)
    return mesh


def test_direction_state_matches_winding_number(body):
    sp = ContactSpace3D(body)
    rng = np.random.default_rng(0)
    checked = tangent = 0
    for fid in range(sp.feat.n_vertices + sp.feat.n_edges):
        W = rng.normal(size=(30, 3))
        W /= np.linalg.norm(W, axis=1, keepdims=True)
        states = direction_states(sp.links(fid), W)
        q = _point(sp, fid) + _step(sp, fid) * W
        inside = winding(body, q) > 0.5
        normals = sp.feat.normals[sp.feat.incident_faces(fid)]
        for w, st, ins in zip(W, states, inside):
            if st == "tangent":  # within the angle tolerance of an incident face: no side to check
                assert np.min(np.abs(normals @ w)) < 1e-5
                tangent += 1
                continue
            assert (st == "inside") == bool(ins)
            checked += 1
    assert checked > 3000 and tangent < 0.01 * checked


def _sampled_class(mesh, p, w, step, n_phi=128):
    e1 = np.cross(w, [1.0, 0, 0])
    if np.linalg.norm(e1) < 0.5:
        e1 = np.cross(w, [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(w, e1)
    # Rows crowd toward the rim: slivers of free space just above it are real components.
    theta = np.concatenate([np.linspace(0.01, np.pi / 2 - 0.05, 16), np.pi / 2 - np.geomspace(0.04, 1e-4, 16)])
    n_theta = len(theta)
    phi = np.arange(n_phi) / n_phi * 2 * np.pi
    T, P = np.meshgrid(theta, phi, indexing="ij")
    V = (np.cos(T)[..., None] * w + np.sin(T)[..., None] * (np.cos(P)[..., None] * e1 + np.sin(P)[..., None] * e2))
    free = winding(mesh, (p + step * V).reshape(-1, 3)).reshape(T.shape) < 0.5
    lab, n = ndimage.label(free)
    parent = list(range(n + 1))

    def find(x):
        while parent[x] != x:
            x = parent[x]
        return x

    for i in range(n_theta):  # the azimuth wraps around
        a, b = lab[i, 0], lab[i, -1]
        if a and b:
            parent[find(a)] = find(b)
    top = [x for x in lab[0] if x]  # the ring nearest w is one neighbourhood
    for x in top[1:]:
        parent[find(x)] = find(top[0])
    roots = {find(x) for x in range(1, n + 1)}
    return {0: "empty", 1: "connected"}.get(len(roots), "disconnected")


def _section_class(mesh, p, w, e, step, n=3600):
    """Reference at an edge (w is perpendicular to it): free runs of the upper half of the cross-section circle."""
    x = np.cross(w, e)
    ang = (np.arange(n) + 0.5) / n * np.pi
    V = np.cos(ang)[:, None] * x + np.sin(ang)[:, None] * w
    free = winding(mesh, p + step * V) < 0.5
    runs = int(free[0]) + int(np.count_nonzero(free[1:] & ~free[:-1]))
    return {0: "empty", 1: "connected"}.get(runs, "disconnected")


@pytest.mark.parametrize("count", [pytest.param(30, id="default"),
                                   pytest.param(200, id="fine", marks=pytest.mark.slow)])
def test_medial_class_matches_sampled_references(body, count):
    """Edges: the exact 2D cross-section, sampled in 1D. Vertices: the hemisphere, sampled in 2D,
    where no link direction lies near the rim (there regions may pinch at a rim point, which a
    grid cannot resolve)."""
    sp = ContactSpace3D(body)
    graph = CagingGraph3D(sp)
    F = sp.feat.n_faces
    rng = np.random.default_rng(1)
    keys, vals = polychoron_nodes(sp.feat, rng.integers(0, F, 400), rng.integers(0, F, 400))
    nodes = np.unique(keys[np.isfinite(vals) & (vals > 0.05)])
    seen = {"empty": 0, "connected": 0, "disconnected": 0}
    compared = 0
    for key in rng.choice(nodes, count, replace=False).tolist():
        a, b = sp.features_of(key)
        p1, p2 = sp.points(key)
        w = (p2 - p1) / np.linalg.norm(p2 - p1)
        assert graph.classify(key)["m1"] == medial_class(sp.links(a), w)
        for fid, p, ww in ((a, p1, w), (b, p2, -w)):
            kind, i = sp.feat.kind(fid)
            link = sp.links(fid)
            got = medial_class(link, ww)
            if kind == 1:
                e = link.loops[0][0][0]
                ref = _section_class(body, p, ww, e, _step(sp, fid))
            elif kind == VERTEX and np.min(np.abs(link.loops[0][0] @ ww)) > 0.05:
                ref = _sampled_class(body, p, ww, _step(sp, fid))
            else:
                continue
            assert got == ref, (key, fid)
            seen[got] += 1
            compared += 1
    assert compared >= count and seen["connected"] and seen["disconnected"], seen
