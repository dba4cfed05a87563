"""What the schema promises about input types, methods and errors, on the running service.

Findings of the schemathesis runs, each pinned by a direct request:

* A field the schema types as boolean, number or integer must not accept a value of another
  JSON type (``"tunnels": 0``, ``"vertices": [["0", "0"], ...]``, ``"vertex": "3"``): the
  generated clients and the published schema say it is invalid, so the service must answer
  422, not silently coerce it (pydantic's lax mode does). (``1.0`` for an integer is valid
  JSON Schema, so it is not among the cases.)
* A 405 must list in ``Allow`` every method the path supports (RFC 9110, section 15.5.6),
  not only the methods of the first route that matched the path.
* A job naming an object the tenant does not have gets a status the schema documents for
  ``POST /v1/jobs`` and ``POST /v1/cage2d`` (it answered an undocumented 404).
* A body that is not JSON at all gets a documented status (it answered an undocumented 400).
* Finite but huge coordinates (their span overflows to infinity) are bad input: a 422
  problem, never a 500 (found by the slow run: the error's location held ``inf``, which the
  problem body could not encode).
"""

from __future__ import annotations

from typing import Any

import httpx
import pytest

from bench.servers import IBEAM, IBEAM_GRASP, LiveService


def _job(**changes: Any) -> dict[str, Any]:
    body: dict[str, Any] = {"kind": "cage2d", "object": {"type": "polygon", "vertices": IBEAM}, "grasp": IBEAM_GRASP}
    body.update(changes)
    return body


COERCIBLE = {
    "boolean given as 0": _job(options={"tunnels": 0}),
    "boolean given as a string": _job(options={"tunnels": "true"}),
    "numbers given as strings": _job(object={"type": "polygon", "vertices": [[str(x), str(y)] for x, y in IBEAM]}),
    "integer given as a string": _job(grasp={"finger1": {"vertex": "3"}, "finger2": {"vertex": 7}}),
}


@pytest.mark.parametrize("case", sorted(COERCIBLE))
def test_values_of_the_wrong_json_type_are_rejected(live: LiveService, case: str) -> None:
    resp = httpx.post(f"{live.base_url}/v1/jobs", json=COERCIBLE[case], headers=live.headers, timeout=30)
    assert resp.status_code == 422, f"{case}: HTTP {resp.status_code} {resp.text[:200]}"
    assert resp.headers["content-type"].startswith("application/problem+json")


@pytest.mark.parametrize(
    ("method", "path", "supported"),
    [
        ("OPTIONS", "/v1/jobs", {"GET", "POST"}),
        ("PUT", "/v1/jobs", {"GET", "POST"}),
        ("PATCH", "/v1/jobs/jb_0", {"GET", "DELETE"}),
    ],
)
def test_405_allow_lists_every_method_of_the_path(live: LiveService, method: str, path: str, supported: set[str]) -> None:
    resp = httpx.request(method, f"{live.base_url}{path}", headers=live.headers, timeout=30)
    assert resp.status_code == 405
    allowed = {m.strip() for m in resp.headers.get("allow", "").split(",") if m.strip()}
    assert supported <= allowed, f"{method} {path}: Allow: {resp.headers.get('allow')!r}, the path supports {sorted(supported)}"


@pytest.mark.parametrize(
    "vertices",
    [
        [[0, 0], [1e308, 0], [1e308, 1e308], [0, 1e308]],
        [[-1.7976931348623157e308, 0], [1.7976931348623157e308, 0], [0, 1]],
    ],
    ids=["span-overflows", "opposite-extremes"],
)
def test_huge_finite_coordinates_get_a_problem_not_a_500(live: LiveService, vertices: list[list[float]]) -> None:
    resp = httpx.post(f"{live.base_url}/v1/objects", json={"type": "polygon", "vertices": vertices},
                      headers=live.headers, timeout=30)
    assert resp.status_code < 500, f"HTTP {resp.status_code} {resp.text[:200]}"
    assert resp.status_code in (200, 201, 422), resp.text[:200]
    if resp.status_code == 422:
        assert resp.headers["content-type"].startswith("application/problem+json")
        assert resp.json()["code"]


@pytest.mark.parametrize(("path", "operation_id"), [("/v1/jobs", "jobs-create"), ("/v1/cage2d", "cage2d-solve")])
def test_unknown_object_id_gets_a_documented_status(live: LiveService, path: str, operation_id: str) -> None:
    schema = httpx.get(f"{live.base_url}/openapi.json", timeout=30).json()
    documented = next(op["responses"] for item in schema["paths"].values() for op in item.values()
                      if isinstance(op, dict) and op.get("operationId") == operation_id)
    body = {"kind": "cage2d", "object_id": "ob_" + "0" * 40, "grasp": IBEAM_GRASP}
    resp = httpx.post(f"{live.base_url}{path}", json=body, headers=live.headers, timeout=30)
    assert 400 <= resp.status_code < 500, resp.text[:200]
    assert str(resp.status_code) in documented, f"{operation_id} answered {resp.status_code}, documents {sorted(documented)}"
    assert resp.headers["content-type"].startswith("application/problem+json")


@pytest.mark.parametrize("body", [b'{"kind": "cage2d", "object_id": ', b"\xff,h\xfeZ/K\xfd8"], ids=["truncated", "not-utf8"])
@pytest.mark.parametrize(("path", "operation_id"), [("/v1/jobs", "jobs-create"), ("/v1/objects", "objects-create")])
def test_malformed_json_gets_a_documented_status(live: LiveService, path: str, operation_id: str, body: bytes) -> None:
    schema = httpx.get(f"{live.base_url}/openapi.json", timeout=30).json()
    documented = next(op["responses"] for item in schema["paths"].values() for op in item.values()
                      if isinstance(op, dict) and op.get("operationId") == operation_id)
    resp = httpx.post(f"{live.base_url}{path}", content=body,
                      headers={**live.headers, "content-type": "application/json"}, timeout=30)
    assert 400 <= resp.status_code < 500, resp.text[:200]
    assert str(resp.status_code) in documented, f"{operation_id} answered {resp.status_code}, documents {sorted(documented)}"
    assert resp.headers["content-type"].startswith("application/problem+json")
