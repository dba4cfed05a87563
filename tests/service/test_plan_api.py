"""``plan2d`` over HTTP on inline point clouds and on meshes (issue 11): outline and eps computed by the service.

References: the library pipeline run directly on the same input (`solver.scan`, `solver.plan`), the
U slot's exact grasp window [1, sqrt 2], and the ``grasps3d`` kind's own listing.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

from schemas.cage3d import Grasps3DResult
from schemas.plan2d import MAX_CLOUD_POINTS, Plan2DResult
from solver.plan.ranking import plan2d
from solver.readers2d import from_vertices
from solver.scan.clouds import points_from_array
from solver.scan.outline import outline_from_points
from solver.spatial.synthetic import dimpled_slab

from .conftest import A

pytestmark = pytest.mark.anyio

U_SLOT = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]


def u_cloud(step: float = 0.05, z: bool = False) -> list[list[float]]:
    """Grid points of the solid U slot and points along its boundary (a dense 2D or flat 3D cloud)."""
    import shapely

    u = shapely.Polygon(U_SLOT)
    gx, gy = np.meshgrid(np.arange(0, 3 + step / 2, step), np.arange(0, 3 + step / 2, step))
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    grid = grid[shapely.contains_xy(u.buffer(1e-9), grid[:, 0], grid[:, 1])]
    ring = shapely.get_coordinates(shapely.segmentize(u.exterior, step / 2))
    pts = np.unique(np.round(np.vstack([grid, ring]), 9), axis=0)
    if z:
        pts = np.column_stack([pts, np.full(len(pts), 0.25)])
    return pts.tolist()


async def _job(api, body: dict) -> dict:
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code in (200, 202), r.text
    job = (await api.client.get(f"{r.headers['location']}?wait=120", headers=A)).json()
    return job


async def test_an_inline_cloud_is_outlined_by_the_service_and_planned(api) -> None:
    points = u_cloud()
    job = await _job(api, {"kind": "plan2d", "cloud": {"points": points, "plane": "xy"}, "samples": 20})
    assert job["status"] == "succeeded", job
    res = Plan2DResult.model_validate(job["result"])
    direct = outline_from_points(points_from_array(points), plane="xy")
    assert res.outline is not None and res.outline.method == "concave_hull"
    assert res.outline.eps == pytest.approx(direct.eps) and res.outline.eps_kind == "estimate"
    assert res.eps == res.outline.eps and res.outline.geojson["type"] == "Polygon"
    # The slot's grasp (fingers on the inner walls, opening 1, escape at sqrt 2) within the outline's eps.
    best = min(res.grasps, key=lambda g: abs(g.opening_window[0] - 1.0))
    assert abs(best.opening_window[0] - 1.0) <= 2 * res.outline.eps
    assert abs(best.opening_window[1] - math.sqrt(2)) <= 2 * res.outline.eps
    assert best.caging_sets[0].check is not None and best.caging_sets[0].check.kind == "sampled"
    # The stored request keeps the digest, not the points; the job's object is the registered outline.
    stored = job["request"]["cloud"]
    assert stored["points"] is None and stored["count"] == len(points) and len(stored["sha256"]) == 64
    obj = (await api.client.get(f"/v1/objects/{job['object_id']}", headers=A)).json()
    assert obj["kind"] == "polygon"
    svg = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert svg.status_code == 200 and "<svg" in svg.text


async def test_the_job_identity_covers_the_points_and_the_options(api) -> None:
    points = u_cloud(0.1)
    body = {"kind": "plan2d", "cloud": {"points": points, "plane": "xy"}}
    first = await api.client.post("/v1/jobs", json=body, headers=A)
    again = await api.client.post("/v1/jobs", json=body, headers=A)
    assert again.status_code == 200 and again.json()["id"] == first.json()["id"]
    moved = [list(p) for p in points]
    moved[5][0] += 1e-9  # inside the outline: the outline is the same, the input is not
    other = await api.client.post("/v1/jobs", json={**body, "cloud": {"points": moved, "plane": "xy"}}, headers=A)
    assert other.json()["id"] != first.json()["id"]
    noisier = await api.client.post("/v1/jobs", json={**body, "cloud": {"points": points, "plane": "xy",
                                                                        "noise": 0.01}}, headers=A)
    assert noisier.json()["id"] != first.json()["id"]


async def test_a_3d_cloud_with_a_normal_and_a_conditional_eps(api) -> None:
    points = u_cloud(0.05, z=True)
    cloud = {"points": points, "plane": [0, 0, 1], "density": 0.05, "feature": 0.9}
    job = await _job(api, {"kind": "plan2d", "cloud": cloud, "top": 2})
    assert job["status"] == "succeeded", job
    outline = job["result"]["outline"]
    direct = outline_from_points(np.asarray(points, float), plane=[0, 0, 1], density=0.05, feature=0.9)
    assert outline["eps_kind"] == direct.eps_kind == "conditional"
    assert outline["eps"] == pytest.approx(direct.eps) and outline["assumptions"]


async def test_a_mesh_section_and_its_3d_grasps_over_the_api(api) -> None:
    slab = dimpled_slab(6.0, 1.0, 0.3, 1.0)
    obj = {"type": "mesh", "vertices": slab.vertices.tolist(), "faces": slab.faces.tolist()}
    job = await _job(api, {"kind": "plan2d", "object": obj, "mesh": {"outline": "section", "height": 0.5},
                           "grasps3d": True, "top": 1})
    assert job["status"] == "succeeded", job
    res = Plan2DResult.model_validate(job["result"])
    assert res.outline is not None and res.outline.method == "section" and res.outline.eps_kind == "proven"
    # The section of the slab's middle is its 6 x 6 square (a convex outline: no planar cage).
    assert res.outline.area == pytest.approx(36.0, rel=1e-6) and res.grasps == []
    listing = (await _job(api, {"kind": "grasps3d", "object_id": job["object_id"], "caging_only": True}))["result"]
    assert res.grasps3d is not None
    assert res.grasps3d.grasps == Grasps3DResult.model_validate(listing).grasps
    apex = [g for g in listing["grasps"] if abs(g["opening"] - 0.4) < 1e-3]
    assert apex and abs(apex[0]["escape_opening"] - 1.0) < 1e-3
    svg = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert svg.status_code == 200


async def test_a_registered_mesh_silhouette_by_object_id(api) -> None:
    box = trimesh.creation.box((3, 3, 1))
    slot = trimesh.creation.box((1, 2.2, 2))
    slot.apply_translation((0, 0.5, 0))
    mesh = box.difference(slot)  # a U slot, 1 thick
    reg = await api.client.post("/v1/objects", json={"type": "mesh", "vertices": mesh.vertices.tolist(),
                                                     "faces": mesh.faces.tolist()}, headers=A)
    assert reg.status_code in (200, 201), reg.text
    job = await _job(api, {"kind": "plan2d", "object_id": reg.json()["id"], "mesh": {"outline": "silhouette"}})
    assert job["status"] == "succeeded", job
    res = job["result"]
    assert res["outline"]["method"] == "silhouette" and res["outline"]["eps_kind"] == "proven"
    # The same U as an exact polygon, planned by the library: the same grasps, to the mesh's hashing grid.
    exact = [(-1.5, -1.5), (1.5, -1.5), (1.5, 1.5), (0.5, 1.5), (0.5, -0.6), (-0.5, -0.6), (-0.5, 1.5), (-1.5, 1.5)]
    reference = plan2d(from_vertices(exact)[0], top=0)
    got = sorted(g["opening_window"] for g in res["grasps"])
    want = sorted(g["opening_window"] for g in reference["grasps"])
    assert len(got) == len(want) and np.allclose(got, want, atol=1e-3), (got, want)


@pytest.mark.parametrize(
    ("cloud", "code"),
    [
        ({"points": [[0, 0], [1, 1]]}, "too_few_points"),
        ({"points": [[0, 0], [0, 0], [0, 0], [1, 1]]}, "too_few_points"),
        ({"points": [[0, 0], [1, 0], [0, 1, 2]]}, "bad_coordinates"),
        ({"points": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "plane": [0, 0, 0]}, "bad_plane"),
        ({"points": [[0, 0], [1, 0], [2, 0], [3, 0]], "plane": "xy"}, "zero_area"),
        ({"points": [[0, 0], [1, 0], [0, 1]], "sha256": "0" * 64}, "invalid_request"),
    ],
)
async def test_bad_clouds_are_4xx_problems_naming_the_field(api, cloud, code) -> None:
    r = await api.client.post("/v1/jobs", json={"kind": "plan2d", "cloud": cloud}, headers=A)
    assert r.status_code == 422, r.text
    body = r.json()
    assert body["code"] == code and "cloud" in json.dumps(body.get("location")), body


async def test_schema_refusals_name_the_field(api) -> None:
    cases = [
        {"kind": "plan2d", "cloud": {"points": [[0, 0, 0, 0]] * 3}},
        {"kind": "plan2d", "cloud": {"points": [[0, 0], [1, 0], [0, 1]]}, "object": {"type": "polygon",
                                                                                       "vertices": U_SLOT}},
        {"kind": "plan2d", "cloud": {"points": [[0, 0], [1, 0], [0, 1]], "ratio": 2}},
        {"kind": "plan2d", "object": {"type": "polygon", "vertices": U_SLOT}, "mesh": {"outline": "section"}},
    ]
    for body in cases:
        r = await api.client.post("/v1/jobs", json=body, headers=A)
        assert r.status_code == 422 and r.json()["code"] == "invalid_request", (body, r.text)
    nan = '{"kind": "plan2d", "cloud": {"points": [[0, 0], [1, NaN], [0, 1]]}}'
    r = await api.client.post("/v1/jobs", content=nan, headers={**A, "Content-Type": "application/json"})
    assert r.status_code in (400, 422) and r.json()["code"] in ("invalid_request", "malformed_body"), r.text
    wrong = await api.client.post("/v1/jobs", json={"kind": "plan2d", "object": {"type": "polygon", "vertices": U_SLOT},
                                                    "grasps3d": True}, headers=A)
    assert wrong.status_code == 422 and wrong.json()["code"] == "wrong_object_kind"


async def test_size_limits(api) -> None:
    too_many = {"kind": "plan2d", "cloud": {"points": [[0, 0]] * (MAX_CLOUD_POINTS + 1)}}
    r = await api.client.post("/v1/jobs", json=too_many, headers=A)
    assert r.status_code in (413, 422), r.status_code
    body = r.json()
    assert body["code"] in ("invalid_request", "body_too_large")
    if r.status_code == 422:
        assert "points" in json.dumps(body), body
    slab = dimpled_slab(6.0, 1.0, 0.3, 1.0)
    big = {"type": "mesh", "vertices": slab.vertices.tolist(), "faces": slab.faces.tolist() * 2000}
    r = await api.client.post("/v1/jobs", json={"kind": "plan2d", "object": big}, headers=A)
    assert r.status_code in (413, 422) and r.json()["code"] in ("face_limit", "body_too_large"), r.text


async def test_a_section_that_misses_the_mesh_fails_the_job_with_its_code(api) -> None:
    slab = dimpled_slab(6.0, 1.0, 0.3, 1.0)
    obj = {"type": "mesh", "vertices": slab.vertices.tolist(), "faces": slab.faces.tolist()}
    job = await _job(api, {"kind": "plan2d", "object": obj, "mesh": {"outline": "section", "height": 50}})
    assert job["status"] == "failed" and job["problem"]["code"] == "empty_section"
    assert job["problem"]["status"] == 422
