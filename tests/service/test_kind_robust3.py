"""The ``robust3`` job kind, called without Dask."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import TypeAdapter

from schemas.robust3 import Robust3JobRequest, Robust3Result
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import RunContext, get_kind, kinds, load_kinds, request_union
from solver.errors import GeometryError
from solver.robust3.api import solve

from .conftest import A

TRIANGLE = [[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]]


@pytest.fixture(autouse=True)
def _all_kinds() -> None:
    # What the API process and every worker do at start-up.
    load_kinds()


def test_robust3_is_registered_and_discriminated() -> None:
    assert "robust3" in {k.name for k in kinds()}
    ta = TypeAdapter(request_union())
    req = ta.validate_python({"kind": "robust3", "object_id": "ob_1", "triads": [[0, 1, 2]]})
    assert isinstance(req, Robust3JobRequest)
    assert get_kind("robust3").object_kind == "polygon"


def test_robust3_runner_answers_on_the_canonical_polygon(tmp_path: Path) -> None:
    canon = canonical_polygon(TRIANGLE)
    geometry = {"vertices": canon.vertices.tolist()}
    ctx = RunContext(canon.id, LocalCache(tmp_path), lambda f: None, {})
    req = Robust3JobRequest(
        object_id=canon.id, triads=[(0, 1, 2)], shapes=[(2.5, 2.5, 2.5), (3.5, 3.5, 3.5)], grid={"resolution": 12}
    ).model_dump(mode="json")
    res = get_kind("robust3").run(ctx, geometry, req)
    Robust3Result.model_validate(res)
    assert [q["verdict"] for q in res["queries"]] == ["caging", "escape"]
    assert res["h"]["samples_inside"] > 0


def test_robust3_runner_refuses_a_non_convex_object(tmp_path: Path) -> None:
    canon = canonical_polygon([[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]])
    ctx = RunContext(canon.id, LocalCache(tmp_path), lambda f: None, {})
    with pytest.raises(GeometryError) as err:
        get_kind("robust3").run(ctx, {"vertices": canon.vertices.tolist()}, {"kind": "robust3", "triads": [[0, 1, 2]]})
    assert err.value.code == "not_convex"


@pytest.mark.anyio
async def test_robust3_job_over_the_api(api) -> None:
    """A robust3 job through the ASGI app and a real embedded worker, checked against the library."""
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": TRIANGLE}, headers=A)
    assert r.status_code in (200, 201), r.text
    oid = r.json()["id"]
    body = {"kind": "robust3", "object_id": oid, "triads": [[0, 1, 2]], "shapes": [[2.5, 2.5, 2.5]], "grid": {"resolution": 12}}
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code == 202, r.text
    r = await api.client.get(f"{r.headers['location']}?wait=60", headers=A)
    job = r.json()
    assert job["status"] == "succeeded", job
    res = job["result"]
    direct = solve({"polygon": res["polygon"]["vertices"], "triads": [[0, 1, 2]], "shapes": [[2.5, 2.5, 2.5]], "grid": {"resolution": 12}})
    assert res["queries"][0]["verdict"] == direct["queries"][0]["verdict"] == "caging"
    assert res["h"]["samples_inside"] == direct["h"]["samples_inside"] > 0
    bad = {"kind": "robust3", "object_id": oid, "triads": [[0, 1]]}
    r = await api.client.post("/v1/jobs", json=bad, headers=A)
    assert r.status_code == 422, r.text
