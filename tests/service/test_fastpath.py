"""The cached ``POST /v1/cage2d`` fast path answers what the route answers, and nothing else.

The route behind the fast path is swapped for a recorder in most tests: a request the fast
path answers never reaches it, and one it does not answer reaches it with the body intact.
The answers themselves are compared with the route's own (a ``+json`` content type, which
FastAPI reads as JSON and the fast path leaves alone).
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from typing import Any

import pytest

from service.auth import RateLimiter
from service.fastpath import Cage2DFastPath

from .conftest import A, Api, B
from .shapes import unique_waist

pytestmark = pytest.mark.anyio

ROUTE_ONLY = {"content-type": "application/vnd.caging+json"}
"""A content type the route decodes as JSON and the fast path never takes."""
RECORDED = 299


@pytest.fixture(autouse=True)
def object_records_stay_fresh(monkeypatch: pytest.MonkeyPatch) -> None:
    """The API trusts its in-memory object record for MEMORY_TTL_S (1 s), then reads the store
    again through the route. A slow test machine would let that second pass between two
    requests and send a cacheable one to the route; these tests are about the fast path."""
    monkeypatch.setattr("service.objects.MEMORY_TTL_S", 600.0)


def fast_path(api: Api) -> Cage2DFastPath:
    node = api.app.middleware_stack
    while not isinstance(node, Cage2DFastPath):
        node = node.app
    return node


@contextlib.contextmanager
def recording_route(api: Api) -> Iterator[list[tuple[str, bytes]]]:
    """Replace what lies behind the fast path by a recorder of (method, body) that answers 299."""
    fp = fast_path(api)
    seen: list[tuple[str, bytes]] = []
    inner = fp.app

    async def record(scope: dict[str, Any], receive: Any, send: Any) -> None:
        body, more = b"", True
        while more:
            message = await receive()
            body += message.get("body", b"")
            more = message.get("more_body", False)
        seen.append((scope["method"], body))
        await send({"type": "http.response.start", "status": RECORDED, "headers": []})
        await send({"type": "http.response.body", "body": b""})

    fp.app = record
    try:
        yield seen
    finally:
        fp.app = inner


async def cached_query(api: Api, k: float) -> dict[str, Any]:
    """A cage2d query on a new waist object whose answer is in the API's memory after this."""
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(k)}, headers=A)
    oid = r.json()["id"]
    body = {"object_id": oid, "grasp": {"finger1": {"point": [k, 1.5 * k]}, "finger2": {"point": [3 * k, 1.5 * k]}}}
    r = await api.client.post("/v1/cage2d", json=body, headers=A)
    if r.status_code == 202:
        job = await api.client.get(f"{r.headers['location']}?wait=30", headers=A)
        assert job.json()["status"] == "succeeded", job.text
    else:
        assert r.status_code == 200, r.text
    # The first answer came from a job (which built the tree); the route answers the next one
    # from the cached tree and keeps it.
    r = await api.client.post("/v1/cage2d", content=json.dumps(body), headers={**A, **ROUTE_ONLY})
    assert r.status_code == 200, r.text
    assert r.json()["stats"]["method"] == "merge_tree"
    return body


async def test_a_cached_answer_is_the_routes_answer_without_the_route(api: Api) -> None:
    body = await cached_query(api, 1.31)
    route = await api.client.post("/v1/cage2d", content=json.dumps(body), headers={**A, **ROUTE_ONLY})
    assert route.status_code == 200
    count0 = api.metric("caging_http_request_duration_seconds_count", method="POST", route="/v1/cage2d", status="200")
    hits0 = api.metric("caging_cache_requests_total", what="cage2d", result="hit", where="api")
    with recording_route(api) as seen:
        fast = await api.client.post("/v1/cage2d", json=body, headers=A)
        # Media type parameters and another spelling of the same JSON are still JSON.
        spaced = await api.client.post(
            "/v1/cage2d",
            content=json.dumps(body, indent=2).encode(),
            headers={**A, "content-type": "Application/JSON; charset=utf-8"},
        )
    assert seen == []
    assert fast.status_code == spaced.status_code == 200
    assert fast.content == spaced.content == route.content
    for name in ("content-type", "content-length"):
        assert fast.headers[name] == route.headers[name]
    assert fast.headers["x-request-id"] and fast.headers["x-request-id"] != route.headers["x-request-id"]
    # Counted as the route's requests and as cache hits, like the route's own answers.
    assert (
        api.metric("caging_http_request_duration_seconds_count", method="POST", route="/v1/cage2d", status="200")
        == count0 + 2
    )
    assert api.metric("caging_cache_requests_total", what="cage2d", result="hit", where="api") == hits0 + 2


