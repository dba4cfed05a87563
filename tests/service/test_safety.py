"""Authentication, tenant scoping, limits (413, 422, 429), CORS, problem bodies, operation ids."""

from __future__ import annotations

import re
from typing import AsyncIterator

import httpx
import pytest

from service.auth import check_bind, is_loopback
from service.settings import Settings

from .conftest import A, Api, open_api, settings_for
from .shapes import WAIST, wavy

pytestmark = pytest.mark.anyio


@pytest.fixture(scope="module")
async def strict(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str) -> AsyncIterator[Api]:
    s = settings_for(tmp_path_factory.mktemp("strict"), max_body_bytes=20_000, max_vertices=50, max_faces=20,
                     rate_limit_per_s=2.0, rate_burst=5, cors_origins="https://ui.example")
    async for a in open_api(s):
        yield a


async def test_missing_and_unknown_keys_are_401(strict: Api) -> None:
    r = await strict.client.get("/v1/jobs")
    assert r.status_code == 401 and r.json()["code"] == "unauthorized" and r.headers["www-authenticate"] == "Bearer"
    r = await strict.client.get("/v1/jobs", headers={"X-API-Key": "nope"})
    assert r.status_code == 401
    r = await strict.client.get("/v1/jobs", headers={"Authorization": "Bearer key-b"})
    assert r.status_code == 200
    assert (await strict.client.get("/healthz")).status_code == 200


async def test_body_limit_413_declared_and_streamed(strict: Api) -> None:
    big = {"type": "polygon", "vertices": wavy(3000)}
    r = await strict.client.post("/v1/objects", json=big, headers={"X-API-Key": "key-a"})
    assert r.status_code == 413 and r.json()["code"] == "body_too_large"
    assert r.headers["content-type"].startswith("application/problem+json")

    async def chunks() -> AsyncIterator[bytes]:
        for _ in range(50):
            yield b" " * 1000

    r = await strict.client.post("/v1/objects", content=chunks(), headers={"X-API-Key": "key-b", "content-type": "application/json"})
    assert r.status_code == 413 and r.json()["code"] == "body_too_large"


async def test_vertex_and_face_limits_name_the_limit(strict: Api) -> None:
    r = await strict.client.post("/v1/objects", json={"type": "polygon", "vertices": wavy(60)}, headers={"X-API-Key": "key-b"})
    body = r.json()
    assert r.status_code == 422 and body["code"] == "vertex_limit"
    assert body["location"] == {"limit": "max_vertices", "max": 50, "got": 60} and "CAGING_MAX_VERTICES" in body["detail"]
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=1)
    r = await strict.client.post("/v1/objects", json={"type": "mesh", "vertices": s.vertices.tolist(), "faces": s.faces.tolist()},
                                 headers={"X-API-Key": "key-b"})
    assert r.status_code == 422 and r.json()["code"] == "face_limit" and r.json()["location"]["max"] == 20
    r = await strict.client.post("/v1/objects", files={"file": ("s.stl", s.export(file_type="stl"))}, headers={"X-API-Key": "key-b"})
    assert r.status_code == 422 and r.json()["code"] == "face_limit"


async def test_rate_limit_429_with_retry_after_per_tenant(strict: Api) -> None:
    key = {"X-API-Key": "key-a"}
    codes = [(await strict.client.get("/v1/jobs", headers=key)).status_code for _ in range(12)]
    assert 429 in codes and codes[0] == 200
    r = await strict.client.get("/v1/jobs", headers=key)
    assert r.status_code == 429 and r.json()["code"] == "rate_limited" and int(r.headers["retry-after"]) >= 1
    # Another tenant still has its own bucket.
    limiter = strict.services.limiter
    limiter._buckets.pop("bob", None)
    assert (await strict.client.get("/v1/jobs", headers={"X-API-Key": "key-b"})).status_code == 200


async def test_cors_only_when_configured(strict: Api, api: Api) -> None:
    pre = {"Origin": "https://ui.example", "Access-Control-Request-Method": "POST"}
    r = await strict.client.options("/v1/jobs", headers=pre)
    assert r.headers.get("access-control-allow-origin") == "https://ui.example"
    r = await strict.client.options("/v1/jobs", headers={**pre, "Origin": "https://evil.example"})
    assert r.headers.get("access-control-allow-origin") is None
    r = await api.client.get("/healthz", headers={"Origin": "https://ui.example"})
    assert "access-control-allow-origin" not in r.headers


