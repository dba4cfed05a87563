"""Lifecycle and quotas: deleting objects and finished jobs, the retention sweep, per-tenant quotas."""

from __future__ import annotations

import asyncio
import os
import time
import uuid
from pathlib import Path
from typing import Any, AsyncIterator, Iterator

import pytest

from service.answers import TreeAnswers
from service.cache import LocalCache, RedisCache, key
from service.kinds_planar import merge_tree_key
from service.lifecycle import Lifecycle
from service.metrics import Metrics
from service.objects import MEMORY_TTL_S, ObjectService
from service.settings import Settings
from service.store import Store
from solver import SOLVER_VERSION

from .conftest import A, Api, B, open_api, settings_for
from .shapes import unique_waist, wavy

REDIS_URL = os.environ.get("CAGING_TEST_REDIS_LIFECYCLE_URL", "redis://127.0.0.1:6379/13")


async def _register(api: Api, verts: list, headers: dict[str, str]) -> str:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=headers)
    assert r.status_code in (200, 201), r.text
    return r.json()["id"]


async def _finished(api: Api, location: str, headers: dict[str, str]) -> dict[str, Any]:
    r = await api.client.get(f"{location}?wait=60", headers=headers)
    assert r.json()["status"] in ("succeeded", "failed", "cancelled"), r.json()
    return r.json()


async def _wait_running(api: Api, location: str, headers: dict[str, str]) -> None:
    for _ in range(200):
        if (await api.client.get(location, headers=headers)).json()["status"] == "running":
            return
        await asyncio.sleep(0.05)


@pytest.mark.anyio
async def test_delete_object_is_404_for_that_tenant_everywhere_and_never_for_another(api: Api) -> None:
    c, cache = api.client, api.services.cache
    k = 3.25
    verts = unique_waist(k)
    grasp = {"finger1": {"point": [k, 1.5 * k]}, "finger2": {"point": [3 * k, 1.5 * k]}}
    oid = await _register(api, verts, A)
    assert await _register(api, verts, B) == oid
    r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    assert (await _finished(api, r.headers["location"], A))["status"] == "succeeded"
    r = await c.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": grasp}, headers=A)
    job_a = await _finished(api, r.headers["location"], A)
    assert cache.get(merge_tree_key(oid)) is not None

    r = await c.delete(f"/v1/objects/{oid}", headers=A)
    assert r.status_code == 204 and r.content == b""
    body = {"kind": "cage2d", "object_id": oid, "grasp": grasp}
    for method, url, kw in (("GET", f"/v1/objects/{oid}", {}), ("GET", f"/v1/objects/{oid}/grasps", {}),
                            ("DELETE", f"/v1/objects/{oid}", {}), ("POST", "/v1/jobs", {"json": body}),
                            ("POST", "/v1/cage2d", {"json": body}), ("GET", f"/v1/jobs/{job_a['id']}", {}),
                            ("GET", f"/v1/jobs/{job_a['id']}/render.svg", {}), ("DELETE", f"/v1/jobs/{job_a['id']}", {})):
        r = await c.request(method, url, headers=A, **kw)  # type: ignore[arg-type]
        assert r.status_code == 404 and r.json()["code"] == "not_found", (method, url, r.text)
    listed = (await c.get("/v1/jobs?limit=100", headers=A)).json()["items"]
    assert job_a["id"] not in {j["id"] for j in listed}

    # B still holds it: its record, its answers and the shared merge tree are untouched.
    assert (await c.get(f"/v1/objects/{oid}", headers=B)).status_code == 200
    r = await c.post("/v1/cage2d", json=body, headers=B)
    assert r.status_code == 200 and r.json()["escape_opening"] == job_a["result"]["escape_opening"]
    assert cache.get(merge_tree_key(oid)) is not None
    # The last holder's delete drops the derived data.
    assert (await c.delete(f"/v1/objects/{oid}", headers=B)).status_code == 204
    assert cache.get(merge_tree_key(oid)) is None and oid not in cache.cached_objects()
    assert (await c.get(f"/v1/objects/{oid}", headers=B)).status_code == 404
    # Registering again starts afresh (201) and computes the same answer.
    r = await c.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
    assert r.status_code == 201
    r = await c.post("/v1/jobs", json=body, headers=A)
    again = await _finished(api, r.headers["location"], A)
    assert r.json()["id"] == job_a["id"] and again["result"]["escape_opening"] == job_a["result"]["escape_opening"]


@pytest.mark.anyio
async def test_deleting_an_object_cancels_its_running_jobs(api: Api) -> None:
    oid = await _register(api, wavy(2400, seed=0.77), A)
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    loc = r.headers["location"]
    await _wait_running(api, loc, A)
    assert (await api.client.delete(f"/v1/objects/{oid}", headers=A)).status_code == 204
    assert (await api.client.get(loc, headers=A)).status_code == 404
    # The worker is free: a small job finishes.
    small = await _register(api, unique_waist(6.5), A)
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": small}, headers=A)
    assert (await _finished(api, r.headers["location"], A))["status"] == "succeeded"


