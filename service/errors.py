"""Service-level failures, each with a stable ``code`` and an HTTP status.

Solver errors (:class:`solver.errors.CagingError`) become 422 problems with
their own code; these cover what the service itself refuses or cannot do.
"""

from __future__ import annotations

from typing import Any

__all__ = ["ServiceError", "NotFound", "LimitExceeded", "ServiceUnavailable", "Unauthorized", "RateLimited", "Conflict"]


class ServiceError(Exception):
    """Base class: an HTTP status, a stable code, a message and a location."""

    status = 422

    def __init__(
        self,
        code: str,
        message: str,
        location: dict[str, Any] | None = None,
        headers: dict[str, str] | None = None,
        status: int | None = None,
    ):
        super().__init__(message)
        self.code = code
        self.message = message
        self.location = location
        self.headers = headers or {}
        if status is not None:
            self.status = status


class NotFound(ServiceError):
    status = 404


class Conflict(ServiceError):
    status = 409


class LimitExceeded(ServiceError):
    """A size limit: 413 for the body, 422 for vertex/face counts."""

    status = 422


class ServiceUnavailable(ServiceError):
    """A backing service (database, cache, scheduler) is down: 503."""

    status = 503


class Unauthorized(ServiceError):
    status = 401


class RateLimited(ServiceError):
    status = 429