async def test_anonymous_only_on_loopback(tmp_path_factory: pytest.TempPathFactory) -> None:
    s = settings_for(tmp_path_factory.mktemp("anon"), api_keys="")
    async for a in open_api(s):
        r = await a.client.post("/v1/objects", json={"type": "polygon", "vertices": WAIST})
        assert r.status_code == 201
        remote = httpx.AsyncClient(transport=httpx.ASGITransport(app=a.app, client=("203.0.113.7", 5000)), base_url="http://x")
        async with remote:
            r = await remote.get("/v1/jobs")
        assert r.status_code == 401 and "loopback" in r.json()["detail"]
    with pytest.raises(SystemExit, match="refusing to serve without API keys"):
        check_bind(Settings(host="0.0.0.0", api_keys=""))
    check_bind(Settings(host="0.0.0.0", api_keys="k:t"))
    assert is_loopback("127.0.0.1") and is_loopback("::1") and not is_loopback("10.0.0.1") and not is_loopback(None)


async def test_unknown_routes_and_methods_are_problems(api: Api) -> None:
    r = await api.client.get("/v1/nothing", headers=A)
    assert r.status_code == 404 and r.json()["code"] == "not_found"
    r = await api.client.put("/v1/jobs", headers=A)
    assert r.status_code == 405 and r.json()["code"] == "method_not_allowed"
    r = await api.client.get("/v1/jobs/jb_x?wait=-1", headers=A)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request" and r.json()["location"]["field"] == "query.wait"


async def test_allow_header_lists_every_method_of_the_path(api: Api) -> None:
    r = await api.client.request("PATCH", "/v1/jobs/jb_0", headers=A)
    assert r.status_code == 405 and {"GET", "DELETE"} <= set(r.headers["allow"].split(", "))
    r = await api.client.put("/v1/objects", headers=A)
    assert r.status_code == 405 and "POST" in r.headers["allow"]


@pytest.mark.parametrize("body", [
    {"kind": "cage2d", "object_id": "ob_x", "grasp": {"finger1": {"vertex": "3"}, "finger2": {"vertex": 1}}},
    {"kind": "cage2d", "object_id": "ob_x", "grasp": {"finger1": {"vertex": 3}, "finger2": {"vertex": 1}}, "options": {"tunnels": 0}},
    {"kind": "grasps2d", "object": {"type": "polygon", "vertices": [["0", "0"], [1, 0], [0, 1]]}},
])
async def test_lax_coercions_are_refused(api: Api, body: dict) -> None:
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request"
    if body["kind"] == "cage2d":
        r = await api.client.post("/v1/cage2d", json=body, headers=A)
        assert r.status_code == 422 and r.json()["code"] == "invalid_request"


async def test_request_metrics_are_labelled_by_route(api: Api) -> None:
    await api.client.get("/v1/objects/ob_none", headers=A)
    text = (await api.client.get("/metrics")).text
    assert 'route="/v1/objects/{object_id}"' in text


async def test_request_id_echoed(api: Api) -> None:
    r = await api.client.get("/healthz", headers={"X-Request-ID": "abc-123"})
    assert r.headers["x-request-id"] == "abc-123"
    r = await api.client.get("/v1/objects/ob_missing", headers=A)
    assert r.json()["request_id"] == r.headers["x-request-id"]


async def test_operation_ids_stable_and_documented(api: Api) -> None:
    spec = (await api.client.get("/openapi.json")).json()
    ops = {(path, m): op for path, item in spec["paths"].items() for m, op in item.items()}
    ids = [op["operationId"] for op in ops.values()]
    assert len(ids) == len(set(ids))
    assert all(re.fullmatch(r"(objects|jobs|cage2d|ops)-[a-z0-9_]+", i) for i in ids), ids
    assert {"objects-create", "objects-get", "objects-delete", "objects-grasps", "jobs-create", "jobs-get", "jobs-list",
            "jobs-cancel", "jobs-render", "jobs-render_glb", "cage2d-solve", "ops-healthz", "ops-readyz",
            "ops-metrics"} == set(ids)
    assert all(op.get("summary") for op in ops.values())
    assert "ObjectCreate" in spec["components"]["schemas"] and "Problem" in spec["components"]["schemas"]
    body = ops[("/v1/jobs", "post")]["requestBody"]["content"]["application/json"]["schema"]
    assert body.get("discriminator", {}).get("propertyName") == "kind"
    assert "examples" in spec["components"]["schemas"]["Cage2DJobRequest"]
