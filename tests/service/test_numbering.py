"""``numbering: input``: a request in the caller's own vertex order asks the canonical question (issue 16, item 8).

The canonical reference each input reference must become is found independently of
``solver.numbering``: by the coordinates of the vertex or edge in the object's
canonical geometry (``GET /v1/objects/{id}``). Asking in both numberings must give
one job with one answer; the job's request shows the canonical references.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from .conftest import A, Api

pytestmark = pytest.mark.anyio

# The U-shaped part, written clockwise from another start vertex, with a collinear
# vertex in the middle of its bottom edge and a repeated vertex.
U_CCW = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
U_INPUT = [
    [2, 1],
    [2, 3],
    [3, 3],
    [3, 0],
    [1.5, 0],
    [0, 0],
    [0, 3],
    [0, 3],
    [1, 3],
    [1, 1],
]


async def _post(api: Api, body: dict):
    return await api.client.post("/v1/jobs", json=body, headers=A)


async def _finished(api: Api, r) -> dict:
    assert r.status_code in (200, 201, 202), r.text
    r = await api.client.get(f"{r.headers['location']}?wait=60", headers=A)
    job = r.json()
    assert job["status"] == "succeeded", job
    return job


def _vertex_index(vertices: list, point: list) -> int:
    return int(np.argmin(np.hypot(*(np.asarray(vertices, float) - point).T)))


def _edge_index(vertices: list, a: list, b: list) -> int:
    """The canonical edge holding the segment a-b (both ends on it)."""
    v = np.asarray(vertices, float)
    for i in range(len(v)):
        p, q = v[i], v[(i + 1) % len(v)]
        d = q - p
        rel = [np.asarray(x, float) - p for x in (a, b)]
        # On the edge's line (zero 2D cross product) and between its ends.
        on = [abs(d[0] * r[1] - d[1] * r[0]) < 1e-9 and -1e-9 <= r @ d <= d @ d + 1e-9 for r in rel]
        if all(on):
            return i
    raise AssertionError("no canonical edge holds the segment")


async def test_cage2d_in_input_numbering_is_the_canonical_job(api: Api) -> None:
    obj = {"type": "polygon", "vertices": U_INPUT}
    # Input vertex 4 (1.5, 0) was dropped as collinear; input edge 0 runs (2,1)-(2,3).
    r = await _post(
        api,
        {
            "kind": "cage2d",
            "object": obj,
            "numbering": "input",
            "grasp": {"finger1": {"edge": 0}, "finger2": {"vertex": 8}},
        },
    )
    job_input = await _finished(api, r)
    geometry = (
        await api.client.get(f"/v1/objects/{job_input['object_id']}", headers=A)
    ).json()["geometry"]["vertices"]
    canonical = {
        "edge": _edge_index(geometry, U_INPUT[0], U_INPUT[1]),
        "vertex": _vertex_index(geometry, U_INPUT[8]),
    }
    assert "numbering" not in job_input["request"]  # stored requests are canonical
    assert job_input["request"]["grasp"]["finger1"]["edge"] == canonical["edge"]
    assert job_input["request"]["grasp"]["finger2"]["vertex"] == canonical["vertex"]
    r = await _post(
        api,
        {
            "kind": "cage2d",
            "object_id": job_input["object_id"],
            "grasp": {
                "finger1": {"edge": canonical["edge"]},
                "finger2": {"vertex": canonical["vertex"]},
            },
        },
    )
    job_canonical = await _finished(api, r)
    assert job_canonical["id"] == job_input["id"]
    # A dropped vertex becomes its point, and an arc length runs along the input ring.
    r = await _post(
        api,
        {
            "kind": "cage2d",
            "object": obj,
            "numbering": "input",
            "grasp": {
                "finger1": {"vertex": 4},
                "finger2": {"s": 2.0 + 1.0 + 3.0 + 0.5},
            },
        },
    )
    job = await _finished(api, r)
    f1, f2 = job["request"]["grasp"]["finger1"], job["request"]["grasp"]["finger2"]
    assert f1["point"] == [1.5, 0.0] and f1["vertex"] is None
    assert np.allclose(f2["point"], [2.5, 0.0])
    by_point = await _finished(
        api,
        await _post(
            api,
            {
                "kind": "cage2d",
                "object_id": job["object_id"],
                "grasp": {
                    "finger1": {"point": [1.5, 0]},
                    "finger2": {"point": [2.5, 0]},
                },
            },
        ),
    )
    assert by_point["result"]["escape_opening"] == job["result"]["escape_opening"]


async def test_sync_cage2d_accepts_input_numbering(api: Api) -> None:
    body = {
        "object": {"type": "polygon", "vertices": U_INPUT},
        "numbering": "input",
        "grasp": {"finger1": {"edge": 0}, "finger2": {"vertex": 8}},
    }
    r = await api.client.post("/v1/cage2d", json=body, headers=A)
    assert r.status_code in (200, 202), r.text


async def test_input_numbering_needs_inline_geometry_and_valid_indices(
    api: Api,
) -> None:
    r = await api.client.post(
        "/v1/objects", json={"type": "polygon", "vertices": U_CCW}, headers=A
    )
    oid = r.json()["id"]
    r = await _post(
        api,
        {
            "kind": "cage2d",
            "object_id": oid,
            "numbering": "input",
            "grasp": {"finger1": {"vertex": 0}, "finger2": {"vertex": 3}},
        },
    )
    body = r.json()
    assert r.status_code == 422 and body["code"] == "invalid_request"
    assert body["errors"][0]["type"] == "numbering_needs_object"
    obj = {"type": "polygon", "vertices": U_INPUT}
    r = await _post(
        api,
        {
            "kind": "cage2d",
            "object": obj,
            "numbering": "input",
            "grasp": {"finger1": {"vertex": len(U_INPUT)}, "finger2": {"vertex": 0}},
        },
    )
    assert r.status_code == 422 and r.json()["code"] == "bad_feature_index"
    assert r.json()["location"]["field"] == "grasp.finger1.vertex"
    r = await _post(
        api,
        {
            "kind": "cage2d",
            "object": obj,
            "numbering": "input",
            "grasp": {"finger1": {"edge": 6}, "finger2": {"vertex": 0}},
        },
    )
    assert r.status_code == 422 and r.json()["code"] == "feature_removed", r.json()


async def test_robust3_triads_in_input_numbering(api: Api) -> None:
    angles = -np.arange(6) * np.pi / 3 + 0.3  # clockwise
    hexagon = np.c_[np.cos(angles), np.sin(angles)].tolist()
    obj = {"type": "polygon", "vertices": hexagon}
    body = {
        "kind": "robust3",
        "object": obj,
        "numbering": "input",
        "triads": [[0, 2, 4]],
        "grid": None,
        "shapes": [[1.2, 1.2, 1.2]],
    }
    job = await _finished(api, await _post(api, body))
    geometry = (
        await api.client.get(f"/v1/objects/{job['object_id']}", headers=A)
    ).json()["geometry"]["vertices"]
    expected = [
        _edge_index(geometry, hexagon[i], hexagon[(i + 1) % 6]) for i in (0, 2, 4)
    ]
    assert job["request"]["triads"] == [expected]
    same = await _finished(
        api,
        await _post(
            api,
            {
                "kind": "robust3",
                "object_id": job["object_id"],
                "triads": [expected],
                "grid": None,
                "shapes": [[1.2, 1.2, 1.2]],
            },
        ),
    )
    assert same["id"] == job["id"]
    r = await _post(api, {**body, "triads": [[0, 2, 6]]})
    assert r.status_code == 422 and r.json()["code"] == "bad_triad"


async def test_cage3d_in_input_numbering_is_the_canonical_job(api: Api) -> None:
    rng = np.random.default_rng(5)
    box = trimesh.creation.box(extents=(1, 2, 3))
    perm = rng.permutation(len(box.vertices))
    vertices = box.vertices[perm]
    faces = np.argsort(perm)[box.faces][rng.permutation(len(box.faces))][
        :, ::-1
    ]  # inward winding
    obj = {"type": "mesh", "vertices": vertices.tolist(), "faces": faces.tolist()}
    grasp = {
        "finger1": {"face": 3, "barycentric": [0.2, 0.3, 0.5]},
        "finger2": {"vertex": 5},
    }
    job = await _finished(
        api,
        await _post(
            api, {"kind": "cage3d", "object": obj, "numbering": "input", "grasp": grasp}
        ),
    )
    registered = (
        await api.client.get(f"/v1/objects/{job['object_id']}", headers=A)
    ).json()
    cv = np.asarray(registered["geometry"]["vertices"])
    cf = np.asarray(registered["geometry"]["faces"])
    f1, f2 = job["request"]["grasp"]["finger1"], job["request"]["grasp"]["finger2"]
    assert np.allclose(cv[f2["vertex"]], vertices[5])
    assert np.allclose(
        np.asarray(f1["barycentric"]) @ cv[cf[f1["face"]]],
        np.array([0.2, 0.3, 0.5]) @ vertices[faces[3]],
    )
    same = await _finished(
        api,
        await _post(
            api,
            {
                "kind": "cage3d",
                "object_id": job["object_id"],
                "grasp": {
                    "finger1": {"face": f1["face"], "barycentric": f1["barycentric"]},
                    "finger2": {"vertex": f2["vertex"]},
                },
            },
        ),
    )
    assert same["id"] == job["id"]


async def test_mesh_registration_reports_vertex_and_face_maps(api: Api) -> None:
    box = trimesh.creation.box(extents=(1, 2, 3))
    doubled = np.vstack(
        [box.vertices, box.vertices]
    )  # every vertex twice: faces use both copies
    faces = box.faces.copy()
    faces[::2] += len(box.vertices)
    r = await api.client.post(
        "/v1/objects",
        json={"type": "mesh", "vertices": doubled.tolist(), "faces": faces.tolist()},
        headers=A,
    )
    out = r.json()
    cv = np.asarray(out["geometry"]["vertices"])
    cf = np.asarray(out["geometry"]["faces"])
    imap, fmap = out["report"]["index_map"], out["report"]["face_map"]
    assert len(imap) == len(doubled) and len(fmap) == len(faces)
    assert all(np.allclose(cv[j], doubled[i]) for i, j in enumerate(imap))
    assert all(
        sorted(cf[k].tolist()) == sorted(imap[i] for i in faces[j])
        for j, k in enumerate(fmap)
    )
