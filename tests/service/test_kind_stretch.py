"""The ``stretch2d`` and ``stretchgrasps2d`` job kinds: runners against the library, the cache, the API."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from schemas.stretch2d import (
    Stretch2DJobRequest,
    Stretch2DResult,
    StretchGrasps2DJobRequest,
    StretchGrasps2DResult,
)
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import RunContext, get_kind, load_kinds
from solver.planar.stretch import cage2d_stretch
from solver.polygon import normalize_polygon

from .conftest import A

CUP = [[0, 0], [6, 0], [6, 2], [4, 2], [5, 1], [1, 1], [2, 2], [0, 2]]
"""cup45 of tests/solver/planar/shapes_stretch.py: escape opening sqrt 10."""
GRASP = {"finger1": {"point": [1, 1]}, "finger2": {"point": [5, 1]}}


@pytest.fixture(autouse=True)
def _all_kinds() -> None:
    load_kinds()


def test_stretch_runners_match_the_library_and_reuse_the_table(tmp_path: Path) -> None:
    canon = canonical_polygon(CUP)
    ctx = RunContext(canon.id, LocalCache(tmp_path), lambda f: None, {})
    geometry = {"vertices": canon.vertices.tolist()}
    req = Stretch2DJobRequest(object_id=canon.id, grasp=GRASP).model_dump(mode="json")
    res = get_kind("stretch2d").run(ctx, geometry, req)
    Stretch2DResult.model_validate(res)
    listing = get_kind("stretchgrasps2d").run(ctx, geometry, StretchGrasps2DJobRequest(object_id=canon.id).model_dump())
    StretchGrasps2DResult.model_validate(listing)
    assert ctx.events["cache_miss"] == ["stretch_table"] and ctx.events["cache_hit"] == ["stretch_table"]
    direct = cage2d_stretch(normalize_polygon(geometry["vertices"])[0], GRASP).to_dict()
    assert res["escape_opening"] == pytest.approx(direct["escape_opening"], abs=1e-12)
    assert res["escape_opening"] == pytest.approx(math.sqrt(10.0))
    assert [g["escape_opening"] for g in listing["grasps"]] == [pytest.approx(math.sqrt(10.0))]


async def test_stretch_job_over_the_api_differs_from_squeezing(api) -> None:
    body = {"object": {"type": "polygon", "vertices": CUP}, "grasp": GRASP}
    r = await api.client.post("/v1/jobs", json={"kind": "stretch2d"} | body, headers=A)
    assert r.status_code == 202, r.text
    s = await api.client.post("/v1/jobs", json={"kind": "cage2d"} | body, headers=A)
    assert s.json()["id"] != r.json()["id"]
    job = (await api.client.get(f"{r.headers['location']}?wait=30", headers=A)).json()
    assert job["status"] == "succeeded", job
    res = job["result"]
    assert res["grasp_caged"] and res["caged_above"] == pytest.approx(math.sqrt(10.0))
    assert [c["kind"] for c in res["caging_sets"]] == ["maximal"]
    squeeze = (await api.client.get(f"{s.headers['location']}?wait=30", headers=A)).json()
    assert squeeze["status"] == "succeeded" and not squeeze["result"]["grasp_caged"]
    drawing = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert drawing.status_code == 200 and drawing.headers["content-type"].startswith("image/svg+xml")
    assert "stretching grasp, opening 4" in drawing.text and "polyline" in drawing.text


async def test_stretch_placement_job_over_the_api(api) -> None:
    """Fingers anywhere pushing apart inside cup45 (bottom corners 4 apart, escape sqrt 10): the library's
    answer (checked against the superlevel grid in tests/solver/planar/test_stretch_placement.py)."""
    from schemas.stretch2d import StretchPlacement2DResult
    from solver.planar.stretch_placement import cage_stretch_placement

    fingers = {"finger1": [1.1, 1.05], "finger2": [4.9, 1.05]}
    body = {"kind": "stretchplacement2d", "object": {"type": "polygon", "vertices": CUP}, "fingers": fingers}
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code == 202, r.text
    job = (await api.client.get(f"{r.headers['location']}?wait=30", headers=A)).json()
    assert job["status"] == "succeeded", job
    got = StretchPlacement2DResult.model_validate(job["result"])
    direct = cage_stretch_placement(normalize_polygon(CUP)[0], fingers["finger1"], fingers["finger2"])
    assert got.caged is direct["caged"] is True
    assert got.escape_opening == pytest.approx(direct["escape_opening"], abs=1e-12)
    assert got.escape_opening == pytest.approx(math.sqrt(10.0))
    assert got.immobilizing_grasp is not None and got.immobilizing_grasp.opening == pytest.approx(4.0)
    drawing = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert drawing.status_code == 200 and "the stretch ends at" in drawing.text
    inside = body | {"fingers": {"finger1": [3.0, 0.5], "finger2": [4.9, 1.05]}}
    refused = await api.client.post("/v1/jobs", json=inside, headers=A)
    assert refused.status_code == 422 and refused.json()["code"] == "finger_inside_object", refused.text
