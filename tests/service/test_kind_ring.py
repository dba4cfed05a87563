"""The ``ring2d`` and ``ringgrasps2d`` job kinds (finger 1 in a hole, finger 2 outside) against the library."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from schemas.ring2d import Ring2DJobRequest, Ring2DResult, RingGrasps2DJobRequest, RingGrasps2DResult
from service.cache import LocalCache
from service.hashing import canonical_polygon
from service.kinds import RunContext, get_kind, load_kinds
from solver.planar.ring import build_ring_tree, ring_cage

from .conftest import A

SQUARE_RING = ([[0, 0], [6, 0], [6, 6], [0, 6]], [[[2, 2], [4, 2], [4, 4], [2, 4]]])
"""A square ring with walls 2 thick: finger 1 waits in an inner corner while finger 2 goes round the
outer corner, so the object turns at 2 sqrt 2 (tests/solver/planar/test_ring.py derives it for walls 1 thick)."""
GRASP = {"finger1": {"point": [3, 4]}, "finger2": {"point": [3, 6]}}
BODY = {"object": {"type": "polygon", "vertices": SQUARE_RING[0], "holes": SQUARE_RING[1]}, "hole": 0}


@pytest.fixture(autouse=True)
def _all_kinds() -> None:
    load_kinds()


def test_ring_runners_match_the_library_on_the_canonical_object(tmp_path: Path) -> None:
    # Sent from another start vertex and the other way round: the canonical object is the same.
    outer = SQUARE_RING[0][2:] + SQUARE_RING[0][:2]
    canon = canonical_polygon(outer[::-1], [SQUARE_RING[1][0][::-1]])
    geometry = {"vertices": canon.vertices.tolist(), "holes": [h.tolist() for h in canon.holes]}
    ctx = RunContext(canon.id, LocalCache(tmp_path), lambda f: None, {})
    req = Ring2DJobRequest(object_id=canon.id, hole=0, grasp=GRASP).model_dump(mode="json")
    res = get_kind("ring2d").run(ctx, geometry, req)
    Ring2DResult.model_validate(res)
    direct = ring_cage(build_ring_tree(*SQUARE_RING, 0), GRASP).to_dict()
    assert res["rotation_opening"] == pytest.approx(direct["rotation_opening"], abs=1e-12)
    assert res["rotation_opening"] == pytest.approx(2.0 * math.sqrt(2.0))
    assert res["caged"] and res["immobilizing_grasp"]["opening"] == pytest.approx(2.0)
    listing = get_kind("ringgrasps2d").run(ctx, geometry, RingGrasps2DJobRequest(object_id=canon.id, hole=0).model_dump())
    RingGrasps2DResult.model_validate(listing)
    assert len(listing["grasps"]) == len(build_ring_tree(*SQUARE_RING, 0).immobilizing_grasps()) > 0
    assert all(g["rotation_opening"] > g["opening"] for g in listing["grasps"])


async def test_ring_job_over_the_api(api) -> None:
    r = await api.client.post("/v1/jobs", json={"kind": "ring2d", "grasp": GRASP} | BODY, headers=A)
    assert r.status_code == 202, r.text
    job = (await api.client.get(f"{r.headers['location']}?wait=30", headers=A)).json()
    assert job["status"] == "succeeded", job
    assert job["result"]["rotation_opening"] == pytest.approx(2.0 * math.sqrt(2.0))
    drawing = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert drawing.status_code == 200 and drawing.headers["content-type"].startswith("image/svg+xml")
    listing = await api.client.post("/v1/jobs", json={"kind": "ringgrasps2d"} | BODY, headers=A)
    done = (await api.client.get(f"{listing.headers['location']}?wait=30", headers=A)).json()
    assert done["status"] == "succeeded" and done["result"]["grasps"], done


async def test_ring_refusals_are_problems(api) -> None:
    missing = await api.client.post("/v1/jobs", json={"kind": "ring2d", "grasp": GRASP} | BODY | {"hole": 3}, headers=A)
    assert missing.status_code == 422 and missing.headers["content-type"].startswith("application/problem+json")
    assert missing.json()["type"].endswith("bad_hole"), missing.json()
    numbering = await api.client.post(
        "/v1/jobs", json={"kind": "ringgrasps2d", "numbering": "input"} | BODY, headers=A
    )
    assert numbering.status_code == 422 and "numbering_unsupported" in numbering.text
    no_hole = await api.client.post("/v1/jobs", json={"kind": "ringgrasps2d", "object": BODY["object"]}, headers=A)
    assert no_hole.status_code == 422
    off = await api.client.post(
        "/v1/jobs",
        json={"kind": "ring2d", "grasp": {"finger1": {"point": [3, 3]}, "finger2": GRASP["finger2"]}} | BODY,
        headers=A,
    )
    assert off.status_code == 202, off.text
    failed = (await api.client.get(f"{off.headers['location']}?wait=30", headers=A)).json()
    assert failed["status"] == "failed" and failed["problem"]["code"] == "grasp_off_boundary", failed


async def test_ring_placement_job_over_the_api(api) -> None:
    """Fingers anywhere, finger 1 in the hole: the library's answer (checked against the grid in
    tests/solver/planar/test_ring_placement.py), and the wrong sides refused at submit."""
    from schemas.ring2d import RingPlacement2DResult
    from solver.planar.ring_placement import cage_ring_placement

    fingers = {"finger1": [3.0, 3.8], "finger2": [3.0, 6.3]}
    r = await api.client.post("/v1/jobs", json={"kind": "ringplacement2d", "fingers": fingers} | BODY, headers=A)
    assert r.status_code == 202, r.text
    job = (await api.client.get(f"{r.headers['location']}?wait=30", headers=A)).json()
    assert job["status"] == "succeeded", job
    got = RingPlacement2DResult.model_validate(job["result"])
    direct = cage_ring_placement(build_ring_tree(*SQUARE_RING, 0), fingers["finger1"], fingers["finger2"])
    assert got.caged is direct["caged"] is True and got.opening == pytest.approx(2.5)
    assert got.rotation_opening == pytest.approx(direct["rotation_opening"], abs=1e-12)
    assert got.rotation_opening == pytest.approx(2.0 * math.sqrt(2.0))
    assert got.first_contact.ring == "hole" and got.immobilizing_grasp is not None
    wrong = [
        ({"finger1": [1.0, 1.0], "finger2": [3.0, 6.3]}, "finger_outside_hole"),
        ({"finger1": [3.0, 3.8], "finger2": [3.0, 5.0]}, "finger_inside_object"),
    ]
    for bad, code in wrong:
        refused = await api.client.post("/v1/jobs", json={"kind": "ringplacement2d", "fingers": bad} | BODY, headers=A)
        assert refused.status_code == 422 and refused.json()["code"] == code, refused.text
