"""The ``robust3`` job kind, called without Dask."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import TypeAdapter, ValidationError

from schemas.robust3 import Robust3JobRequest, Robust3Result
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import RunContext, get_kind, kinds, load_kinds, request_union
from solver.errors import GeometryError
from service.kinds_robust3 import solve_json as solve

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


def _regular(n: int) -> list[list[float]]:
    import math

    return [[2 * math.cos(2 * math.pi * k / n), 2 * math.sin(2 * math.pi * k / n)] for k in range(n)]


@pytest.mark.anyio
@pytest.mark.parametrize(
    "fields,code,field",
    [
        ({"triads": [[0, 1, 7]]}, "bad_triad", "triads.0"),
        ({"triads": [[0, -1, 2]]}, "invalid_request", "body.robust3.triads.0.1"),
        ({"triads": [[0, 1, 2]], "grid": {"bounds": [[3, 1], [3, 1], [3, 1]]}}, "invalid_request", "body.robust3.grid.bounds"),
        ({"triads": [[0, 1, 2]], "grid": {"bounds": [[-1e308, 1e308], [0, 1], [0, 1]]}}, "invalid_request", "body.robust3.grid.bounds.0.0"),
        ({"triads": [[0, 1, 2]], "placement": {"shape": [1e308, 1e308, 1e308]}}, "invalid_request", "body.robust3.placement.shape.0"),
        ({"triads": [[0, 1, 2]], "placement": {"shape": [1e200, 1e200, 1e200]}}, "placement_shape_out_of_range", "placement.shape"),
        ({"triads": [[0, 1, 2]], "shapes": [[1e309, 1, 1]]}, "invalid_request", "body.robust3.shapes.0.0"),
    ],
)
async def test_robust3_refusals_happen_at_submit(api, fields, code, field) -> None:
    """What the object makes checkable is a 422 at submit, not a 202 and a failed job (issue 16, items 5 and 6)."""
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": TRIANGLE}, headers=A)
    oid = r.json()["id"]
    body = {"kind": "robust3", "object_id": oid, **fields}
    content = __import__("json").dumps(body).replace("Infinity", "1e309")
    r = await api.client.post("/v1/jobs", content=content, headers={**A, "Content-Type": "application/json"})
    assert r.status_code == 422, r.text
    problem = r.json()
    assert problem["code"] == code, problem
    assert problem["location"]["field"].startswith(field), problem
    listed = await api.client.get("/v1/jobs", headers=A)
    assert not any(j["request"] == {**body, "object_id": oid} for j in listed.json()["items"])


@pytest.mark.anyio
async def test_too_many_triads_is_refused_at_submit(api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": _regular(40)}, headers=A)
    oid = r.json()["id"]
    body = {"kind": "robust3", "object_id": oid, "triads": [[0, 13, 26]], "grid": None, "grow": {"start": "ranked"}}
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code == 422, r.text
    assert r.json()["code"] == "too_many_triads"


@pytest.mark.anyio
async def test_job_responses_validate_against_the_published_kind_union(api) -> None:
    """The published job resource is discriminated by kind with a typed result (issue 16, item 7)."""
    from service.kinds import job_list_model, job_union

    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": TRIANGLE}, headers=A)
    body = {"kind": "robust3", "object_id": r.json()["id"], "triads": [[0, 1, 2]], "shapes": [[2.5, 2.5, 2.5]], "grid": None}
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    job = (await api.client.get(f"{r.headers['location']}?wait=60", headers=A)).json()
    typed = TypeAdapter(job_union()).validate_python(job)
    assert type(typed).__name__ == "Robust3Job" and type(typed.result) is Robust3Result
    page = (await api.client.get("/v1/jobs", headers=A)).json()
    job_list_model().model_validate(page)
    with pytest.raises(ValidationError):
        TypeAdapter(job_union()).validate_python({**job, "kind": "cage2d"})
