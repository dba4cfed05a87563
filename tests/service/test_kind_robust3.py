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