@pytest.mark.anyio
async def test_delete_of_a_finished_job_removes_it_and_of_an_unfinished_one_cancels_it(api: Api) -> None:
    c = api.client
    oid = await _register(api, unique_waist(4.75), A)
    r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    job = await _finished(api, r.headers["location"], A)
    assert (await c.delete(f"/v1/jobs/{job['id']}", headers=B)).status_code == 404
    r = await c.delete(f"/v1/jobs/{job['id']}", headers=A)
    assert r.status_code == 204
    for method in ("GET", "DELETE"):
        assert (await c.request(method, f"/v1/jobs/{job['id']}", headers=A)).status_code == 404
    assert (await c.get(f"/v1/objects/{oid}", headers=A)).status_code == 200  # the object stays
    # Unfinished: cancelled and kept (200); a second DELETE then removes the cancelled job.
    big = await _register(api, wavy(2400, seed=0.31), A)
    r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": big}, headers=A)
    loc = r.headers["location"]
    await _wait_running(api, loc, A)
    r = await c.delete(loc, headers=A)
    assert r.status_code == 200 and r.json()["status"] == "cancelled"
    assert (await c.delete(loc, headers=A)).status_code == 204
    assert (await c.get(loc, headers=A)).status_code == 404


@pytest.mark.anyio
async def test_quotas_name_the_quota_and_the_use_and_spare_other_tenants(api: Api) -> None:
    c, s, store = api.client, api.services.settings, api.services.store
    saved = (s.quota_objects, s.quota_bytes, s.quota_active_jobs)
    try:
        held = store.object_usage("alice")[0]
        s.quota_objects = held + 2
        first = await _register(api, unique_waist(7.1), A)
        await _register(api, unique_waist(7.2), A)
        r = await c.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(7.3)}, headers=A)
        p = r.json()
        assert r.status_code == 429 and p["code"] == "quota_objects" and "CAGING_QUOTA_OBJECTS" in p["detail"]
        assert p["location"] == {"quota": "objects", "setting": "CAGING_QUOTA_OBJECTS", "limit": held + 2, "used": held + 2}
        # A known object costs nothing; another tenant has its own count; deleting frees a place.
        r = await c.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(7.1)}, headers=A)
        assert r.status_code == 200
        assert store.object_usage("bob")[0] < held + 2
        assert (await c.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(7.3)}, headers=B)).status_code == 201
        assert (await c.delete(f"/v1/objects/{first}", headers=A)).status_code == 204
        await _register(api, unique_waist(7.3), A)

        s.quota_objects = 0
        used = store.object_usage("alice")[1]
        s.quota_bytes = used + 100
        r = await c.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(7.4)}, headers=A)
        p = r.json()
        assert r.status_code == 413 and p["code"] == "quota_bytes" and "CAGING_QUOTA_BYTES" in p["detail"]
        assert p["location"]["used"] == used and p["location"]["limit"] == used + 100 and p["location"]["requested"] > 100
        assert (await c.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(7.4)}, headers=B)).status_code == 201
        s.quota_bytes = 0

        s.quota_active_jobs = 1
        big = await _register(api, wavy(2400, seed=0.55), A)
        small = await _register(api, unique_waist(7.5), A)
        r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": big}, headers=A)
        assert r.status_code == 202
        loc = r.headers["location"]
        r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": small}, headers=A)
        p = r.json()
        assert r.status_code == 429 and p["code"] == "quota_active_jobs" and int(r.headers["retry-after"]) >= 1
        assert p["location"] == {"quota": "active_jobs", "setting": "CAGING_QUOTA_ACTIVE_JOBS", "limit": 1, "used": 1}
        # The same submit again is the same job, not a new one; other tenants are not limited.
        assert (await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": big}, headers=A)).status_code == 200
        oid_b = await _register(api, unique_waist(7.6), B)
        r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid_b}, headers=B)
        assert r.status_code == 202
        assert (await c.delete(loc, headers=A)).status_code == 200
        r = await c.post("/v1/jobs", json={"kind": "grasps2d", "object_id": small}, headers=A)
        assert r.status_code == 202
        await _finished(api, r.headers["location"], A)
    finally:
        s.quota_objects, s.quota_bytes, s.quota_active_jobs = saved


def test_object_memory_expires_so_a_delete_on_another_replica_is_seen(tmp_path: Path) -> None:
    store = Store(f"sqlite:///{tmp_path / 'jobs.sqlite'}")
    settings = Settings(database_url=store.url)
    replica1, replica2 = ObjectService(settings, store), ObjectService(settings, store)
    from service.hashing import canonical_polygon

    out, _ = replica1.save("t", canonical_polygon(unique_waist(2.0)))
    assert replica1.get("t", out.id)["id"] == out.id and replica1.peek("t", out.id) is not None
    assert store.delete_object("t", out.id)
    replica2.forget("t", out.id)
    time.sleep(MEMORY_TTL_S + 0.05)
    assert replica1.peek("t", out.id) is None
    with pytest.raises(Exception) as info:
        replica1.get("t", out.id)
    assert getattr(info.value, "status", None) == 404


