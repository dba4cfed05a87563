"""RFC 9457 problem responses and the exception handlers that produce them.

Every failure the API can answer with has a stable ``code``:

=========================  ======  ============================================
code                       status  meaning
=========================  ======  ============================================
invalid_request            422     the body or a parameter fails the schema
malformed_body             422     the body cannot be decoded at all (not UTF-8)
<solver error code>        422     the solver refused the geometry or grasp
vertex_limit, face_limit   422     more vertices/faces than the configured limit
wrong_object_kind          422     e.g. a mesh given to a planar job
unsupported_format         415     an upload in a format that is not read
body_too_large             413     the body exceeds ``CAGING_MAX_BODY_BYTES``
unauthorized               401     missing or unknown API key
not_found                  404     no such resource for this tenant
method_not_allowed         405
job_not_finished           409     a rendering of a job that has no result yet
no_rendering               404     a drawing the job's kind does not have
unknown_view               422     ``render.svg?view=`` names no view of the kind
rate_limited               429     per-tenant rate limit (with Retry-After)
quota_objects              429     the tenant stores ``CAGING_QUOTA_OBJECTS`` objects
quota_active_jobs          429     ``CAGING_QUOTA_ACTIVE_JOBS`` jobs queued or running (Retry-After)
quota_bytes                413     the object would exceed ``CAGING_QUOTA_BYTES``
database_unavailable       503     the job store cannot be reached
cache_unavailable          503     the cache (Redis) cannot be reached
scheduler_unavailable      503     the Dask scheduler cannot be reached
internal_error             500     a bug; logged with the request id
=========================  ======  ============================================
"""

from __future__ import annotations

import logging
import math
import re
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from solver.errors import CagingError

from .errors import ServiceError
from .logs import REQUEST_ID_SCOPE_KEY, request_id_var

__all__ = [
    "PROBLEM_JSON",
    "problem_response",
    "install_handlers",
    "PROBLEM_RESPONSES",
    "OBJECT_NOT_FOUND",
    "JOB_NOT_FOUND",
    "NO_RESULT_YET",
]

PROBLEM_JSON = "application/problem+json"
log = logging.getLogger("caging.api")

_TITLES = {
    400: "Bad request",
    401: "Unauthorized",
    404: "Not found",
    405: "Method not allowed",
    409: "Conflict",
    413: "Content too large",
    415: "Unsupported media type",
    422: "Unprocessable content",
    429: "Too many requests",
    500: "Internal server error",
    503: "Service unavailable",
}


def problem_response(
    request: Request | None,
    status: int,
    code: str,
    detail: str,
    location: dict[str, Any] | None = None,
    headers: dict[str, str] | None = None,
    **extra: Any,
) -> JSONResponse:
    """A problem+json response."""
    body: dict[str, Any] = {
        "type": f"https://caging.example/problems/{code}",
        "title": _TITLES.get(status, "Error"),
        "status": status,
        "detail": detail,
        "code": code,
        "instance": request.url.path if request is not None else None,
        "request_id": request_id(request),
    }
    if location:
        body["location"] = location
    body.update(extra)
    return JSONResponse(_json_safe(body), status_code=status, media_type=PROBLEM_JSON, headers=headers)


def request_id(request: Request | None) -> str | None:
    """The request's id: from the request's context, else from its scope (see the middleware)."""
    rid = request_id_var.get()
    if rid is None and request is not None:
        rid = request.scope.get(REQUEST_ID_SCOPE_KEY)
    return rid


def _json_safe(value: Any) -> Any:
    """Non-finite floats (an overflowing size in an error location) as strings: JSON has no inf."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
    errors = exc.errors()
    first = errors[0] if errors else {}
    where = ".".join(str(p) for p in first.get("loc", ()))
    detail = f"{where}: {first.get('msg', 'invalid')}" if where else str(first.get("msg", "invalid request"))
    clean = [
        {"loc": [str(p) for p in e.get("loc", ())], "msg": str(e.get("msg")), "type": str(e.get("type"))}
        for e in errors[:20]
    ]
    return problem_response(request, 422, "invalid_request", detail, {"field": where}, errors=clean)


def install_handlers(app: FastAPI) -> None:
    """Route every exception type to a problem response."""

    @app.exception_handler(ServiceError)
    async def _service(request: Request, exc: ServiceError) -> JSONResponse:
        return problem_response(request, exc.status, exc.code, exc.message, exc.location, exc.headers)

    @app.exception_handler(CagingError)
    async def _caging(request: Request, exc: CagingError) -> JSONResponse:
        return problem_response(request, 422, exc.code, exc.message, exc.location or None)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        return _validation(request, exc)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        if exc.status_code == 400:
            # FastAPI's own answer to a body it cannot decode (not UTF-8): invalid
            # input like any other, so 422 as documented rather than a stray 400.
            return problem_response(request, 422, "malformed_body", f"the request body cannot be read: {exc.detail}")
        code = {404: "not_found", 405: "method_not_allowed"}.get(exc.status_code, f"http_{exc.status_code}")
        headers = dict(getattr(exc, "headers", None) or {})
        if exc.status_code == 405:
            headers["Allow"] = ", ".join(_allowed_methods(request))
        return problem_response(request, exc.status_code, code, str(exc.detail), headers=headers)

    @app.exception_handler(Exception)
    async def _bug(request: Request, exc: Exception) -> JSONResponse:
        rid = request_id(request)
        log.exception("unhandled error", extra={"path": request.url.path, "request_id": rid})
        headers = {"x-request-id": rid} if rid else None
        return problem_response(
            request, 500, "internal_error", "an internal error occurred; it has been logged", headers=headers
        )


def _allowed_methods(request: Request) -> list[str]:
    """Every method the API serves on this path (RFC 9110: Allow lists them all), from the OpenAPI paths."""
    app = request.app
    table = getattr(app.state, "allow_table", None)
    if table is None:
        table = []
        for template, item in app.openapi().get("paths", {}).items():
            pattern = re.compile("^" + re.sub(r"\\{[^/]+?\\}", "[^/]+", re.escape(template)) + "$")
            methods = {m.upper() for m in item if m.lower() in _HTTP_METHODS}
            if "GET" in methods:
                methods.add("HEAD")
            table.append((pattern, methods))
        app.state.allow_table = table
    path = request.url.path
    return sorted(set().union(*[m for p, m in table if p.match(path)]))


_HTTP_METHODS = {"get", "put", "post", "delete", "options", "head", "patch", "trace"}


def _problem_ref(description: str) -> dict[str, Any]:
    return {"description": description, "content": {PROBLEM_JSON: {"schema": {"$ref": "#/components/schemas/Problem"}}}}


PROBLEM_RESPONSES: dict[int | str, dict[str, Any]] = {
    401: _problem_ref("Missing or unknown API key."),
    413: _problem_ref("Request body too large."),
    422: _problem_ref("Invalid input (schema, geometry or a limit)."),
    429: _problem_ref("Rate limit exceeded; see Retry-After."),
    503: _problem_ref("A backing service is unavailable."),
}
"""Responses every authenticated route documents."""

OBJECT_NOT_FOUND = _problem_ref("No such object for this tenant.")
"""The 404 of a route that names an object (``object_id`` in the path or the body)."""
JOB_NOT_FOUND = _problem_ref("No such job for this tenant.")
"""The 404 of a route under ``/v1/jobs/{job_id}``."""
NO_RESULT_YET = _problem_ref("The job has no result yet.")
"""The 409 of a drawing of a job that has not succeeded."""
