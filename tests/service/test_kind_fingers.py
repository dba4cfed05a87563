"""The ``placement2d`` and ``discs2d`` job kinds, called without Dask and over the API."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from pydantic import TypeAdapter

from schemas.fingers2d import Discs2DJobRequest, Discs2DResult, Placement2DJobRequest, Placement2DResult
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import RunContext, get_kind, kinds, load_kinds, request_union
from solver.errors import GraspError
from solver.planar.discs import cage_discs
from solver.planar.placement import cage_placement
from solver.polygon import normalize_polygon

from .conftest import A

U_SLOT = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]


@pytest.fixture(autouse=True)
def _all_kinds() -> None:
    load_kinds()


def _ctx(tmp_path: Path):
    canon = canonical_polygon(U_SLOT)
    events: dict = {}
    return RunContext(canon.id, LocalCache(tmp_path), lambda f: None, events), {"vertices": canon.vertices.tolist()}


def test_both_kinds_are_registered_and_discriminated() -> None:
    names = {k.name for k in kinds()}
    assert {"placement2d", "discs2d"} <= names
    ta = TypeAdapter(request_union())
    req = ta.validate_python({"kind": "placement2d", "object_id": "ob_1", "fingers": {"finger1": [1, 2], "finger2": [1, -1]}})
    assert isinstance(req, Placement2DJobRequest)
    req = ta.validate_python({"kind": "discs2d", "object_id": "ob_1", "finger_radius": 0.1,
                              "centres": {"finger1": [1, 2], "finger2": [1, -1]}})
    assert isinstance(req, Discs2DJobRequest)
    with pytest.raises(ValueError):
        ta.validate_python({"kind": "discs2d", "object_id": "ob_1", "finger_radius": 0.1})
    with pytest.raises(ValueError):
        ta.validate_python({"kind": "discs2d", "object_id": "ob_1", "finger_radius": 0,
                            "centres": {"finger1": [1, 2], "finger2": [1, -1]}})


def test_placement_runner_uses_the_cached_tree_and_matches_the_library(tmp_path: Path) -> None:
    ctx, geometry = _ctx(tmp_path)
    req = Placement2DJobRequest(object_id=ctx.object_id, fingers={"finger1": (1.5, 1.2), "finger2": (1.5, -0.1)})
    res = get_kind("placement2d").run(ctx, geometry, req.model_dump(mode="json"))
    Placement2DResult.model_validate(res)
    again = get_kind("placement2d").run(ctx, geometry, req.model_dump(mode="json"))
    assert ctx.events["cache_miss"] == ["merge_tree"] and ctx.events["cache_hit"] == ["merge_tree"]
    poly, _ = normalize_polygon(geometry["vertices"])
    direct = cage_placement(poly, (1.5, 1.2), (1.5, -0.1))
    assert res["caged"] is again["caged"] is direct.caged is True
    assert res["escape_opening"] == pytest.approx(direct.escape_opening) == pytest.approx(math.sqrt(2))
    assert res["stats"]["method"] == "merge_tree"


def test_disc_runner_by_contacts_and_by_centres(tmp_path: Path) -> None:
    ctx, geometry = _ctx(tmp_path)
    by_contact = Discs2DJobRequest(object_id=ctx.object_id, finger_radius=0.1,
                                   contacts={"finger1": (1.5, 1.0), "finger2": (1.5, 0.0)})
    by_centre = Discs2DJobRequest(object_id=ctx.object_id, finger_radius=0.1,
                                  centres={"finger1": (1.5, 1.1), "finger2": (1.5, -0.1)})
    exact = math.sqrt(2) * 1.1 + 0.1
    for req in (by_contact, by_centre):
        res = get_kind("discs2d").run(ctx, geometry, req.model_dump(mode="json"))
        Discs2DResult.model_validate(res)
        assert res["escape_opening"] - 1e-9 <= exact <= res["escape_opening_upper"] + 1e-9
    poly, _ = normalize_polygon(geometry["vertices"])
    assert cage_discs(poly, 0.1, (1.5, 1.1), (1.5, -0.1)).caged is True
    bad = Discs2DJobRequest(object_id=ctx.object_id, finger_radius=0.1, centres={"finger1": (1.5, 1.05), "finger2": (1.5, -0.1)})
    with pytest.raises(GraspError) as err:
        get_kind("discs2d").run(ctx, geometry, bad.model_dump(mode="json"))
    assert err.value.code == "finger_inside_object"


def test_disc_runner_caches_the_refinement_state_per_radius(tmp_path: Path) -> None:
    """The second request on the same object and radius reads the stored (refined) state; another radius misses."""
    from service.cache import loads_arrays
    from service.kinds_fingers import disc_trees_key

    ctx, geometry = _ctx(tmp_path)
    kind = get_kind("discs2d")

    def ask(r: float, c1: tuple, c2: tuple) -> dict:
        req = Discs2DJobRequest(object_id=ctx.object_id, finger_radius=r, centres={"finger1": c1, "finger2": c2})
        res = kind.run(ctx, geometry, req.model_dump(mode="json"))
        Discs2DResult.model_validate(res)
        return res

    first = ask(0.1, (1.5, 1.15), (1.5, -0.1))
    assert ctx.events == {"cache_miss": ["disc_trees"]}
    stored = loads_arrays(ctx.cache.get(disc_trees_key(ctx.object_id, 0.1)))
    assert int(stored["steps"].max()) > 32  # the refined state replaced the one built first
    second = ask(0.1, (1.5, 1.15), (1.5, -0.1))
    assert ctx.events == {"cache_miss": ["disc_trees"], "cache_hit": ["disc_trees"]}
    assert first["stats"]["method"] == second["stats"]["method"] == "merge_tree"
    assert second["stats"]["rounds"] == 1
    for field in ("caged", "escape_opening", "escape_opening_upper", "immobilizing_grasp", "first_contact"):
        assert second[field] == first[field], field
    exact = math.sqrt(2) * 1.1 + 0.1
    assert second["escape_opening"] - 1e-9 <= exact <= second["escape_opening_upper"] + 1e-9
    ask(0.2, (1.5, 1.25), (1.5, -0.2))
    assert ctx.events["cache_miss"] == ["disc_trees", "disc_trees"]
    assert disc_trees_key(ctx.object_id, 0.1) != disc_trees_key(ctx.object_id, 0.2)
    # An entry that does not load (another solver build's arrays) is a miss, rebuilt and overwritten.
    ctx.cache.put(disc_trees_key(ctx.object_id, 0.1), b"not an npz")
    assert ask(0.1, (1.5, 1.15), (1.5, -0.1))["escape_opening"] == first["escape_opening"]
    assert ctx.events["cache_miss"] == ["disc_trees"] * 3
    assert "steps" in loads_arrays(ctx.cache.get(disc_trees_key(ctx.object_id, 0.1)))
    # The states are derived from the object alone: dropping it drops them.
    ctx.cache.drop_object(ctx.object_id)
    assert ctx.cache.get(disc_trees_key(ctx.object_id, 0.1)) is None


def test_disc_runner_searches_when_the_approximations_are_too_large(tmp_path: Path, monkeypatch) -> None:
    import solver.planar.disc_trees as disc_trees
    from service.kinds_fingers import disc_trees_key

    monkeypatch.setattr(disc_trees, "MAX_TREE_VERTICES", 10)
    ctx, geometry = _ctx(tmp_path)
    req = Discs2DJobRequest(object_id=ctx.object_id, finger_radius=0.1, centres={"finger1": (1.5, 1.1), "finger2": (1.5, -0.1)})
    res = get_kind("discs2d").run(ctx, geometry, req.model_dump(mode="json"))
    Discs2DResult.model_validate(res)
    assert res["stats"]["method"] == "search" and "too large" in res["notes"][0]
    assert res["caged"] is True
    assert ctx.cache.get(disc_trees_key(ctx.object_id, 0.1)) is None


@pytest.mark.anyio
async def test_placement_and_disc_jobs_over_the_api(api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": U_SLOT}, headers=A)
    assert r.status_code in (200, 201), r.text
    oid = r.json()["id"]
    bodies = [
        {"kind": "placement2d", "object_id": oid, "fingers": {"finger1": [1.5, 1.2], "finger2": [1.5, -0.1]}},
        {"kind": "discs2d", "object_id": oid, "finger_radius": 0.1, "contacts": {"finger1": [1.5, 1.0], "finger2": [1.5, 0.0]}},
    ]
    for body in bodies:
        r = await api.client.post("/v1/jobs", json=body, headers=A)
        assert r.status_code == 202, r.text
        r = await api.client.get(f"{r.headers['location']}?wait=60", headers=A)
        job = r.json()
        assert job["status"] == "succeeded", job
        assert job["result"]["caged"] is True
    inside = {"kind": "placement2d", "object_id": oid, "fingers": {"finger1": [0.5, 0.5], "finger2": [1.5, -0.1]}}
    r = await api.client.post("/v1/jobs", json=inside, headers=A)
    r = await api.client.get(f"{r.headers['location']}?wait=60", headers=A)
    job = r.json()
    assert job["status"] == "failed" and job["problem"]["code"] == "finger_inside_object", job


@pytest.mark.anyio
async def test_second_disc_job_on_the_same_radius_is_a_cache_hit(api) -> None:
    """Two discs2d jobs on one object and radius (different requests, the same placement): one build, one hit."""
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": U_SLOT}, headers=A)
    oid = r.json()["id"]
    radius = 0.1234
    misses = api.metric("caging_cache_requests_total", what="disc_trees", result="miss", where="worker")
    hits = api.metric("caging_cache_requests_total", what="disc_trees", result="hit", where="worker")
    results = []
    for placement in ({"contacts": {"finger1": [1.5, 1.0], "finger2": [1.5, 0.0]}},
                      {"centres": {"finger1": [1.5, 1 + radius], "finger2": [1.5, -radius]}}):
        body = {"kind": "discs2d", "object_id": oid, "finger_radius": radius, **placement}
        r = await api.client.post("/v1/jobs", json=body, headers=A)
        assert r.status_code == 202, r.text
        job = (await api.client.get(f"{r.headers['location']}?wait=60", headers=A)).json()
        assert job["status"] == "succeeded", job
        results.append(job["result"])
    assert api.metric("caging_cache_requests_total", what="disc_trees", result="miss", where="worker") - misses == 1
    assert api.metric("caging_cache_requests_total", what="disc_trees", result="hit", where="worker") - hits == 1
    first, second = results
    assert first["stats"]["method"] == second["stats"]["method"] == "merge_tree"
    assert second["stats"]["rounds"] == 1
    assert second["escape_opening"] == pytest.approx(first["escape_opening"], abs=1e-12)
    assert second["escape_opening_upper"] == pytest.approx(first["escape_opening_upper"], abs=1e-12)
    exact = math.sqrt(2) * (1 + radius) + radius
    assert second["escape_opening"] - 1e-9 <= exact <= second["escape_opening_upper"] + 1e-9