def _sweep_setup(cache: Any, tmp_path: Path) -> tuple[Lifecycle, Store, str, str]:
    store = Store(f"sqlite:///{tmp_path / 'jobs.sqlite'}")
    settings = Settings(database_url=store.url, retention_s=3600.0)
    from service.hashing import canonical_polygon

    objects = ObjectService(settings, store)
    held = objects.save("t", canonical_polygon(unique_waist(2.5)))[0].id
    orphan = "ob_" + uuid.uuid4().hex + "00000000"
    for oid in (held, orphan):
        cache.put(key("mergetree", SOLVER_VERSION, oid), b"tree")
        cache.put(key("tunnels3d", SOLVER_VERSION, oid), b"table")
    cache.put(key("cancel", "jb_x-1"), b"1")
    now = time.time()
    for i, (status, finished) in enumerate((("succeeded", now - 7200), ("failed", now - 10), ("running", None), ("cancelled", now - 4000))):
        store.create_job({"id": f"jb_{i}", "tenant": "t", "kind": "grasps2d", "object_id": held, "request": {}})
        store.update_job(f"jb_{i}", status=status, finished_at=finished)
    store.update_job("jb_2", created_at=now - 9000)
    lifecycle = Lifecycle(settings, store, cache, None, objects, TreeAnswers(cache, Metrics(), 4))  # type: ignore[arg-type]
    return lifecycle, store, held, orphan


def test_retention_sweep_local_cache(tmp_path: Path) -> None:
    cache = LocalCache(tmp_path / "cache")
    lifecycle, store, held, orphan = _sweep_setup(cache, tmp_path)
    removed = lifecycle.sweep()
    # Jobs finished over an hour ago go; recent and unfinished ones stay. Orphans go at once.
    assert {j for j in ("jb_0", "jb_1", "jb_2", "jb_3") if store.get_job(j)} == {"jb_1", "jb_2"}
    assert removed == {"jobs": 2, "cache_entries": 2, "orphaned_objects": 1}
    assert cache.get(merge_tree_key(orphan)) is None and cache.cached_objects() == {held}
    # An entry read recently is kept; one unused for longer than the age goes.
    old = time.time() - 7200
    for k in (key("tunnels3d", SOLVER_VERSION, held), key("cancel", "jb_x-1"), merge_tree_key(held)):
        os.utime(cache._path(k), (old, old))
    assert cache.get(merge_tree_key(held)) == b"tree"
    assert lifecycle.sweep()["cache_entries"] == 2
    assert cache.get(merge_tree_key(held)) == b"tree" and cache.get(key("tunnels3d", SOLVER_VERSION, held)) is None
    assert cache.get(key("cancel", "jb_x-1")) is None


@pytest.fixture
def redis_cache() -> Iterator[RedisCache]:
    cache = RedisCache(REDIS_URL, prefix=f"caging-test-{uuid.uuid4().hex[:8]}:")
    try:
        cache.ping()
    except Exception:
        pytest.fail(f"Redis at {REDIS_URL} is needed for this test")
    yield cache
    for k in cache.client.scan_iter(match=cache.prefix + "*"):
        cache.client.delete(k)


def test_retention_sweep_redis_cache(redis_cache: RedisCache, tmp_path: Path) -> None:
    lifecycle, _, held, orphan = _sweep_setup(redis_cache, tmp_path)
    assert redis_cache.cached_objects() == {held, orphan}
    removed = lifecycle.sweep()
    assert removed == {"jobs": 2, "cache_entries": 2, "orphaned_objects": 1}
    assert redis_cache.cached_objects() == {held}
    assert redis_cache.get(key("cancel", "jb_x-1")) == b"1"
    assert redis_cache.drop_object(held) == 2 and redis_cache.cached_objects() == set()
    # Age 0: every entry counts as unused.
    assert redis_cache.sweep(0.0) == 1 and redis_cache.get(key("cancel", "jb_x-1")) is None


@pytest.fixture(scope="module")
async def retaining(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str) -> AsyncIterator[Api]:
    s = settings_for(tmp_path_factory.mktemp("retain"), retention_s=1.0, retention_interval_s=0.25)
    async for a in open_api(s):
        yield a


@pytest.mark.anyio
async def test_retention_removes_finished_jobs_in_the_background(retaining: Api) -> None:
    oid = await _register(retaining, unique_waist(3.5), A)
    r = await retaining.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    job = await _finished(retaining, r.headers["location"], A)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        r = await retaining.client.get(f"/v1/jobs/{job['id']}", headers=A)
        if r.status_code == 404:
            break
        assert r.status_code == 200
        await asyncio.sleep(0.2)
    assert r.status_code == 404
    assert (await retaining.client.get(f"/v1/objects/{oid}", headers=A)).status_code == 200
