"""Jobs over the ASGI app with a real embedded Dask worker.

The answers are checked against the solver library called directly in the
test process (the lazy search, an independent path from the merge tree the
service uses by default).
"""

from __future__ import annotations

import asyncio
import math
import xml.etree.ElementTree as ET

import pytest

from solver.planar import cage2d
from solver.polygon import normalize_polygon

from .conftest import A, B, Api
from .shapes import WAIST, WAIST_GRASP, unique_waist

pytestmark = pytest.mark.anyio


async def obj(api: Api, verts: list, headers: dict = A) -> str:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=headers)
    assert r.status_code in (200, 201), r.text
    return r.json()["id"]


async def finished(api: Api, location: str, headers: dict = A) -> dict:
    r = await api.client.get(f"{location}?wait=20", headers=headers)
    assert r.status_code == 200, r.text
    job = r.json()
    assert job["status"] in ("succeeded", "failed", "cancelled"), job
    return job


async def test_cage2d_job_lifecycle_matches_library(api: Api) -> None:
    oid = await obj(api, WAIST)
    r = await api.client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": WAIST_GRASP}, headers=A)
    assert r.status_code == 202, r.text
    assert r.headers["location"] == f"/v1/jobs/{r.json()['id']}"
    assert r.json()["status"] in ("queued", "running", "succeeded")
    job = await finished(api, r.headers["location"])
    assert job["status"] == "succeeded" and job["progress"] == {"phase": "finished", "fraction": 1.0, "nodes_explored": 0} and job["attempts"] == 1
    res = job["result"]
    direct = cage2d(normalize_polygon(WAIST)[0], WAIST_GRASP).to_dict()
    assert res["caged"] is True and direct["caged"] is True
    assert math.isclose(res["escape_opening"], direct["escape_opening"], rel_tol=1e-12)
    assert math.isclose(res["escape_opening"], math.sqrt(10), rel_tol=1e-12)
    assert [c["max_opening"] for c in res["caging_sets"]] == pytest.approx([c["max_opening"] for c in direct["caging_sets"]])
    assert res["stats"]["method"] == "merge_tree"


async def test_search_method_returns_closed_list_trace(api: Api) -> None:
    oid = await obj(api, WAIST)
    body = {"kind": "cage2d", "object_id": oid, "grasp": WAIST_GRASP, "options": {"method": "search"}}
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    job = await finished(api, r.headers["location"])
    res = job["result"]
    assert res["stats"]["method"] == "search" and len(res["trace"]) > 0
    assert res["trace"][0]["role"] == "start"
    assert math.isclose(res["escape_opening"], math.sqrt(10), rel_tol=1e-12)


async def test_resubmission_is_idempotent_and_concurrent_submissions_compute_once(api: Api) -> None:
    oid = await obj(api, unique_waist(1.7))
    body = {"kind": "cage2d", "object_id": oid, "grasp": {"finger1": {"point": [1.7, 2.55]}, "finger2": {"point": [5.1, 2.55]}}}
    before = api.metric("caging_jobs_submitted_total", kind="cage2d")
    rs = await asyncio.gather(*[api.client.post("/v1/jobs", json=body, headers=A) for _ in range(6)])
    ids = {r.json()["id"] for r in rs}
    assert len(ids) == 1
    assert sorted(r.status_code for r in rs).count(202) == 1
    job = await finished(api, rs[0].headers["location"])
    assert job["attempts"] == 1
    assert api.metric("caging_jobs_submitted_total", kind="cage2d") - before == 1
    again = await api.client.post("/v1/jobs", json=body, headers=A)
    assert again.status_code == 200 and again.json()["id"] == job["id"] and again.json()["status"] == "succeeded"
    # Inline geometry with the same shape is the same canonical request, hence the same job.
    inline = {k: v for k, v in body.items() if k != "object_id"} | {"object": {"type": "polygon", "vertices": unique_waist(1.7)[::-1]}}
    r = await api.client.post("/v1/jobs", json=inline, headers=A)
    assert r.json()["id"] == job["id"]
    # Another tenant's identical request is another job.
    await obj(api, unique_waist(1.7), headers=B)
    rb = await api.client.post("/v1/jobs", json=body, headers=B)
    assert rb.status_code == 202 and rb.json()["id"] != job["id"]
    assert (await finished(api, rb.headers["location"], headers=B))["status"] == "succeeded"


