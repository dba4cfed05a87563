"""The job-kind registry and the planar runners, called without Dask."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import pytest
from pydantic import TypeAdapter

from schemas.cage2d import Cage2DResult, Grasps2DResult
from schemas.jobs import Cage2DJobRequest, Grasps2DJobRequest, JobRequestBase
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import JobKind, RunContext, get_kind, kinds, register, request_union
from solver.planar import build_merge_tree
from solver.polygon import normalize_polygon

from .shapes import WAIST, WAIST_GRASP


def test_union_discriminates_on_kind() -> None:
    names = {k.name for k in kinds()}
    assert {"cage2d", "grasps2d"} <= names
    ta = TypeAdapter(request_union())
    assert isinstance(ta.validate_python({"kind": "grasps2d", "object_id": "ob_1"}), Grasps2DJobRequest)
    assert isinstance(ta.validate_python({"kind": "cage2d", "object_id": "ob_1", "grasp": WAIST_GRASP}), Cage2DJobRequest)


def test_register_checks_the_discriminator() -> None:
    class Wrong(JobRequestBase):
        kind: Literal["other"] = "other"

    with pytest.raises(ValueError, match="must default"):
        register(JobKind("mismatch", Wrong, Cage2DResult, "polygon", lambda c, g, r: {}, "x"))
    with pytest.raises(ValueError, match="already registered"):
        register(JobKind("cage2d", Cage2DJobRequest, Cage2DResult, "polygon", lambda c, g, r: {}, "x"))


def test_planar_runners_validate_and_use_the_cache(tmp_path: Path) -> None:
    canon = canonical_polygon(WAIST)
    geometry = {"vertices": canon.vertices.tolist()}
    cache = LocalCache(tmp_path)
    ctx = RunContext(canon.id, cache, lambda f: None, {})
    req = Cage2DJobRequest(object_id=canon.id, grasp=WAIST_GRASP).model_dump(mode="json")
    res = get_kind("cage2d").run(ctx, geometry, req)
    Cage2DResult.model_validate(res)
    assert ctx.events == {"cache_miss": ["merge_tree"]}
    ctx2 = RunContext(canon.id, cache, lambda f: None, {})
    listing = get_kind("grasps2d").run(ctx2, geometry, {"kind": "grasps2d", "object_id": canon.id})
    Grasps2DResult.model_validate(listing)
    assert ctx2.events == {"cache_hit": ["merge_tree"]}
    direct = build_merge_tree(normalize_polygon(geometry["vertices"])[0]).immobilizing_grasps()
    assert [g["escape_opening"] for g in direct] == listing["escape_openings"]


def test_cache_entry_from_another_tree_layout_is_a_miss_and_is_rebuilt(tmp_path: Path) -> None:
    from service.cache import dumps_arrays, loads_arrays
    from service.kinds_planar import merge_tree_key

    canon = canonical_polygon(WAIST)
    geometry = {"vertices": canon.vertices.tolist()}
    cache = LocalCache(tmp_path)
    cache.put(merge_tree_key(canon.id), dumps_arrays({"vertices": canon.vertices}))  # an older, smaller layout
    ctx = RunContext(canon.id, cache, lambda f: None, {})
    listing = get_kind("grasps2d").run(ctx, geometry, {"kind": "grasps2d", "object_id": canon.id})
    assert ctx.events == {"cache_miss": ["merge_tree"]} and listing["grasps"]
    assert set(loads_arrays(cache.get(merge_tree_key(canon.id)))) > {"vertices"}
