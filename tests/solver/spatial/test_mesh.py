"""Mesh input: real defective files are refused with located messages; repair reports changes."""

import glob
import os

import numpy as np
import pytest
import trimesh

from solver.errors import GeometryError
from solver.spatial.features import Features
from solver.spatial.mesh import load_mesh

from .conftest import DATA

BAD = {
    "soup.stl": "not_watertight",
    "not_convex.obj": "non_manifold_edge",
    "bunny.ply": "not_watertight",
    "teapot.stl": "not_watertight",
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_files_are_refused_with_located_message(name):
    with pytest.raises(GeometryError) as info:
        load_mesh(f"{DATA}/bad/{name}")
    err = info.value
    assert err.code == BAD[name]
    assert name in err.message
    assert "edge" in err.location and "point" in err.location
    a, b = err.location["edge"]
    assert str(a) in err.message and str(b) in err.message


@pytest.mark.parametrize("name", sorted(BAD))
def test_repair_does_not_invent_geometry(name):
    with pytest.raises(GeometryError) as info:
        load_mesh(f"{DATA}/bad/{name}", repair=True)
    assert info.value.code in ("not_watertight", "non_manifold_edge")


@pytest.mark.parametrize("path", sorted(glob.glob(f"{DATA}/3d/*")))
def test_data_meshes_load(path):
    mesh, report = load_mesh(path)
    assert mesh.is_watertight and mesh.volume > 0
    assert report.bodies == 1
    feat = Features.from_mesh(mesh)
    assert 2 * feat.n_edges == 3 * feat.n_faces
    euler = feat.n_vertices - feat.n_edges + feat.n_faces
    assert euler <= 2 and euler % 2 == 0  # a closed orientable surface of genus (2 - euler) / 2


def test_open_box_names_the_hole():
    box = trimesh.creation.box()
    with pytest.raises(GeometryError) as info:
        load_mesh({"vertices": box.vertices, "faces": box.faces[1:]})
    assert info.value.code == "not_watertight"
    assert info.value.location["open_edges"] == 3


def test_flipped_face_is_refused_then_repaired():
    box = trimesh.creation.box()
    faces = box.faces.copy()
    faces[4] = faces[4][::-1]
    with pytest.raises(GeometryError) as info:
        load_mesh({"vertices": box.vertices, "faces": faces})
    assert info.value.code == "inconsistent_winding"
    mesh, report = load_mesh({"vertices": box.vertices, "faces": faces}, repair=True)
    assert [c["kind"] for c in report.changes] == ["fixed_winding"]
    assert mesh.volume == pytest.approx(1.0)


def test_inverted_mesh_is_refused_then_repaired():
    box = trimesh.creation.box()
    with pytest.raises(GeometryError) as info:
        load_mesh({"vertices": box.vertices, "faces": box.faces[:, ::-1]})
    assert info.value.code == "non_positive_volume"
    mesh, report = load_mesh({"vertices": box.vertices, "faces": box.faces[:, ::-1]}, repair=True)
    assert report.changes[-1]["kind"] == "inverted"
    assert mesh.volume == pytest.approx(1.0)


def test_degenerate_face_is_located_and_removed_by_repair():
    box = trimesh.creation.box()
    v = np.vstack([box.vertices, box.vertices[:1]])
    f = np.vstack([box.faces, [[0, 8, 0]]])
    with pytest.raises(GeometryError) as info:
        load_mesh({"vertices": v, "faces": f})
    assert info.value.code == "degenerate_face" and info.value.location["face"] == 12
    mesh, report = load_mesh({"vertices": v, "faces": f}, repair=True)
    assert len(mesh.faces) == 12
    assert {c["kind"] for c in report.changes} >= {"merged_vertices", "removed_degenerate_faces"}


def test_cavity_is_refused():
    outer = trimesh.creation.box((3, 3, 3))
    inner = trimesh.creation.box((1, 1, 1))
    inner.invert()
    both = trimesh.util.concatenate([outer, inner])
    with pytest.raises(GeometryError) as info:
        load_mesh(both)
    assert info.value.code == "cavity"


@pytest.mark.parametrize(
    "vertices, faces, code",
    [
        ([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], [[0, 1, 2]], "non_finite_coordinate"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]], "bad_face_index"),
        ([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], "bad_coordinates"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1.5, 2]], "bad_faces"),
    ],
)
def test_bad_arrays(vertices, faces, code):
    with pytest.raises(GeometryError) as info:
        load_mesh({"vertices": vertices, "faces": faces})
    assert info.value.code == code


def test_unreadable_and_unsupported(tmp_path):
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"this is not an stl")
    with pytest.raises(GeometryError) as info:
        load_mesh(junk)
    assert info.value.code in ("unreadable_file", "empty_mesh")
    with pytest.raises(GeometryError) as info:
        load_mesh(os.fspath(tmp_path / "x.step"))
    assert info.value.code == "unsupported_format"
    with pytest.raises(GeometryError) as info:
        load_mesh(os.fspath(tmp_path / "missing.stl"))
    assert info.value.code == "file_not_found"


def test_bytes_round_trip():
    box = trimesh.creation.box()
    data = box.export(file_type="stl")
    mesh, report = load_mesh(data, file_type="stl")
    assert len(mesh.faces) == 12 and report.changes[0]["kind"] == "merged_vertices"