async def test_second_query_on_same_object_rebuilds_nothing(api: Api) -> None:
    oid = await obj(api, unique_waist(2.3))
    miss0 = api.metric("caging_cache_requests_total", what="merge_tree", result="miss", where="worker")
    hit0 = api.metric("caging_cache_requests_total", what="merge_tree", result="hit", where="worker")
    g1 = {"finger1": {"point": [2.3, 1.5 * 2.3]}, "finger2": {"point": [3 * 2.3, 1.5 * 2.3]}}
    g2 = {"finger1": {"point": [2.3, 1.2 * 2.3]}, "finger2": {"point": [3 * 2.3, 1.7 * 2.3]}}
    r1 = await api.client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": g1}, headers=A)
    assert (await finished(api, r1.headers["location"]))["status"] == "succeeded"
    assert api.metric("caging_cache_requests_total", what="merge_tree", result="miss", where="worker") - miss0 == 1
    r2 = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    assert (await finished(api, r2.headers["location"]))["status"] == "succeeded"
    assert api.metric("caging_cache_requests_total", what="merge_tree", result="miss", where="worker") - miss0 == 1
    assert api.metric("caging_cache_requests_total", what="merge_tree", result="hit", where="worker") - hit0 == 1
    api_hit0 = api.metric("caging_cache_requests_total", what="merge_tree", result="hit", where="api")
    r3 = await api.client.post("/v1/cage2d", json={"object_id": oid, "grasp": g2}, headers=A)
    assert r3.status_code == 200 and r3.json()["stats"]["method"] == "merge_tree"
    r4 = await api.client.get(f"/v1/objects/{oid}/grasps", headers=A)
    assert r4.status_code == 200 and len(r4.json()["grasps"]) >= 1
    assert api.metric("caging_cache_requests_total", what="merge_tree", result="hit", where="api") - api_hit0 == 2
    assert api.metric("caging_cache_requests_total", what="merge_tree", result="miss", where="worker") - miss0 == 1
    stored = (await api.client.get(f"/v1/objects/{oid}", headers=A)).json()
    direct = cage2d(normalize_polygon(stored["geometry"]["vertices"])[0], g2).to_dict()
    assert r3.json()["escape_opening"] == pytest.approx(direct["escape_opening"], rel=1e-12)
    # Snapping to the hashing grid moves vertices by at most half a quantum.
    raw = cage2d(normalize_polygon(unique_waist(2.3))[0], g2).to_dict()
    assert abs(r3.json()["escape_opening"] - raw["escape_opening"]) <= 2 * stored["report"]["quantum"]


async def test_sync_cage2d_cold_object_runs_job_within_budget(api: Api) -> None:
    verts = unique_waist(0.77)
    g = {"finger1": {"point": [0.77, 1.5 * 0.77]}, "finger2": {"point": [3 * 0.77, 1.5 * 0.77]}}
    r = await api.client.post("/v1/cage2d", json={"object": {"type": "polygon", "vertices": verts}, "grasp": g}, headers=A)
    assert r.status_code == 200, r.text
    # 0.77 is not a binary fraction: the hashing grid (about 2**-31 of the size) moves vertices slightly.
    assert r.json()["caged"] is True and r.json()["escape_opening"] == pytest.approx(math.sqrt(10) * 0.77, rel=2**-29)


