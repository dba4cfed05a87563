"""Object-level authorization over every route: tenant B gets 404 for every id of tenant A.

The test walks every operation of the app's OpenAPI schema (the whole API surface, built
from the app's routes when the app starts): every route with an id in its path is called by B with each of
A's ids (objects of every kind, a finished job of every kind, the renders); every route with a
JSON body is called by B with a body naming A's object. The ids B uses are the ones it can
guess: object ids from the content hash of the geometry (computed here, as a client could) and
job ids from the published job-id rule with A's tenant name. A route this test does not know how
to call fails it, so a new route is covered (or explicitly classified) when it is added.
"""

from __future__ import annotations

import re
from typing import Any

import pytest

from service.hashing import canonical_mesh, canonical_polygon
from service.jobs import job_id_for
from service.kinds import kinds
from solver.spatial.synthetic import crater_bipyramid

from .conftest import A, Api, B
from .shapes import WAIST, WAIST_GRASP

pytestmark = pytest.mark.anyio

TRIANGLE = [[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]]
RING = ([[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]], [[[2.0, 2.0], [4.0, 2.0], [4.0, 4.0], [2.0, 4.0]]])
MESH = crater_bipyramid(7, 9, 1.0, 2.0, 1.0, 2.0, (0.0, 0.13, 0.37))
GRASP3D = {"finger1": {"point": [0.05, 0.02, 1.1]}, "finger2": {"point": [0.0, -0.03, -1.1]}, "snap_tolerance": 0.2}

# What A registers, and how B derives the same id from the geometry alone.
OBJECTS = {
    "waist": ({"type": "polygon", "vertices": WAIST}, lambda: canonical_polygon(WAIST).id),
    "triangle": ({"type": "polygon", "vertices": TRIANGLE}, lambda: canonical_polygon(TRIANGLE).id),
    "ring": ({"type": "polygon", "vertices": RING[0], "holes": RING[1]}, lambda: canonical_polygon(*RING).id),
    "mesh": ({"type": "mesh", "vertices": MESH.vertices.tolist(), "faces": MESH.faces.tolist()},
             lambda: canonical_mesh(MESH.vertices.tolist(), MESH.faces.tolist()).id),
}

# One request per job kind (a kind missing here fails the test: add it).
JOB_BODIES: dict[str, tuple[str, dict[str, Any]]] = {
    "cage2d": ("waist", {"grasp": WAIST_GRASP}),
    "grasps2d": ("waist", {}),
    "robust3": ("triangle", {"triads": [[0, 1, 2]], "shapes": [[2.5, 2.5, 2.5]], "grid": {"resolution": 8}}),
    "cage3d": ("mesh", {"grasp": GRASP3D, "options": {"trace": False}}),
    "grasps3d": ("mesh", {}),
    "placement2d": ("waist", {"fingers": {"finger1": [0.5, 1.5], "finger2": [3.5, 1.5]}}),
    "discs2d": ("waist", {"finger_radius": 0.1, "centres": {"finger1": [0.8, 1.5], "finger2": [3.2, 1.5]}}),
    "plan2d": ("waist", {"eps": 0.01, "top": 1}),
    "stretch2d": ("waist", {"grasp": WAIST_GRASP}),
    "stretchgrasps2d": ("waist", {}),
    "stretchplacement2d": ("waist", {"fingers": {"finger1": [0.5, 1.5], "finger2": [3.5, 1.5]}}),
    "ring2d": ("ring", {"hole": 0, "grasp": {"finger1": {"point": [2, 4]}, "finger2": {"point": [2, 6]}}}),
    "ringgrasps2d": ("ring", {"hole": 0}),
    "ringplacement2d": ("ring", {"hole": 0, "fingers": {"finger1": [3, 3.8], "finger2": [3, 6.3]}}),
}

# Routes with a JSON body that names an object, and the body B sends (object_id filled in).
BODY_ROUTES: dict[tuple[str, str], list[tuple[str, dict[str, Any]]]] = {
    ("POST", "/v1/jobs"): [(obj, {"kind": kind} | extra) for kind, (obj, extra) in JOB_BODIES.items()],
    ("POST", "/v1/cage2d"): [("waist", {"grasp": WAIST_GRASP})],
}

