"""The ``plan2d`` job kind: runner without Dask against the library, and over the API with its drawing."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas.plan2d import Plan2DJobRequest, Plan2DResult
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import RunContext, get_kind, load_kinds
from solver.plan.ranking import plan2d
from solver.polygon import normalize_polygon

from .conftest import A

U_SLOT = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]


@pytest.fixture(autouse=True)
def _all_kinds() -> None:
    load_kinds()


def test_plan_runner_matches_the_library_and_reuses_the_tree(tmp_path: Path) -> None:
    canon = canonical_polygon(U_SLOT)
    ctx = RunContext(canon.id, LocalCache(tmp_path), lambda f: None, {})
    geometry = {"vertices": canon.vertices.tolist()}
    req = Plan2DJobRequest(object_id=canon.id, eps=0.01).model_dump(mode="json")
    res = get_kind("plan2d").run(ctx, geometry, req)
    Plan2DResult.model_validate(res)
    get_kind("plan2d").run(ctx, geometry, req)
    assert ctx.events["cache_miss"] == ["merge_tree"] and ctx.events["cache_hit"] == ["merge_tree"]
    poly, _ = normalize_polygon(geometry["vertices"])
    direct = plan2d(poly, eps=0.01)
    assert [g["opening_window"] for g in res["grasps"]] == [g["opening_window"] for g in direct["grasps"]]
    best = res["grasps"][0]
    assert best["band"]["kind"] == "proven" and best["band"]["guaranteed"]
    assert best["opening_window"] == [pytest.approx(1.0), pytest.approx(2 ** 0.5)]


async def test_plan_job_over_the_api_with_its_drawing(api) -> None:
    r = await api.client.post("/v1/jobs", json={"kind": "plan2d", "object": {"type": "polygon", "vertices": U_SLOT},
                                                "eps": 0.01, "samples": 20}, headers=A)
    assert r.status_code == 202, r.text
    location = r.headers["location"]
    job = (await api.client.get(f"{location}?wait=60", headers=A)).json()
    assert job["status"] == "succeeded", job
    check = job["result"]["grasps"][0]["caging_sets"][0]["check"]
    assert check["kind"] == "sampled" and check["inside_ok"] == check["inside_total"] > 0
    svg = await api.client.get(f"{location}/render.svg", headers=A)
    assert svg.status_code == 200 and "capture region" in svg.text
    bad = await api.client.post("/v1/jobs", json={"kind": "plan2d", "object": {"type": "polygon", "vertices": U_SLOT},
                                                  "eps": -1}, headers=A)
    assert bad.status_code == 422 and bad.json()["code"] == "invalid_request"
