"""Every job kind's drawings over HTTP: ``render.svg?view=`` and ``render.glb``."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import pytest
import trimesh

from solver.spatial.synthetic import crater_bipyramid

from .conftest import A, Api
from .shapes import WAIST, WAIST_GRASP

NS = "{http://www.w3.org/2000/svg}"


async def _done(api: Api, body: dict) -> dict:
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code in (200, 202), r.text
    job = (await api.client.get(f"{r.headers['location']}?wait=30", headers=A)).json()
    assert job["status"] == "succeeded", job
    return job


async def _svg(api: Api, job_id: str, view: str | None = None) -> ET.Element:
    url = f"/v1/jobs/{job_id}/render.svg" + (f"?view={view}" if view else "")
    r = await api.client.get(url, headers=A)
    assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml"), r.text
    return ET.fromstring(r.text)


@pytest.mark.anyio
async def test_planar_views_and_refusals(api: Api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": WAIST}, headers=A)
    oid = r.json()["id"]
    job = await _done(api, {"kind": "cage2d", "object_id": oid, "grasp": WAIST_GRASP, "options": {"method": "search"}})
    plane = await _svg(api, job["id"])
    assert len(plane.findall(f".//{NS}polygon")) == 1
    contact = await _svg(api, job["id"], "contact_space")
    titles = [t.text or "" for t in contact.iter(f"{NS}title")]
    assert any("caging set: opening below" in t for t in titles)
    assert any(t.startswith("closed list:") for t in titles)
    r = await api.client.get(f"/v1/jobs/{job['id']}/render.svg?view=bogus", headers=A)
    assert r.status_code == 422 and r.json()["code"] == "unknown_view" and "contact_space" in r.json()["detail"]
    r = await api.client.get(f"/v1/jobs/{job['id']}/render.glb", headers=A)
    assert r.status_code == 404 and r.json()["code"] == "no_rendering"
    listing = await _done(api, {"kind": "grasps2d", "object_id": oid})
    torus = await _svg(api, listing["id"], "contact_space")
    assert sum((t.text or "").startswith("grasp ") for t in torus.iter(f"{NS}title")) == len(listing["result"]["grasps"])


@pytest.mark.anyio
async def test_mesh_scene_and_projection(api: Api) -> None:
    mesh = crater_bipyramid(7, 9, 1.0, 2.0, 1.0, 2.0, (0.0, 0.13, 0.37))
    r = await api.client.post("/v1/objects", json={"type": "mesh", "vertices": mesh.vertices.tolist(), "faces": mesh.faces.tolist()},
                              headers=A)
    oid = r.json()["id"]
    grasp = {"finger1": {"point": [0.05, 0.02, 1.1]}, "finger2": {"point": [0.0, -0.03, -1.1]}, "snap_tolerance": 0.2}
    job = await _done(api, {"kind": "cage3d", "object_id": oid, "grasp": grasp})
    proj = await _svg(api, job["id"])
    assert [t.text for t in proj.iter(f"{NS}title")].count("grasp") == 2
    r = await api.client.get(f"/v1/jobs/{job['id']}/render.glb", headers=A)
    assert r.status_code == 200 and r.headers["content-type"] == "model/gltf-binary"
    scene = trimesh.load(io.BytesIO(r.content), file_type="glb")
    assert {"object", "grasp_finger1", "grasp_finger2", "escape_finger1"} <= set(scene.geometry)
    assert len(scene.geometry["object"].faces) == len(mesh.faces)


@pytest.mark.anyio
async def test_robust3_regions(api: Api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": [[0, 0], [4, 0], [2, 3]]}, headers=A)
    job = await _done(api, {"kind": "robust3", "object_id": r.json()["id"], "triads": [[0, 1, 2]], "grid": {"resolution": 16}})
    root = await _svg(api, job["id"], "regions")
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert sum(t.startswith("bounding line b") for t in titles) == 3
    assert any(t.startswith("H at sigma3") for t in titles) == (job["result"]["h"]["samples_inside"] > 0)


def test_a_kind_not_listed_offers_its_own_drawing(monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    import service.render as render

    own = lambda geometry, request, result: "<svg/>"  # noqa: E731
    monkeypatch.setattr(render, "get_kind", lambda name: SimpleNamespace(render=own if name == "drawn" else None))
    assert render.svg_views("drawn") == {"default": own}
    assert render.svg_views("undrawn") == {}
    assert list(render.svg_views("cage2d")) == ["plane", "contact_space"]


@pytest.mark.anyio
async def test_fingers_anywhere_and_disc_drawings(api: Api) -> None:
    u = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
    oid = (await api.client.post("/v1/objects", json={"type": "polygon", "vertices": u}, headers=A)).json()["id"]
    free = await _done(api, {"kind": "placement2d", "object_id": oid, "fingers": {"finger1": [1.5, 2.0], "finger2": [1.5, -0.5]}})
    titles = [t.text or "" for t in (await _svg(api, free["id"])).iter(f"{NS}title")]
    assert any(t.startswith("start, opening 2.5") for t in titles)
    assert any(t.startswith("immobilizing grasp") for t in titles) == (free["result"]["immobilizing_grasp"] is not None)
    discs = await _done(api, {"kind": "discs2d", "object_id": oid, "finger_radius": 0.1,
                              "contacts": {"finger1": [1.5, 1.0], "finger2": [1.5, 0.0]}})
    root = await _svg(api, discs["id"])
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert "object grown by the disc radius" in titles
    assert sum(t.startswith("start disc") for t in titles) == 2
