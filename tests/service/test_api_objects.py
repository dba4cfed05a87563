"""POST/GET /v1/objects over the ASGI app: ids, reports, uploads, isolation, refusals."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
import trimesh

from solver.readers2d import from_file, read_rings

from .conftest import A, B, Api
from .shapes import BAD, MESHES, WAIST, WRENCH

pytestmark = pytest.mark.anyio


async def register(api: Api, body: dict, headers: dict = A) -> dict:
    r = await api.client.post("/v1/objects", json=body, headers=headers)
    assert r.status_code in (200, 201), r.text
    return r.json()


async def test_same_polygon_same_id_whatever_start_orientation_or_format(api: Api) -> None:
    base = await register(api, {"type": "polygon", "vertices": WAIST})
    rotated = await register(api, {"type": "polygon", "vertices": WAIST[5:] + WAIST[:5]})
    reversed_closed = await register(api, {"type": "polygon", "vertices": WAIST[::-1] + [WAIST[-1]]})
    ring = WAIST + [WAIST[0]]
    geojson = await register(api, {"type": "geojson", "geojson": {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]}}})
    assert base["id"] == rotated["id"] == reversed_closed["id"] == geojson["id"]
    kinds = [c["kind"] for c in reversed_closed["report"]["changes"]]
    assert "closing_vertex_removed" in kinds and "orientation_reversed" in kinds
    assert any(c["kind"] == "start_vertex_rotated" for c in rotated["report"]["changes"])
    # The index map sends each input vertex to the canonical vertex at the same place.
    canon = np.asarray(base["geometry"]["vertices"])
    for i, j in enumerate(rotated["report"]["index_map"]):
        assert np.allclose(canon[j], (WAIST[5:] + WAIST[:5])[i])


async def test_other_shapes_other_ids(api: Api) -> None:
    base = await register(api, {"type": "polygon", "vertices": WAIST})
    moved = await register(api, {"type": "polygon", "vertices": (np.asarray(WAIST) + [0.5, 0]).tolist()})
    mirrored = await register(api, {"type": "polygon", "vertices": (np.asarray(WAIST) * [1, -1] + [0, 3]).tolist()})
    assert len({base["id"], moved["id"]}) == 2
    # The I-beam is symmetric: its mirror image is the same point set, hence the same id.
    assert mirrored["id"] == base["id"]


async def test_201_then_200_and_get(api: Api) -> None:
    verts = (np.asarray(WAIST) * 1.25).tolist()
    r1 = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
    r2 = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
    assert (r1.status_code, r2.status_code) == (201, 200)
    assert r1.headers["location"] == f"/v1/objects/{r1.json()['id']}"
    got = await api.client.get(r1.headers["location"], headers=A)
    assert got.status_code == 200 and got.json()["n_vertices"] == 12


async def test_other_tenant_gets_404_until_it_registers(api: Api) -> None:
    obj = await register(api, {"type": "polygon", "vertices": (np.asarray(WAIST) * 3).tolist()})
    r = await api.client.get(f"/v1/objects/{obj['id']}", headers=B)
    assert r.status_code == 404 and r.json()["code"] == "not_found"
    assert r.headers["content-type"].startswith("application/problem+json")
    r = await api.client.get(f"/v1/objects/{obj['id']}/grasps", headers=B)
    assert r.status_code == 404
    mine = await register(api, {"type": "polygon", "vertices": (np.asarray(WAIST) * 3).tolist()}, headers=B)
    assert mine["id"] == obj["id"]


async def test_wrench_dxf_upload_matches_vertex_list(api: Api) -> None:
    data = Path(WRENCH).read_bytes()
    r = await api.client.post("/v1/objects", files={"file": ("wrench.dxf", data)}, headers=A)
    assert r.status_code in (200, 201), r.text
    up = r.json()
    # The slot is kept as a hole: the same shape sent as rings gets the same id, its outer ring alone another.
    assert up["kind"] == "polygon" and up["report"]["holes"] == 1 and up["report"]["holes_ignored"] == 0
    assert len(up["geometry"]["holes"]) == 1
    outer, holes = read_rings(WRENCH)
    rings = {"type": "polygon", "vertices": np.asarray(outer).tolist(), "holes": [np.asarray(h).tolist() for h in holes]}
    assert (await register(api, rings))["id"] == up["id"]
    poly, _ = from_file(WRENCH)
    outer_only = await register(api, {"type": "polygon", "vertices": poly.vertices.tolist()})
    assert outer_only["id"] != up["id"] and outer_only["report"]["holes"] == 0
    assert outer_only["geometry"]["vertices"] == up["geometry"]["vertices"]


@pytest.mark.parametrize("name", ["7_8ths_cube.stl", "angle_block.STL"])
async def test_mesh_same_id_across_formats_and_permutations(api: Api, name: str) -> None:
    mesh = trimesh.load(f"{MESHES}/{name}")
    ids = set()
    for fmt in ("stl", "obj", "ply"):
        blob = mesh.export(file_type=fmt)
        blob = blob.encode() if isinstance(blob, str) else blob
        r = await api.client.post("/v1/objects", files={"file": (f"part.{fmt}", blob)}, headers=A)
        assert r.status_code in (200, 201), r.text
        ids.add(r.json()["id"])
    rng = np.random.default_rng(3)
    perm = rng.permutation(len(mesh.vertices))
    inv = np.argsort(perm)
    faces = inv[mesh.faces][rng.permutation(len(mesh.faces))]
    faces = np.roll(faces, 1, axis=1)
    ids.add((await register(api, {"type": "mesh", "vertices": mesh.vertices[perm].tolist(), "faces": faces.tolist()}))["id"])
    # Inverted winding is fixed, not a new object.
    ids.add((await register(api, {"type": "mesh", "vertices": mesh.vertices.tolist(), "faces": mesh.faces[:, ::-1].tolist()}))["id"])
    assert len(ids) == 1, ids


@pytest.mark.parametrize("name, code", [("soup.stl", "not_watertight"), ("not_convex.obj", "non_manifold_edge"),
                                        ("teapot.stl", "not_watertight"), ("bunny.ply", "not_watertight")])
async def test_bad_meshes_refused_with_code(api: Api, name: str, code: str) -> None:
    data = Path(f"{BAD}/{name}").read_bytes()
    r = await api.client.post("/v1/objects", files={"file": (name, data)}, headers=A)
    assert r.status_code == 422, r.text
    body = r.json()
    assert body["code"] == code and len(body["location"]["edge"]) == 2


async def test_non_finite_and_invalid_polygons(api: Api) -> None:
    r = await api.client.post("/v1/objects", content=b'{"type": "polygon", "vertices": [[0,0],[1,0],[NaN,1]]}',
                              headers=A | {"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["code"] == "non_finite_coordinate" and r.json()["location"] == {"vertex": 2}
    bowtie = [[0, 0], [2, 2], [2, 0], [0, 2]]
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": bowtie}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "self_intersection" and "point" in r.json()["location"]
    r = await api.client.post("/v1/objects", json={"type": "circle", "r": 1}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request"
    r = await api.client.post("/v1/objects", content=b"{not json", headers=A | {"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["code"] == "invalid_request"
    r = await api.client.post("/v1/objects", files={"file": ("x.step", b"solid")}, headers=A)
    assert r.status_code == 415 and r.json()["code"] == "unsupported_format"
    r = await api.client.post("/v1/objects", files={"file": ("x.stl", b"garbage that is no stl")}, headers=A)
    assert r.status_code == 422 and r.json()["code"] in ("unreadable_file", "empty_mesh")
    r = await api.client.post("/v1/objects", content=b"x", headers=A | {"content-type": "text/plain"})
    assert r.status_code == 415 and r.json()["code"] == "unsupported_media_type"


async def test_overflowing_coordinates_are_a_problem_not_a_500(api: Api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": [[0, 0], [1e308, 0], [1e308, 1e308], [0, 1e308]]}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "coordinate_out_of_range" and r.json()["location"]["vertex"] == 1


async def test_mesh_inline_bad_faces(api: Api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                                     "faces": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 9]]}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "bad_face_index" and r.json()["location"] == {"face": 3}


async def test_stl_bytes_roundtrip_of_ascii_and_binary(api: Api) -> None:
    mesh = trimesh.creation.box(extents=(1, 2, 3))
    ids = set()
    for blob in (mesh.export(file_type="stl"), mesh.export(file_type="stl_ascii")):
        blob = blob.encode() if isinstance(blob, str) else blob
        r = await api.client.post("/v1/objects", files={"file": ("box.stl", io.BytesIO(blob).read())}, headers=A)
        assert r.status_code in (200, 201), r.text
        ids.add(r.json()["id"])
    assert len(ids) == 1
