"""The ``cage3d`` job kind, called without Dask: canonical mesh in, Cage3DResult out, mesh cached."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from pydantic import TypeAdapter

from schemas.cage3d import Cage3DJobRequest, Cage3DResult
from service.cache import LocalCache
from service.hashing import canonical_mesh
from service.kinds import RunContext, get_kind, kinds, load_kinds, request_union
from service.kinds_spatial import mesh_key, tunnels_key
from solver.spatial.synthetic import dimpled_slab


@pytest.fixture(autouse=True)
def _all_kinds() -> None:
    load_kinds()


def test_cage3d_is_registered_and_discriminated() -> None:
    assert "cage3d" in {k.name for k in kinds()}
    ta = TypeAdapter(request_union())
    req = ta.validate_python({"kind": "cage3d", "object_id": "ob_1",
                              "grasp": {"finger1": {"point": [0, 0, 1]}, "finger2": {"vertex": 3}}})
    assert isinstance(req, Cage3DJobRequest)
    assert get_kind("cage3d").object_kind == "mesh"


def _slab_job(tmp_path: Path, **options):
    slab = dimpled_slab(6.0, 1.0, 0.3, 1.0)
    canon = canonical_mesh(slab.vertices, slab.faces)
    geometry = {"vertices": canon.vertices.tolist(), "faces": canon.faces.tolist()}
    req = Cage3DJobRequest(object_id=canon.id, grasp={"finger1": {"point": (0, 0, 0.2)},
                                                      "finger2": {"point": (0, 0, -0.2)}},
                           options=options).model_dump(mode="json")
    return canon, geometry, req, LocalCache(tmp_path)


def test_cage3d_runner_answers_and_caches_the_mesh_and_its_tunnel_table(tmp_path: Path) -> None:
    canon, geometry, req, cache = _slab_job(tmp_path)
    first = RunContext(canon.id, cache, lambda f: None, {})
    res = get_kind("cage3d").run(first, geometry, req)
    Cage3DResult.model_validate(res)
    assert res["caged"] and res["stats"]["tunnels"] == "complete"
    # The hashing grid moves vertices by at most half a quantum.
    assert res["immobilizing_grasp"]["opening"] == pytest.approx(0.4, abs=4 * canon.quantum)
    assert res["escape_opening"] == pytest.approx(1.0, abs=4 * canon.quantum)
    assert first.events == {"cache_miss": ["mesh3d", "tunnels3d"]}
    assert cache.get(mesh_key(canon.id)) is not None and cache.get(tunnels_key(canon.id)) is not None
    second = RunContext(canon.id, cache, lambda f: None, {})
    again = get_kind("cage3d").run(second, geometry, req)
    assert second.events == {"cache_hit": ["mesh3d", "tunnels3d"]}
    assert again["escape_opening"] == res["escape_opening"]


def test_cage3d_forward_tunnels_skip_the_table(tmp_path: Path) -> None:
    canon, geometry, req, cache = _slab_job(tmp_path, complete_tunnels=False)
    ctx = RunContext(canon.id, cache, lambda f: None, {})
    res = get_kind("cage3d").run(ctx, geometry, req)
    assert ctx.events == {"cache_miss": ["mesh3d"]}
    assert res["stats"]["tunnels"] == "forward"
    assert res["escape_opening"] == pytest.approx(1.0, abs=4 * canon.quantum)


def test_grasps3d_kind_lists_grasps_with_escape_openings(tmp_path: Path) -> None:
    """Issue 16 item 11: the listing as a job kind, each grasp with its escape opening, filterable."""
    from schemas.cage3d import Grasps3DJobRequest, Grasps3DResult

    canon, geometry, _, cache = _slab_job(tmp_path)
    ta = TypeAdapter(request_union())
    assert isinstance(ta.validate_python({"kind": "grasps3d", "object_id": canon.id}), Grasps3DJobRequest)
    assert get_kind("grasps3d").object_kind == "mesh"
    req = Grasps3DJobRequest(object_id=canon.id).model_dump(mode="json")
    ctx = RunContext(canon.id, cache, lambda f: None, {})
    res = get_kind("grasps3d").run(ctx, geometry, req)
    Grasps3DResult.model_validate(res)
    apex = [g for g in res["grasps"] if g["opening"] == pytest.approx(0.4, abs=4 * canon.quantum)]
    assert len(apex) == 1 and apex[0]["caged"]
    assert apex[0]["escape_opening"] == pytest.approx(1.0, abs=4 * canon.quantum)
    only = get_kind("grasps3d").run(RunContext(canon.id, cache, lambda f: None, {}), geometry,
                                    Grasps3DJobRequest(object_id=canon.id, caging_only=True).model_dump(mode="json"))
    assert only["grasps"] == [g for g in res["grasps"] if g["caged"]]
    near = Grasps3DJobRequest(object_id=canon.id, near=(0, 0, 0.2), radius=0.05, escapes=False)
    listed = get_kind("grasps3d").run(RunContext(canon.id, cache, lambda f: None, {}), geometry,
                                      near.model_dump(mode="json"))
    assert listed["grasps"] and all(g["caged"] is None for g in listed["grasps"])
    for g in listed["grasps"]:
        assert min(math.dist(g[f]["point"], (0, 0, 0.2)) for f in ("finger1", "finger2")) <= 0.05
