"""RFC 9457 problem details, the body of every error response."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["Problem"]


class Problem(BaseModel):
    """An ``application/problem+json`` body with a stable machine-readable ``code``."""

    model_config = ConfigDict(extra="allow")

    type: str = Field(default="about:blank", description="URI naming the problem type.")
    title: str = Field(description="Short summary of the problem type.")
    status: int = Field(description="HTTP status code.")
    detail: str | None = Field(default=None, description="What went wrong in this occurrence.")
    instance: str | None = Field(default=None, description="The request path.")
    code: str = Field(description="Stable identifier of the failure, e.g. vertex_limit.", examples=["vertex_limit"])
    location: dict[str, Any] | None = Field(default=None, description="Where the problem is (field, vertex, face).")
    request_id: str | None = None
