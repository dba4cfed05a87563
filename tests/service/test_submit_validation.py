"""What the object and the schema rule out is refused at submit (issue 16, items 5 and 6).

* cage2d and cage3d feature indices beyond the canonical object: 422
  ``bad_feature_index`` naming the field, before any job is stored (the last
  valid index of each kind is accepted).
* Contradictory finger fields (``t`` without ``edge``, ``barycentric``
  without ``face``) and out-of-range numbers (huge or non-finite points, snap
  tolerances, radii, node caps): 422 ``invalid_request``; the library refuses
  the same contradictions with ``bad_grasp``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from solver.errors import GraspError
from solver.spatial.api import solve

from .conftest import A, Api

pytestmark = pytest.mark.anyio

SQUARE_U = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]


async def _register(api: Api, body: dict) -> dict:
    r = await api.client.post("/v1/objects", json=body, headers=A)
    assert r.status_code in (200, 201), r.text
    return r.json()


async def _jobs_count(api: Api) -> int:
    r = await api.client.get("/v1/jobs?limit=100", headers=A)
    return len(r.json()["items"])


async def _post(api: Api, body: dict, raw: bool = False):
    if raw:
        return await api.client.post("/v1/jobs", content=json.dumps(body).encode(),
                                     headers=A | {"content-type": "application/json"})
    return await api.client.post("/v1/jobs", json=body, headers=A)


async def test_feature_indices_beyond_the_object_are_refused_at_submit(api: Api) -> None:
    box = trimesh.creation.box(extents=(1, 2, 3))
    mesh = await _register(api, {"type": "mesh", "vertices": box.vertices.tolist(), "faces": box.faces.tolist()})
    V, F = mesh["n_vertices"], mesh["n_faces"]
    E = 3 * F // 2
    poly = await _register(api, {"type": "polygon", "vertices": SQUARE_U})
    n = poly["n_vertices"]
    before = await _jobs_count(api)
    refused = [
        ("cage3d", mesh["id"], {"vertex": V}, {"face": 0}, "grasp.finger1.vertex"),
        ("cage3d", mesh["id"], {"face": 0}, {"edge": E}, "grasp.finger2.edge"),
        ("cage3d", mesh["id"], {"face": F}, {"vertex": 0}, "grasp.finger1.face"),
        ("cage2d", poly["id"], {"vertex": n}, {"edge": 0}, "grasp.finger1.vertex"),
        ("cage2d", poly["id"], {"vertex": 0}, {"edge": n + 3}, "grasp.finger2.edge"),
    ]
    for kind, oid, f1, f2, field in refused:
        r = await _post(api, {"kind": kind, "object_id": oid, "grasp": {"finger1": f1, "finger2": f2}})
        body = r.json()
        assert r.status_code == 422 and body["code"] == "bad_feature_index", (kind, f1, f2, body)
        assert body["location"]["field"] == field
    r = await api.client.post("/v1/cage2d", json={"object_id": poly["id"], "grasp": {"finger1": {"vertex": n},
                                                                                     "finger2": {"edge": 0}}},
                              headers=A)
    assert r.status_code == 422 and r.json()["code"] == "bad_feature_index"
    assert await _jobs_count(api) == before, "a refused request must not leave a job behind"
    for kind, oid, f1, f2 in [("cage3d", mesh["id"], {"vertex": V - 1}, {"edge": E - 1}),
                              ("cage3d", mesh["id"], {"face": F - 1}, {"vertex": 0}),
                              ("cage2d", poly["id"], {"vertex": n - 1}, {"edge": n - 1})]:
        r = await _post(api, {"kind": kind, "object_id": oid, "grasp": {"finger1": f1, "finger2": f2}})
        assert r.status_code in (200, 202), (kind, f1, f2, r.text)


BAD_FINGERS_3D = {
    "t with vertex": {"vertex": 0, "t": 0.5},
    "t with point": {"point": [0.5, 0, 0], "t": 0.5},
    "barycentric with point": {"point": [0.5, 0, 0], "barycentric": [0.2, 0.3, 0.5]},
    "barycentric with edge": {"edge": 0, "barycentric": [0.2, 0.3, 0.5]},
    "barycentric not summing to 1": {"face": 0, "barycentric": [0.5, 0.5, 0.5]},
    "huge point": {"point": [1e308, 0, 0]},
    "nan point": {"point": [float("nan"), 0, 0]},
    "index beyond any mesh": {"vertex": 10**12},
}


@pytest.mark.parametrize("name", sorted(BAD_FINGERS_3D))
async def test_contradictory_and_out_of_range_fingers_are_refused(api: Api, name: str) -> None:
    box = trimesh.creation.box()
    mesh = await _register(api, {"type": "mesh", "vertices": box.vertices.tolist(), "faces": box.faces.tolist()})
    body = {"kind": "cage3d", "object_id": mesh["id"],
            "grasp": {"finger1": BAD_FINGERS_3D[name], "finger2": {"face": 0}}}
    r = await _post(api, body, raw=True)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request", r.text
    assert r.json()["location"]["field"].startswith("body")


@pytest.mark.parametrize("body", [
    {"kind": "cage3d", "grasp": {"finger1": {"face": 0}, "finger2": {"face": 1}, "snap_tolerance": float("inf")}},
    {"kind": "cage3d", "grasp": {"finger1": {"face": 0}, "finger2": {"face": 1}, "snap_tolerance": -1}},
    {"kind": "cage3d", "grasp": {"finger1": {"face": 0}, "finger2": {"face": 1}}, "options": {"max_nodes": 0}},
    {"kind": "cage3d", "grasp": {"finger1": {"face": 0}, "finger2": {"face": 1}}, "options": {"max_nodes": 10**12}},
    {"kind": "grasps3d", "near": [0, 0, 0], "radius": -1},
    {"kind": "grasps3d", "near": [0, 0, 1e300], "radius": 1},
    {"kind": "grasps3d", "radius": 1},
    {"kind": "cage2d", "grasp": {"finger1": {"s": 1e308}, "finger2": {"vertex": 0}}},
    {"kind": "cage2d", "grasp": {"finger1": {"point": [float("inf"), 0]}, "finger2": {"vertex": 0}}},
    {"kind": "cage2d", "grasp": {"finger1": {"vertex": 0}, "finger2": {"vertex": 1}, "snap_tolerance": 1e308}},
], ids=lambda b: json.dumps(b)[:70])
async def test_numbers_out_of_range_are_refused(api: Api, body: dict) -> None:
    r = await _post(api, {**body, "object_id": "ob_0"}, raw=True)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request", r.text


def test_the_library_refuses_the_same_contradictions():
    box = trimesh.creation.box()
    mesh = {"vertices": box.vertices.tolist(), "faces": box.faces.tolist()}
    for spec in ({"vertex": 0, "t": 0.5}, {"point": box.vertices[0].tolist(), "barycentric": [0.2, 0.3, 0.5]},
                 {"face": 0, "s": 1.0}):
        with pytest.raises(GraspError) as info:
            solve({"mesh": mesh, "grasp": {"finger1": spec, "finger2": {"face": 1}}})
        assert info.value.code == "bad_grasp" and info.value.location["finger"] == 1
    res = solve({"mesh": mesh, "grasp": {"finger1": {"edge": 0, "t": 0.25}, "finger2": {"face": 1,
                                                                                       "barycentric": [0.2, 0.3, 0.5]}}})
    assert np.isfinite(res["start"]["opening"])
