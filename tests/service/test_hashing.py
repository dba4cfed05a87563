"""Canonical forms and content hashes, from their definitions."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

import service.hashing as hashing
from service.hashing import canonical_mesh, canonical_polygon, object_id, quantum_for
from solver.errors import GeometryError

from .shapes import BAD, MESHES, WAIST


def test_polygon_invariances_and_canonical_start() -> None:
    base = canonical_polygon(WAIST)
    rng = np.random.default_rng(0)
    for _ in range(10):
        k = int(rng.integers(len(WAIST)))
        ring = WAIST[k:] + WAIST[:k]
        if rng.random() < 0.5:
            ring = ring[::-1]
        assert canonical_polygon(ring).id == base.id
    v = base.vertices
    assert tuple(v[0]) == min(map(tuple, v))  # starts at the lexicographically smallest vertex
    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    assert area2 > 0  # counter-clockwise
    assert np.all(np.mod(v / base.quantum, 1) == 0)  # exact grid multiples


def test_quantum_is_a_power_of_two_tied_to_the_size() -> None:
    for scale in (1e-3, 0.7, 1.0, 3.0, 1e4):
        q = quantum_for(np.asarray(WAIST, float) * scale, "polygon")
        diag = 5.0 * scale
        assert math.log2(q) == int(math.log2(q))
        assert diag / 2**32 <= q < diag / 2**31 * 2


def test_finite_coordinates_only() -> None:
    bad = [list(p) for p in WAIST]
    bad[4] = [math.inf, 0]
    with pytest.raises(GeometryError) as e:
        canonical_polygon(bad)
    assert e.value.code == "non_finite_coordinate" and e.value.location == {"vertex": 4}
    with pytest.raises(GeometryError) as e:
        canonical_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, math.nan]], [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    assert e.value.code == "non_finite_coordinate"


def test_hash_prefix_has_schema_and_solver_version(monkeypatch: pytest.MonkeyPatch) -> None:
    obj = canonical_polygon(WAIST)
    before = object_id(obj)
    monkeypatch.setattr(hashing, "SOLVER_VERSION", "999.0")
    assert object_id(obj) != before
    monkeypatch.undo()
    monkeypatch.setattr(hashing, "OBJECT_SCHEMA", "2")
    assert object_id(obj) != before


def test_hash_sees_sub_grid_but_not_below_grid_changes() -> None:
    obj = canonical_polygon(WAIST)
    moved = [list(p) for p in WAIST]
    moved[3] = [moved[3][0] + 4 * obj.quantum, moved[3][1]]
    assert canonical_polygon(moved).id != obj.id
    jitter = [list(p) for p in WAIST]
    jitter[3] = [jitter[3][0] + 0.2 * obj.quantum, jitter[3][1]]
    assert canonical_polygon(jitter).id == obj.id


def test_mesh_canonical_form_sorted_and_outward() -> None:
    box = trimesh.creation.box(extents=(1, 2, 3))
    c = canonical_mesh(box.vertices, box.faces[:, ::-1])
    assert any(ch["kind"] == "orientation_reversed" for ch in c.changes)
    v, f = c.vertices, c.faces
    assert [tuple(r) for r in v] == sorted(map(tuple, v))
    assert np.all(f[:, 0] < f[:, 1]) and np.all(f[:, 0] < f[:, 2])
    assert [tuple(r) for r in f] == sorted(map(tuple, f))
    assert trimesh.Trimesh(v, f, process=False).volume == pytest.approx(6.0)


@pytest.mark.parametrize("name, code", [("soup.stl", "not_watertight"), ("not_convex.obj", "non_manifold_edge"),
                                        ("bunny.ply", "not_watertight"), ("teapot.stl", "not_watertight")])
def test_bad_meshes_refused(name: str, code: str) -> None:
    m = trimesh.load(f"{BAD}/{name}", process=False, force="mesh")
    with pytest.raises(GeometryError) as e:
        canonical_mesh(m.vertices, m.faces)
    assert e.value.code == code and len(e.value.location["edge"]) == 2


@pytest.mark.parametrize("name", sorted(p.name for p in Path(MESHES).iterdir()))
def test_every_data_mesh_gets_one_id_in_every_format(name: str) -> None:
    mesh = trimesh.load(f"{MESHES}/{name}")
    ids = set()
    for fmt in ("stl", "obj", "ply"):
        blob = mesh.export(file_type=fmt)
        blob = blob.encode() if isinstance(blob, str) else blob
        back = trimesh.load(io.BytesIO(blob), file_type=fmt, process=False, force="mesh")
        ids.add(canonical_mesh(back.vertices, back.faces).id)
    assert len(ids) == 1


@pytest.mark.parametrize("verts, code", [
    ([[0, 0], [1e308, 0], [1e308, 1e308], [0, 1e308]], "coordinate_out_of_range"),
    ([[-1.7976931348623157e308, 0], [1.7976931348623157e308, 0], [0, 1]], "coordinate_out_of_range"),
    ([[0, 0], [1e-200, 0], [0, 1e-200]], "object_too_small"),
])
def test_extreme_magnitudes_are_refused_with_a_code(verts: list, code: str) -> None:
    with pytest.raises(GeometryError) as e:
        canonical_polygon(verts)
    assert e.value.code == code


def test_large_and_small_but_sane_objects_are_fine() -> None:
    for k in (1e90, 1e-90):
        c = canonical_polygon((np.asarray(WAIST, float) * k).tolist())
        assert c.vertices.shape == (12, 2) and math.isfinite(c.quantum) and c.quantum > 0
