"""The ``cage3d`` job over the ASGI app with a real embedded Dask worker.

The mesh is the closed-form case with nothing parallel (a twisted double
pyramid with a crater at each end, see
``tests/solver/spatial/test_closed_form_crater.py``), so the service's answer
is checked against a formula, and the mesh's tunnel table is built on the
first job and served from the cache on the second.
"""

from __future__ import annotations

import math

import pytest

from solver.spatial.synthetic import crater_bipyramid

from .conftest import A, Api

pytestmark = pytest.mark.anyio

N, R, ZR, ZA = 7, 1.0, 2.0, 1.0
SIGMA_0 = 2 * ZA
SIGMA_ESC = math.sqrt((R * math.cos(math.pi / N)) ** 2 + (ZR + ZA) ** 2)


def _grasp(p1: tuple, p2: tuple) -> dict:
    """Points on the two crater walls, snapped onto the surface."""
    return {"finger1": {"point": list(p1)}, "finger2": {"point": list(p2)}, "snap_tolerance": 0.2}


async def _job(api: Api, body: dict) -> dict:
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code in (200, 202), r.text
    done = await api.client.get(f"{r.headers['location']}?wait=30", headers=A)
    job = done.json()
    assert job["status"] == "succeeded", job
    return job["result"]


async def test_cage3d_job_matches_the_closed_form_and_caches_the_tunnel_table(api: Api) -> None:
    mesh = crater_bipyramid(N, 9, R, ZR, ZA, 2.0, (0.0, 0.13, 0.37))
    r = await api.client.post("/v1/objects", json={"type": "mesh", "vertices": mesh.vertices.tolist(),
                                                    "faces": mesh.faces.tolist()}, headers=A)
    assert r.status_code in (200, 201), r.text
    oid = r.json()["id"]
    quantum = r.json()["report"]["quantum"]
    misses = api.metric("caging_cache_requests_total", what="tunnels3d", result="miss", where="worker")
    hits = api.metric("caging_cache_requests_total", what="tunnels3d", result="hit", where="worker")
    first = await _job(api, {"kind": "cage3d", "object_id": oid, "grasp": _grasp((0.05, 0.02, 1.1), (0.0, -0.03, -1.1))})
    assert first["caged"] and first["stats"]["tunnels"] == "complete"
    # The hashing grid moves vertices by at most half a quantum.
    assert first["immobilizing_grasp"]["opening"] == pytest.approx(SIGMA_0, abs=8 * quantum)
    assert first["escape_opening"] == pytest.approx(SIGMA_ESC, abs=8 * quantum)
    assert api.metric("caging_cache_requests_total", what="tunnels3d", result="miss", where="worker") - misses == 1
    second = await _job(api, {"kind": "cage3d", "object_id": oid, "options": {"trace": False},
                              "grasp": _grasp((0.1, 0.05, 1.1), (-0.05, 0.0, -1.1))})
    assert api.metric("caging_cache_requests_total", what="tunnels3d", result="hit", where="worker") - hits == 1
    assert second["stats"]["tunnels"] == "complete"
    assert second["escape_opening"] == pytest.approx(first["escape_opening"], rel=1e-12)
    forward = await _job(api, {"kind": "cage3d", "object_id": oid, "options": {"complete_tunnels": False},
                               "grasp": {"finger1": {"point": [0.0, 0.0, ZA]}, "finger2": {"point": [0.0, 0.0, -ZA]}}})
    assert forward["stats"]["tunnels"] == "forward"
    assert forward["escape_opening"] == pytest.approx(first["escape_opening"], rel=1e-12)
