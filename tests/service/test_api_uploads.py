"""Uploads of every outline format, told by name or content; broken drawings are 4xx, not 500."""

from __future__ import annotations

import json

import pytest

from .conftest import A, Api
from .shapes import WAIST

pytestmark = pytest.mark.anyio

RING = [*WAIST, WAIST[0]]
GEOJSON = json.dumps({"type": "Polygon", "coordinates": [RING]}).encode()
WKT = ("POLYGON ((" + ", ".join(f"{x} {y}" for x, y in RING) + "))").encode()
EMPTY_DXF = b"  0\nSECTION\n  2\nENTITIES\n  0\nENDSEC\n  0\nEOF\n"


async def _upload(api: Api, name: str, data: bytes, **form: str):
    return await api.client.post("/v1/objects", files={"file": (name, data)}, data=form or None, headers=A)


async def test_every_text_format_and_a_sniffed_name_give_the_vertex_list_id(api: Api) -> None:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": WAIST}, headers=A)
    expected = r.json()["id"]
    for name, data in [("waist.geojson", GEOJSON), ("waist.json", json.dumps(WAIST).encode()), ("waist.wkt", WKT),
                       ("waist", GEOJSON), ("waist.txt", WKT), ("blob.bin", json.dumps(WAIST).encode())]:
        r = await _upload(api, name, data)
        assert r.status_code in (200, 201), (name, r.text)
        assert r.json()["id"] == expected, name


async def test_a_dxf_without_entities_is_a_422_problem(api: Api) -> None:
    r = await _upload(api, "empty.dxf", EMPTY_DXF)
    assert r.status_code == 422, r.text
    body = r.json()
    assert body["code"] == "no_closed_outline" and body["request_id"]
    assert r.headers["content-type"].startswith("application/problem+json")


async def test_an_unknown_format_is_415_naming_what_is_read(api: Api) -> None:
    r = await _upload(api, "mystery", b"\x00\x01\x02 not a drawing")
    assert r.status_code == 415, r.text
    assert r.json()["code"] == "unsupported_format" and "geojson" in r.json()["detail"]


async def test_a_declared_format_overrides_the_name(api: Api) -> None:
    r = await _upload(api, "waist.dxf", WKT, format="wkt")
    assert r.status_code in (200, 201), r.text


async def test_an_unexpected_error_is_a_500_problem_with_the_request_id(api: Api) -> None:
    import httpx

    def boom() -> None:
        raise RuntimeError("a bug")

    api.app.add_api_route("/__boom", boom)
    transport = httpx.ASGITransport(app=api.app, raise_app_exceptions=False)
    async with httpx.AsyncClient(transport=transport, base_url="http://testserver") as client:
        r = await client.get("/__boom", headers={**A, "X-Request-ID": "req-12345"})
    assert r.status_code == 500
    assert r.json()["code"] == "internal_error" and r.json()["request_id"] == "req-12345"
    assert r.headers["x-request-id"] == "req-12345" and "a bug" not in r.text
