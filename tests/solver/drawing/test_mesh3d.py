"""The 3D drawings: the glTF scene holds the mesh and every marker where the answer puts it."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

from solver.drawing.mesh3d import cage3d_glb, cage3d_svg, markers
from solver.spatial.api import solve
from solver.spatial.mesh import load_mesh
from tests.datafiles import DATA_3D

NS = "{http://www.w3.org/2000/svg}"
ANGLE_BLOCK = DATA_3D / "angle_block.STL"
GRASP = {"finger1": {"point": (-0.3345, 0.079, -1.03073)}, "finger2": {"point": (-0.0769381, 0.206178, -1.03073)}}


@pytest.fixture(scope="module")
def answer():
    mesh, _ = load_mesh(str(ANGLE_BLOCK))
    return mesh, solve({"mesh": str(ANGLE_BLOCK), "grasp": GRASP})


def test_glb_scene_has_the_mesh_and_markers_at_the_answer_points(answer) -> None:
    mesh, res = answer
    scene = trimesh.load(io.BytesIO(cage3d_glb(mesh, res)), file_type="glb")
    geoms = scene.geometry
    obj = geoms["object"]
    assert len(obj.faces) == len(mesh.faces) and np.allclose(obj.bounds, mesh.bounds)
    expected = {"object"}
    for name, _, p1, p2, _ in markers(res):
        expected.add(f"{name}_finger1")
        if p2 is not None:
            expected |= {f"{name}_finger2", f"{name}_bar"}
    assert expected <= set(geoms), set(geoms) ^ expected
    dumped = {g.metadata.get("name"): g for g in scene.dump(concatenate=False)}
    g = res["immobilizing_grasp"]
    # An icosphere's vertices are symmetric about its centre: their mean is the finger point.
    for finger in ("finger1", "finger2"):
        ball = dumped[f"grasp_{finger}"]
        assert np.allclose(ball.vertices.mean(axis=0), g[finger]["point"], atol=1e-9 * np.linalg.norm(mesh.extents))
    assert "escape_finger1" in geoms and np.allclose(dumped["escape_finger1"].vertices.mean(axis=0), res["escape_point"]["finger1"]["point"])
    assert sum(n.startswith("puncture_") and n.endswith("_finger1") for n in geoms) == len(res["caging_sets"])


def test_svg_projection_draws_the_front_faces_and_names_each_marker(answer) -> None:
    mesh, res = answer
    root = ET.fromstring(cage3d_svg(mesh, res))
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert titles.count("grasp") == 2 and titles.count("escape") == 2  # one per view
    faces = [p for p in root.iter(f"{NS}path") if p.get("d", "").count("L") == 2]
    # Two views from opposite sides of a closed surface: together they show every face with a
    # non-zero area once (the faces seen edge-on in both are dropped).
    area = mesh.area_faces > 1e-12 * mesh.area
    assert len(faces) <= len(mesh.faces) and len(faces) >= 0.9 * area.sum()
