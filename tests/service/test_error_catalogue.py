"""One catalogue of error codes for the library, the CLI and the API (issue 16, items 9 and 10).

* Every code raised anywhere in ``solver/`` or ``service/`` is listed in
  :data:`solver.errors.CODES` (a scan of the source for error constructors
  and ``"code"`` literals).
* Every file in ``tests/data/bad`` gets one code from the library
  (``load_mesh``, with and without repair), the CLI (``cage3d`` and
  ``grasps3d`` ``--json``) and the API (the file uploaded, and its arrays
  sent inline), and so do hand-made bad meshes and polygons.
* Polygon and mesh vertex limits are separate: ``CAGING_MAX_VERTICES`` does
  not refuse meshes, ``CAGING_MAX_MESH_VERTICES`` does; ``bunny.ply`` gets
  its real defect under the default limits.
"""

from __future__ import annotations

import ast
import json
from pathlib import Path
from typing import AsyncIterator

import numpy as np
import pytest
import trimesh

from caging_cli.main import main
from solver.errors import CODES, CagingError
from solver.polygon import normalize_polygon
from solver.spatial.mesh import load_mesh

from .conftest import A, Api, open_api, settings_for
from .shapes import BAD

pytestmark = pytest.mark.anyio

ROOT = Path(__file__).resolve().parents[2]
_ERROR_CLASSES = {"CagingError", "GeometryError", "GraspError", "LimitError", "ServiceError", "NotFound", "Conflict",
                  "LimitExceeded", "ServiceUnavailable", "Unauthorized", "RateLimited"}


def _codes_in_source() -> dict[str, set[str]]:
    """Code literals: first argument of an error constructor or ``_check``, third of
    ``problem_response``/``_send_problem``, values of ``"code"`` keys and of status-to-code maps."""
    found: dict[str, set[str]] = {}
    for package in ("solver", "service"):
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                arg = None
                if isinstance(node, ast.Call):
                    f = node.func
                    name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
                    if name in _ERROR_CLASSES or name == "_check":
                        arg = node.args[0] if node.args else None
                    elif name in ("problem_response", "_send_problem") and len(node.args) >= 3:
                        arg = node.args[2]
                    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                        found.setdefault(arg.value, set()).add(path.name)
                elif isinstance(node, ast.Dict):
                    for k, v in zip(node.keys, node.values):
                        if (isinstance(k, ast.Constant) and k.value == "code" and isinstance(v, ast.Constant)
                                and isinstance(v.value, str)):
                            found.setdefault(v.value, set()).add(path.name)
    return found


def test_every_code_in_the_source_is_catalogued() -> None:
    found = _codes_in_source()
    assert len(found) > 40, "the scan must see the codes"
    missing = {code: sorted(files) for code, files in found.items() if code not in CODES}
    assert not missing, f"codes raised but not in solver.errors.CODES: {missing}"


def _library_mesh_code(source, **kw) -> str:
    with pytest.raises(CagingError) as info:
        load_mesh(source, **kw)
    return info.value.code


def _cli_code(capsys, *argv: str) -> str:
    assert main([*argv, "--json"]) == 2
    return json.loads(capsys.readouterr().out)["error"]["code"]


async def _api_code(api: Api, headers: dict | None = None, **kw) -> str:
    r = await api.client.post("/v1/objects", headers=headers or A, **kw)
    assert r.status_code == 422, r.text
    return r.json()["code"]


def _raw(path: Path) -> tuple[list, list]:
    m = trimesh.load(path, process=False, force="mesh")
    return np.asarray(m.vertices).tolist(), np.asarray(m.faces).tolist()


@pytest.mark.parametrize("name", sorted(p.name for p in Path(BAD).iterdir()))
async def test_every_bad_file_gets_one_code_everywhere(api: Api, capsys, name: str) -> None:
    path = Path(BAD) / name
    codes = {
        "library": _library_mesh_code(str(path)),
        "library, repair": _library_mesh_code(str(path), repair=True),
        "cli cage3d": _cli_code(capsys, "cage3d", str(path), "--grasp=0,0,0,1,1,1"),
        "cli grasps3d": _cli_code(capsys, "grasps3d", str(path)),
        "api upload": await _api_code(api, files={"file": (name, path.read_bytes())}),
    }
    vertices, faces = _raw(path)
    codes["api inline"] = await _api_code(api, json={"type": "mesh", "vertices": vertices, "faces": faces})
    assert len(set(codes.values())) == 1, codes
    assert codes["library"] in CODES and codes["library"] not in ("vertex_limit", "face_limit")


def _open_box() -> trimesh.Trimesh:
    box = trimesh.creation.box()
    return trimesh.Trimesh(box.vertices, box.faces[1:], process=False)


def _edge_sharing_boxes() -> trimesh.Trimesh:
    a = trimesh.creation.box()
    b = trimesh.creation.box()
    b.apply_translation((1, 1, 0))  # touches a along the edge x = y = 0.5
    return trimesh.util.concatenate([a, b])