async def test_everything_but_a_cached_answer_goes_to_the_route_with_its_body(api: Api) -> None:
    body = await cached_query(api, 1.37)
    raw = json.dumps(body).encode()
    other_grasp = {
        **body,
        "grasp": {"finger1": {"point": [1.37, 1.4 * 1.37]}, "finger2": {"point": [3 * 1.37, 1.5 * 1.37]}},
    }
    strings = {**body, "grasp": {"finger1": {"point": ["1.37", "2"]}, "finger2": body["grasp"]["finger2"]}}
    cases: list[tuple[str, bytes, dict[str, str]]] = [
        ("no key", raw, {"content-type": "application/json"}),
        ("unknown key", raw, {"content-type": "application/json", "x-api-key": "nope"}),
        ("another tenant", raw, {**B, "content-type": "application/json"}),
        ("not JSON by its type", raw, {**A, "content-type": "text/plain"}),
        ("a +json type", raw, {**A, **ROUTE_ONLY}),
        ("no content type", raw, A),
        ("lax-only body", json.dumps(strings).encode(), {**A, "content-type": "application/json"}),
        ("not JSON", raw[:-1], {**A, "content-type": "application/json"}),
        ("not UTF-8", raw.replace(b'"grasp"', b'"gr\xffasp"'), {**A, "content-type": "application/json"}),
        ("answer not computed", json.dumps(other_grasp).encode(), {**A, "content-type": "application/json"}),
        (
            "unknown object",
            raw.replace(body["object_id"].encode(), b"ob_" + b"0" * 40),
            {**A, "content-type": "application/json"},
        ),
        (
            "search method",
            json.dumps({**body, "options": {"method": "search"}}).encode(),
            {**A, "content-type": "application/json"},
        ),
    ]
    for name, content, headers in cases:
        with recording_route(api) as seen:
            r = await api.client.post("/v1/cage2d", content=content, headers=headers)
        assert r.status_code == RECORDED, name
        assert seen == [("POST", content)], name
    with recording_route(api) as seen:
        r = await api.client.get("/v1/cage2d", headers=A)
        q = await api.client.post("/v1/cage2d?x=1", json=body, headers=A)
    assert r.status_code == RECORDED and seen[0] == ("GET", b"")
    # A query string does not change the path: answered here as by the route.
    assert q.status_code == 200 and len(seen) == 1


async def test_the_rate_limit_token_is_spent_once_and_the_route_answers_429(api: Api) -> None:
    body = await cached_query(api, 1.43)
    services = api.services
    saved = services.limiter
    services.limiter = RateLimiter(rate=1e-6, burst=1)
    try:
        with recording_route(api) as seen:
            first = await api.client.post("/v1/cage2d", json=body, headers=A)
            second = await api.client.post("/v1/cage2d", json=body, headers=A)
        assert first.status_code == 200 and second.status_code == RECORDED and len(seen) == 1
        third = await api.client.post("/v1/cage2d", json=body, headers=A)
        assert third.status_code == 429 and third.json()["code"] == "rate_limited"
        assert third.headers["retry-after"]
    finally:
        services.limiter = saved


async def test_a_body_in_several_messages_is_read_whole_and_replayed_whole(api: Api) -> None:
    body = await cached_query(api, 1.47)
    raw = json.dumps(body).encode()
    parts = [raw[:7], raw[7:20], raw[20:]]
    fp = fast_path(api)

    async def call(content: list[bytes], headers: list[tuple[bytes, bytes]]) -> tuple[list[dict[str, Any]], list[Any]]:
        messages = [
            {"type": "http.request", "body": p, "more_body": i < len(content) - 1} for i, p in enumerate(content)
        ]
        sent: list[dict[str, Any]] = []
        scope = {
            "type": "http",
            "asgi": {"version": "3.0"},
            "http_version": "1.1",
            "method": "POST",
            "scheme": "http",
            "path": "/v1/cage2d",
            "raw_path": b"/v1/cage2d",
            "query_string": b"",
            "root_path": "",
            "headers": headers,
            "client": ("127.0.0.1", 50000),
            "server": ("127.0.0.1", 8000),
        }

        async def receive() -> dict[str, Any]:
            return messages.pop(0) if messages else {"type": "http.disconnect"}

        async def send(message: dict[str, Any]) -> None:
            sent.append(message)

        with recording_route(api) as seen:
            await fp(scope, receive, send)
        return sent, seen

    json_type = [(b"content-type", b"application/json"), (b"x-api-key", A["X-API-Key"].encode())]
    sent, seen = await call(parts, json_type)
    assert seen == [] and sent[0]["status"] == 200
    answer = (await api.client.post("/v1/cage2d", content=raw, headers={**A, **ROUTE_ONLY})).content
    assert b"".join(m.get("body", b"") for m in sent[1:]) == answer
    sent, seen = await call(parts, [(b"content-type", b"text/plain"), json_type[1]])
    assert seen == [("POST", raw)] and sent[0]["status"] == RECORDED