# Routes that take neither an id nor a body naming one: B calls them and must not see A's ids.
OPEN_ROUTES = {("GET", "/v1/jobs"), ("GET", "/healthz"), ("GET", "/readyz"), ("GET", "/metrics")}
# Registering is per tenant: B's registration of A's geometry is B's own (201, not "already known").
REGISTER = ("POST", "/v1/objects")
_METHODS = {"get", "post", "put", "patch", "delete"}


def _routes(api: Api) -> list[tuple[str, str, list[str]]]:
    out = []
    for path, item in api.app.openapi()["paths"].items():
        for method in sorted(m.upper() for m in item if m in _METHODS):
            out.append((method, path, re.findall(r"{(\w+)}", path)))
    assert len(out) >= 10
    return out


async def _finished(api: Api, location: str) -> dict[str, Any]:
    r = await api.client.get(f"{location}?wait=60", headers=A)
    job = r.json()
    assert job["status"] == "succeeded", job
    return job


async def test_tenant_b_gets_404_for_every_id_of_tenant_a(api: Api) -> None:
    c = api.client
    a_objects: dict[str, dict[str, Any]] = {}
    for name, (body, _) in OBJECTS.items():
        r = await c.post("/v1/objects", json=body, headers=A)
        assert r.status_code in (200, 201), r.text
        a_objects[name] = r.json()
    assert set(JOB_BODIES) == {k.name for k in kinds()}, "a job kind without a request in JOB_BODIES"
    a_jobs: dict[str, dict[str, Any]] = {}
    for kind, (obj, extra) in JOB_BODIES.items():
        r = await c.post("/v1/jobs", json={"kind": kind, "object_id": a_objects[obj]["id"]} | extra, headers=A)
        assert r.status_code in (200, 202), r.text
        a_jobs[kind] = await _finished(api, r.headers["location"])

    # What B can guess: object ids from the geometry, job ids from A's tenant name and the request.
    guessed_objects = {name: derive() for name, (_, derive) in OBJECTS.items()}
    assert guessed_objects == {name: o["id"] for name, o in a_objects.items()}
    guessed_jobs = {kind: job_id_for("alice", job["request"]) for kind, job in a_jobs.items()}
    assert guessed_jobs == {kind: job["id"] for kind, job in a_jobs.items()}
    ids = {"object_id": list(guessed_objects.values()), "job_id": list(guessed_jobs.values())}
    every_a_id = ids["object_id"] + ids["job_id"]

    covered: set[tuple[str, str]] = set()
    for method, path, params in _routes(api):
        key = (method, path)
        if params:
            assert len(params) == 1 and params[0] in ids, f"{method} {path}: unknown path parameter(s) {params}"
            for value in ids[params[0]]:
                r = await c.request(method, path.replace("{" + params[0] + "}", value), headers=B)
                assert r.status_code == 404, (method, path, value, r.status_code, r.text)
                assert r.json()["code"] == "not_found"
            covered.add(key)
        elif key in BODY_ROUTES:
            for obj, body in BODY_ROUTES[key]:
                r = await c.request(method, path, json={"object_id": guessed_objects[obj]} | body, headers=B)
                assert r.status_code == 404, (method, path, body, r.status_code, r.text)
                assert r.json()["code"] == "not_found"
            covered.add(key)
        elif key in OPEN_ROUTES:
            r = await c.request(method, path, headers=B)
            assert r.status_code == 200, (method, path, r.text)
            assert not any(i in r.text for i in every_a_id), (method, path)
            covered.add(key)
        elif key == REGISTER:
            covered.add(key)
        else:
            pytest.fail(f"{method} {path}: not classified in this test")
    assert REGISTER in covered and ("GET", "/v1/objects/{object_id}") in covered

    # A's records survived B's attempts (DELETE included), and B registering the same geometry
    # creates B's own record: 201, never "200 already registered", so existence does not leak.
    for name, obj in a_objects.items():
        assert (await c.get(f"/v1/objects/{obj['id']}", headers=A)).status_code == 200
    for job in a_jobs.values():
        r = await c.get(f"/v1/jobs/{job['id']}", headers=A)
        assert r.status_code == 200 and r.json()["status"] == "succeeded"
    r = await c.post("/v1/objects", json=OBJECTS["waist"][0], headers=B)
    assert r.status_code == 201 and r.json()["id"] == guessed_objects["waist"]
    r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": guessed_objects["waist"]}, headers=B)
    assert r.status_code == 202 and r.json()["id"] != a_jobs["grasps2d"]["id"]
    r = await c.get("/v1/jobs?limit=100", headers=B)
    assert not any(i in r.text for i in ids["job_id"])
