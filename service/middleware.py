"""ASGI middleware: request ids, access logs and timing, and the body size limit."""

from __future__ import annotations

import json
import logging
import time
import uuid
from typing import Any

from .logs import REQUEST_ID_SCOPE_KEY, request_id_var
from .metrics import Metrics

__all__ = ["BodyLimitMiddleware", "RequestContextMiddleware"]

log = logging.getLogger("caging.access")
_PROBLEM = b"application/problem+json"


async def _send_problem(send: Any, status: int, code: str, detail: str, path: str) -> None:
    body = json.dumps(
        {
            "type": f"https://caging.example/problems/{code}",
            "title": "Content too large",
            "status": status,
            "detail": detail,
            "code": code,
            "instance": path,
            "request_id": request_id_var.get(),
        }
    ).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [(b"content-type", _PROBLEM), (b"content-length", str(len(body)).encode())],
        }
    )
    await send({"type": "http.response.body", "body": body})


class _TooLarge(Exception):
    pass


class BodyLimitMiddleware:
    """Answer 413 ``body_too_large`` for bodies over ``max_bytes`` (declared or streamed)."""

    def __init__(self, app: Any, max_bytes: int):
        self.app = app
        self.max_bytes = int(max_bytes)

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        detail = f"the request body exceeds the limit of {self.max_bytes} bytes"
        for name, value in scope.get("headers", []):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = 0
                if declared > self.max_bytes:
                    await _send_problem(send, 413, "body_too_large", detail, scope.get("path", ""))
                    return
        seen = 0
        started = False

        async def limited_receive() -> dict[str, Any]:
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.max_bytes:
                    raise _TooLarge()
            return message

        async def tracking_send(message: dict[str, Any]) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited_receive, tracking_send)
        except _TooLarge:
            if not started:
                await _send_problem(send, 413, "body_too_large", detail, scope.get("path", ""))


class RequestContextMiddleware:
    """Give each request an id (``X-Request-ID``, taken from the client if sane), log and time it."""

    def __init__(self, app: Any, metrics: Metrics):
        self.app = app
        self.metrics = metrics

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        rid = None
        for name, value in scope.get("headers", []):
            if name == b"x-request-id":
                candidate = value.decode("latin-1")
                if 0 < len(candidate) <= 64 and candidate.replace("-", "").isalnum():
                    rid = candidate
        rid = rid or uuid.uuid4().hex
        token = request_id_var.set(rid)
        # The handler of unexpected errors runs outside this middleware (Starlette's
        # ServerErrorMiddleware is outermost), after the context variable is reset: it reads
        # the id from the scope instead.
        scope[REQUEST_ID_SCOPE_KEY] = rid
        status = {"code": 500}
        t0 = time.perf_counter()

        async def send_with_id(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                status["code"] = message["status"]
                message.setdefault("headers", [])
                message["headers"] = [*message["headers"], (b"x-request-id", rid.encode())]
            await send(message)

        try:
            await self.app(scope, receive, send_with_id)
        finally:
            elapsed = time.perf_counter() - t0
            route = scope.get("route")
            path = getattr(route, "path", None) or "unmatched"
            self.metrics.requests.labels(
                method=scope.get("method", ""), route=path, status=str(status["code"])
            ).observe(elapsed)
            log.info(
                "request",
                extra={
                    "method": scope.get("method"),
                    "path": scope.get("path"),
                    "route": path,
                    "status": status["code"],
                    "duration_ms": round(elapsed * 1000, 3),
                },
            )
            request_id_var.reset(token)
