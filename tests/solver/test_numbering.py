"""Feature references in the caller's numbering land on the same place of the normalised object.

The expected places are computed independently of ``solver.numbering``: vertex and
edge positions from the input coordinates, arc-length points with shapely's
``LineString.interpolate`` along the input ring, mesh points from the input faces.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh

from solver.errors import GraspError
from solver.numbering import MeshNumbering, PolygonNumbering, mesh_edges
from solver.polygon import normalize_polygon

RNG = np.random.default_rng(20261217)


def _messy_ring(rng: np.random.Generator) -> np.ndarray:
    """A star-shaped ring with inserted collinear and duplicate vertices, either orientation, closed or not."""
    n = int(rng.integers(5, 12))
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(1.0, 3.0, n)
    ring = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    out = []
    for i in range(n):
        out.append(ring[i])
        if rng.random() < 0.3:
            out.append(ring[i].copy())
        if rng.random() < 0.3:
            out.append(0.6 * ring[i] + 0.4 * ring[(i + 1) % n])
    out = np.array(out)
    out = np.roll(out, int(rng.integers(0, len(out))), axis=0)
    if rng.random() < 0.5:
        out = out[::-1]
    if rng.random() < 0.5:
        out = np.vstack([out, out[:1]])
    return out


def _on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    return shapely.LineString([a, b]).distance(shapely.Point(p)) <= tol


def _place(spec: dict, poly) -> np.ndarray:
    if "vertex" in spec:
        return poly.vertices[spec["vertex"]]
    return np.asarray(spec["point"])


@pytest.mark.parametrize("trial", range(40))
def test_polygon_references_keep_their_place(trial: int) -> None:
    rng = np.random.default_rng(trial)
    ring = _messy_ring(rng)
    poly, report = normalize_polygon(ring)
    num = PolygonNumbering(ring, poly.vertices, report.index_map)
    closed = np.allclose(ring[0], ring[-1])
    n = len(ring) - closed
    assert num.n == n
    line = shapely.LineString(np.vstack([ring[:n], ring[:1]]))
    boundary = shapely.Polygon(poly.vertices).exterior
    for i in range(n):
        place = _place(num.vertex(i), poly)
        assert np.allclose(place, ring[i], atol=1e-12)
        a, b = ring[i], ring[(i + 1) % n]
        if np.hypot(*(b - a)) < 1e-12:
            with pytest.raises(GraspError) as err:
                num.edge(i)
            assert err.value.code == "feature_removed"
            continue
        e = num.edge(i)
        ta, tb = poly.vertices[e], poly.vertices[(e + 1) % poly.n]
        assert _on_segment(a, ta, tb) and _on_segment(b, ta, tb), (i, e)
    for s in rng.uniform(-5, 3 * line.length, 10):
        expected = np.asarray(line.interpolate(s % line.length).coords[0])
        got = _place(num.arc_point(s), poly)
        assert np.allclose(got, expected, atol=1e-9)
        assert boundary.distance(shapely.Point(got)) <= 1e-9


def test_polygon_indices_beyond_the_input_are_refused() -> None:
    ring = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    poly, report = normalize_polygon(ring)
    num = PolygonNumbering(ring, poly.vertices, report.index_map)
    for call in (
        lambda: num.vertex(4),
        lambda: num.edge(-1),
        lambda: num.finger({"edge": 7}, "grasp.finger2"),
    ):
        with pytest.raises(GraspError) as err:
            call()
        assert err.value.code == "bad_feature_index"
    with pytest.raises(GraspError) as err:
        num.edge(9, "triads[0][1]", "bad_triad")
    assert (
        err.value.code == "bad_triad" and err.value.location["field"] == "triads[0][1]"
    )


def _shuffled_mesh(
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, trimesh.Trimesh]:
    """An icosphere with shuffled vertices and faces, rotated corners, some faces flipped... kept consistent."""
    base = trimesh.creation.icosphere(subdivisions=1)
    perm = rng.permutation(len(base.vertices))
    inverse = np.argsort(perm)
    v = base.vertices[perm]
    f = inverse[base.faces]
    f = f[rng.permutation(len(f))]
    f = np.roll(f, int(rng.integers(0, 3)), axis=1)
    if rng.random() < 0.5:
        f = f[:, ::-1]
    return v, f, base


@pytest.mark.parametrize("trial", range(10))
def test_mesh_references_keep_their_place(trial: int) -> None:
    rng = np.random.default_rng(100 + trial)
    v, f, _ = _shuffled_mesh(rng)
    target = trimesh.Trimesh(v, f, process=True)
    target.fix_normals()
    tv, tf = np.asarray(target.vertices), np.asarray(target.faces)
    order = np.lexsort(tv.T[::-1])
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    tv, tf = tv[order], rank[tf]
    num = MeshNumbering.by_position(v, f, tv, tf, snap=1e-9)
    for i in rng.integers(0, len(v), 8):
        assert np.allclose(tv[num.finger({"vertex": int(i)}, "g")["vertex"]], v[i])
    for j in rng.integers(0, len(f), 8):
        w = rng.dirichlet([2, 2, 2])
        out = num.finger({"face": int(j), "barycentric": w.tolist()}, "g")
        assert np.allclose(
            np.asarray(out["barycentric"]) @ tv[tf[out["face"]]], w @ v[f[j]]
        )
    edges_in, edges_t = mesh_edges(f), mesh_edges(tf)
    for e in rng.integers(0, len(edges_in), 8):
        t = float(rng.uniform(0.05, 0.95))
        out = num.finger({"edge": int(e), "t": t}, "g")
        a, b = v[edges_in[e]]
        ta, tb = tv[edges_t[out["edge"]]]
        assert np.allclose(ta + out["t"] * (tb - ta), a + t * (b - a))
    assert sorted(x for x in num.face_map() if x is not None) == list(range(len(tf)))


def test_mesh_removed_and_missing_features_are_refused() -> None:
    v, f, _ = _shuffled_mesh(np.random.default_rng(7))
    extra = np.vstack([v, [[9.0, 9.0, 9.0]]])
    faces = np.vstack([f, [[f[0, 0], f[0, 0], f[0, 1]]]])
    num = MeshNumbering.by_position(extra, faces, v, f, snap=1e-9)
    with pytest.raises(GraspError) as err:
        num.finger({"vertex": len(v)}, "grasp.finger1")
    assert (
        err.value.code == "feature_removed"
        and err.value.location["field"] == "grasp.finger1.vertex"
    )
    with pytest.raises(GraspError) as err:
        num.finger({"face": len(f)}, "grasp.finger2")
    assert err.value.code == "feature_removed"
    with pytest.raises(GraspError) as err:
        num.finger({"face": len(f) + 1}, "grasp.finger2")
    assert err.value.code == "bad_feature_index"
    assert num.index_map()[len(v)] is None and num.face_map()[len(f)] is None
