"""Response helpers shared by the routers."""

from __future__ import annotations

from typing import Any

from fastapi import Response

from schemas.jobs import Job

from ..cache import dumps_response

__all__ = ["json_response", "encoded_response", "accepted", "job_location"]


def json_response(content: Any, status: int = 200, headers: dict[str, str] | None = None) -> Response:
    """A JSON response without re-validating ``content`` (it was built from validated models)."""
    return encoded_response(dumps_response(content), status, headers)


def encoded_response(body: bytes, status: int = 200, headers: dict[str, str] | None = None) -> Response:
    """A JSON response of a body :func:`service.cache.dumps_response` encoded before."""
    return Response(body, status_code=status, media_type="application/json", headers=headers)


def job_location(job_id: str) -> str:
    return f"/v1/jobs/{job_id}"


def accepted(job: Job, status: int = 202) -> Response:
    """The job with a Location header (202 while it runs)."""
    return json_response(job.model_dump(mode="json"), status, {"Location": job_location(job.id)})