def _box_with_cavity() -> trimesh.Trimesh:
    outer = trimesh.creation.box(extents=(4, 4, 4))
    inner = trimesh.creation.box(extents=(1, 1, 1))
    inner.invert()
    return trimesh.util.concatenate([outer, inner])


BAD_MESHES = {
    "open box": (_open_box, "not_watertight"),
    "two boxes sharing an edge": (_edge_sharing_boxes, "non_manifold_edge"),
    "box with a cavity": (_box_with_cavity, "cavity"),
}


@pytest.mark.parametrize("name", sorted(BAD_MESHES))
async def test_hand_made_bad_meshes_get_one_code_everywhere(api: Api, capsys, tmp_path: Path, name: str) -> None:
    make, expected = BAD_MESHES[name]
    mesh = make()
    path = tmp_path / "m.stl"
    mesh.export(path)
    codes = {
        "library": _library_mesh_code({"vertices": mesh.vertices, "faces": mesh.faces}),
        "library, repair": _library_mesh_code({"vertices": mesh.vertices, "faces": mesh.faces}, repair=True),
        "cli": _cli_code(capsys, "cage3d", str(path), "--grasp=0,0,0,1,1,1"),
        "api upload": await _api_code(api, files={"file": ("m.stl", path.read_bytes())}),
        "api inline": await _api_code(api, json={"type": "mesh", "vertices": mesh.vertices.tolist(),
                                                 "faces": mesh.faces.tolist()}),
    }
    assert set(codes.values()) == {expected}, codes


async def test_bad_mesh_arrays_get_one_code(api: Api) -> None:
    box = trimesh.creation.box()
    v, f = box.vertices.tolist(), box.faces.tolist()
    cases = {
        "bad_face_index": (v, f[:-1] + [[0, 1, 99]]),
        "non_finite_coordinate": (v[:-1] + [[0.5, float("nan"), 0.5]], f),
    }
    for expected, (vertices, faces) in cases.items():
        assert _library_mesh_code({"vertices": vertices, "faces": faces}) == expected
        body = json.dumps({"type": "mesh", "vertices": vertices, "faces": faces}).encode()
        got = await _api_code(api, content=body, headers=A | {"content-type": "application/json"})
        assert got == expected


BAD_POLYGONS = {
    "bowtie": ([[0, 0], [2, 2], [2, 0], [0, 2]], "self_intersection"),
    "two vertices": ([[0, 0], [1, 1]], "too_few_vertices"),
    "collinear": ([[0, 0], [1, 1], [2, 2], [3, 3]], "zero_area"),
    "nan": ([[0, 0], [1, 0], [float("nan"), 1]], "non_finite_coordinate"),
}


@pytest.mark.parametrize("name", sorted(BAD_POLYGONS))
async def test_bad_polygons_get_one_code_everywhere(api: Api, capsys, name: str) -> None:
    vertices, expected = BAD_POLYGONS[name]
    with pytest.raises(CagingError) as info:
        normalize_polygon(vertices)
    text = json.dumps(vertices)
    codes = {
        "library": info.value.code,
        "cli": _cli_code(capsys, "cage2d", text, "--s", "0,1"),
        "api": await _api_code(api, content=json.dumps({"type": "polygon", "vertices": vertices}).encode(),
                               headers=A | {"content-type": "application/json"}),
    }
    assert set(codes.values()) == {expected}, codes


@pytest.fixture(scope="module")
async def limited(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str) -> AsyncIterator[Api]:
    s = settings_for(tmp_path_factory.mktemp("limits"), max_vertices=50, max_mesh_vertices=200, max_faces=5000)
    async for a in open_api(s):
        yield a


async def test_polygon_and_mesh_vertex_limits_are_separate(limited: Api) -> None:
    sphere = trimesh.creation.icosphere(subdivisions=2)  # 162 vertices, 320 faces
    assert len(sphere.vertices) > 50
    body = {"type": "mesh", "vertices": sphere.vertices.tolist(), "faces": sphere.faces.tolist()}
    r = await limited.client.post("/v1/objects", json=body, headers=A)
    assert r.status_code == 201, r.text
    r = await limited.client.post("/v1/objects", files={"file": ("s.stl", sphere.export(file_type="stl"))}, headers=A)
    assert r.status_code in (200, 201), r.text
    finer = trimesh.creation.icosphere(subdivisions=3)  # 642 vertices, 1280 faces
    r = await limited.client.post("/v1/objects", json={"type": "mesh", "vertices": finer.vertices.tolist(),
                                                       "faces": finer.faces.tolist()}, headers=A)
    body = r.json()
    assert r.status_code == 422 and body["code"] == "vertex_limit"
    assert body["location"] == {"limit": "max_mesh_vertices", "max": 200, "got": 642}
    assert "CAGING_MAX_MESH_VERTICES" in body["detail"]
    ring = [[np.cos(t), np.sin(t)] for t in np.linspace(0, 2 * np.pi, 60, endpoint=False)]
    r = await limited.client.post("/v1/objects", json={"type": "polygon", "vertices": ring}, headers=A)
    assert r.status_code == 422 and r.json()["location"]["limit"] == "max_vertices"
