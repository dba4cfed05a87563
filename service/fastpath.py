"""The cached ``POST /v1/cage2d`` without FastAPI's routing and dependency machinery.

A planner asks the same grasps of an object again and again, and once the answer is in the
API process's memory the route's own work is a few dictionary lookups: what costs is the
framework around it (route matching, dependency resolution in a task of its own, the body
decoded and validated twice). :class:`Cage2DFastPath` sits inside the other middleware and,
for ``POST /v1/cage2d`` with a JSON body, does what the route would, in the route's order of
outcomes but with no side effect until the end:

1. the body decodes (``json.loads``, as FastAPI decodes it) and validates strictly with the
   route's own validator;
2. the key resolves to a tenant (:meth:`service.auth.Authenticator.tenant`);
3. this process holds the tenant's object and the answer in memory
   (:func:`service.routers.cage2d.memory_answer`, the route's hot path; the object's record
   is trusted for ``MEMORY_TTL_S``, so once a second a query goes to the route, which reads
   the record from the store again);
4. only then is the tenant's rate-limit token spent, and the answer sent, with the bytes and
   headers the route sends.

Anything else (another method or path, another content type, an invalid body, no or a wrong
key, an answer not in memory, the rate limit reached) goes to the route with the body it was
sent, and the route answers exactly as it does without this path; it is never answered here.
The access log, the request metrics (labelled with the route's path) and the request id are
the outer middleware's, the same for both paths.
"""

from __future__ import annotations

import json
from typing import Any

from fastapi.routing import APIRoute
from starlette.requests import Request

from .errors import ServiceError
from .routers.cage2d import ADAPTER, memory_answer
from .routers.responses import encoded_response
from .services import Services

__all__ = ["Cage2DFastPath", "PATH"]

PATH = "/v1/cage2d"


class Cage2DFastPath:
    """ASGI middleware answering cached ``POST /v1/cage2d`` queries itself.

    Parameters
    ----------
    app : ASGI app
        What comes next (the router).
    services : Services
    route : APIRoute
        The ``POST /v1/cage2d`` route, recorded in the scope as the router would (the request
        metrics are labelled with its path).
    """

    def __init__(self, app: Any, services: Services, route: APIRoute):
        self.app = app
        self.services = services
        self.route = route

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http" or scope["method"] != "POST" or scope["path"] != PATH or scope.get("root_path"):
            await self.app(scope, receive, send)
            return
        messages: list[dict[str, Any]] = []
        while True:
            message = await receive()
            messages.append(message)
            if message["type"] != "http.request" or not message.get("more_body", False):
                break
        answer = None
        if message["type"] == "http.request":
            answer = await self._answer(scope, b"".join(m.get("body", b"") for m in messages))
        if answer is None:
            await self.app(scope, _replay(messages, receive), send)
            return
        scope["route"] = self.route
        await encoded_response(answer)(scope, receive, send)

    async def _answer(self, scope: dict[str, Any], raw: bytes) -> bytes | None:
        """The response body if every step above succeeds, else None (nothing spent)."""
        if not _is_json(scope):
            return None
        try:
            json.loads(raw)  # what FastAPI decodes first: a body only pydantic's parser reads goes to the route
            body = ADAPTER.validate_json(raw, strict=True)
        except ValueError:  # json.JSONDecodeError, UnicodeDecodeError, pydantic.ValidationError
            return None
        try:
            tenant = self.services.auth.tenant(Request(scope))
        except ServiceError:
            return None
        answer = memory_answer(self.services, tenant, body)
        if answer is None:
            return None
        try:
            await self.services.limiter.acquire(tenant)
        except ServiceError:  # the route takes the token again and answers the 429 itself
            return None
        return answer


def _is_json(scope: dict[str, Any]) -> bool:
    """Whether the request says its body is ``application/json`` (any parameters)."""
    for name, value in scope.get("headers", ()):
        if name == b"content-type":
            return value.split(b";", 1)[0].strip().lower() == b"application/json"
    return False


def _replay(messages: list[dict[str, Any]], receive: Any) -> Any:
    """A ``receive`` that gives the messages already read again, then reads on."""
    pending = list(messages)

    async def replay() -> dict[str, Any]:
        if pending:
            return pending.pop(0)
        return await receive()

    return replay