async def test_grasp_errors_are_problems_with_solver_codes(api: Api) -> None:
    oid = await obj(api, WAIST)
    far = {"finger1": {"point": [10, 10]}, "finger2": {"point": [3, 1.5]}}
    r = await api.client.post("/v1/cage2d", json={"object_id": oid, "grasp": far}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "grasp_off_boundary" and r.json()["location"]["finger"] == 1
    r = await api.client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": far, "options": {"method": "search"}}, headers=A)
    job = await finished(api, r.headers["location"])
    assert job["status"] == "failed" and job["problem"]["code"] == "grasp_off_boundary"
    r = await api.client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": {"finger1": {"point": [1, 1.5], "s": 2}, "finger2": {"vertex": 0}}}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request"
    r = await api.client.post("/v1/jobs", json={"kind": "cage9d", "object_id": oid}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "invalid_request"
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": "ob_nope"}, headers=A)
    assert r.status_code == 404 and r.json()["code"] == "not_found"
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d"}, headers=A)
    assert r.status_code == 422 and "object_id" in r.json()["detail"]


async def test_mesh_given_to_planar_job_is_refused(api: Api) -> None:
    import trimesh

    box = trimesh.creation.box()
    r = await api.client.post("/v1/objects", json={"type": "mesh", "vertices": box.vertices.tolist(), "faces": box.faces.tolist()}, headers=A)
    mid = r.json()["id"]
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": mid}, headers=A)
    assert r.status_code == 422 and r.json()["code"] == "wrong_object_kind"
    r = await api.client.get(f"/v1/objects/{mid}/grasps", headers=A)
    assert r.status_code == 422 and r.json()["code"] == "wrong_object_kind"


async def test_list_pagination_isolation_and_status_filter(api: Api) -> None:
    oid = await obj(api, unique_waist(4.1), headers=B)
    made = []
    for i in range(7):
        y = 4.1 * (1.1 + 0.1 * i)
        g = {"finger1": {"point": [4.1, y]}, "finger2": {"point": [3 * 4.1, y]}}
        r = await api.client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": g}, headers=B)
        made.append(r.json()["id"])
    seen: list[str] = []
    cursor = None
    while True:
        url = "/v1/jobs?limit=3" + (f"&cursor={cursor}" if cursor else "")
        page = (await api.client.get(url, headers=B)).json()
        seen += [j["id"] for j in page["items"]]
        cursor = page["next_cursor"]
        if not cursor:
            break
    assert set(made) <= set(seen) and len(seen) == len(set(seen))
    a_ids = {j["id"] for j in (await api.client.get("/v1/jobs?limit=100", headers=A)).json()["items"]}
    assert not a_ids & set(made)
    r = await api.client.get(f"/v1/jobs/{made[0]}", headers=A)
    assert r.status_code == 404
    r = await api.client.delete(f"/v1/jobs/{made[0]}", headers=A)
    assert r.status_code == 404
    r = await api.client.get(f"/v1/jobs/{made[0]}/render.svg", headers=A)
    assert r.status_code == 404
    r = await api.client.get("/v1/jobs?cursor=%%%garbage", headers=B)
    assert r.status_code == 422 and r.json()["code"] == "invalid_cursor"
    r = await api.client.get("/v1/jobs?status=bogus", headers=B)
    assert r.status_code == 422
    for job_id in made:
        await finished(api, f"/v1/jobs/{job_id}", headers=B)
    done = (await api.client.get("/v1/jobs?status=succeeded&limit=100", headers=B)).json()["items"]
    assert set(made) <= {j["id"] for j in done}


async def test_cancel_stops_a_running_job_and_resubmission_requeues(api: Api) -> None:
    from .shapes import wavy

    verts = wavy(2400, seed=0.123)
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
    oid = r.json()["id"]
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    loc = r.headers["location"]
    for _ in range(100):
        if (await api.client.get(loc, headers=A)).json()["status"] == "running":
            break
        await asyncio.sleep(0.05)
    r = await api.client.delete(loc, headers=A)
    assert r.status_code == 200 and r.json()["status"] == "cancelled" and r.json()["problem"]["code"] == "cancelled"
    # The worker is free again quickly: a small job completes while the big one would still be running.
    small = await obj(api, unique_waist(5.5))
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": small}, headers=A)
    job = await finished(api, r.headers["location"])
    assert job["status"] == "succeeded"
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    assert r.status_code == 202 and r.json()["status"] == "queued"
    await api.client.delete(loc, headers=A)


async def test_render_svg_shows_polygon_grasp_punctures_and_escape(api: Api) -> None:
    oid = await obj(api, WAIST)
    r = await api.client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": WAIST_GRASP}, headers=A)
    job = await finished(api, r.headers["location"])
    r = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml")
    root = ET.fromstring(r.text)
    ns = "{http://www.w3.org/2000/svg}"
    assert len(root.findall(f".//{ns}polygon")) == 1
    titles = [t.text for t in root.iter(f"{ns}title")]
    assert any(t.startswith("immobilizing grasp") for t in titles)
    assert sum(1 for t in titles if "puncture" in t) == len(job["result"]["caging_sets"]) >= 1
    assert "escape opening: 3.16228" in r.text
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    job = await finished(api, r.headers["location"])
    r = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert r.status_code == 200 and ET.fromstring(r.text) is not None


async def test_sync_endpoints_answer_202_with_location_beyond_the_budget(api: Api) -> None:
    settings = api.services.settings
    budget = settings.sync_budget_s
    settings.sync_budget_s = 0.0
    try:
        verts = unique_waist(0.61)
        g = {"finger1": {"point": [0.61, 1.5 * 0.61]}, "finger2": {"point": [3 * 0.61, 1.5 * 0.61]}}
        r = await api.client.post("/v1/cage2d", json={"object": {"type": "polygon", "vertices": verts}, "grasp": g}, headers=A)
        assert r.status_code == 202 and r.headers["location"] == f"/v1/jobs/{r.json()['id']}", r.text
        assert r.json()["kind"] == "cage2d"
        job = await finished(api, r.headers["location"])
        assert job["status"] == "succeeded" and job["result"]["caged"] is True
        oid = await obj(api, unique_waist(0.67))
        r = await api.client.get(f"/v1/objects/{oid}/grasps", headers=A)
        assert r.status_code == 202 and r.json()["kind"] == "grasps2d"
        await finished(api, r.headers["location"])
        r = await api.client.get(f"/v1/objects/{oid}/grasps", headers=A)
        assert r.status_code == 200 and r.json()["grasps"]
    finally:
        settings.sync_budget_s = budget
