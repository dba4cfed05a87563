"""Strict re-validation of JSON bodies.

FastAPI validates bodies in pydantic's lax mode, which turns ``"3"`` into 3
and ``0`` into False. The published schema says those are invalid, so the
routes validate the raw JSON again in strict mode (JSON integers are still
accepted for numbers, arrays for tuples) and answer 422 when it fails.
"""

from __future__ import annotations

from typing import Any

from fastapi import Request
from fastapi.exceptions import RequestValidationError
from pydantic import TypeAdapter, ValidationError

__all__ = ["strict_body"]


async def strict_body(request: Request, adapter: TypeAdapter[Any]) -> Any:
    """The request body validated strictly by ``adapter`` (422 ``invalid_request`` otherwise)."""
    raw = await request.body()
    try:
        return adapter.validate_json(raw, strict=True)
    except ValidationError as exc:
        raise RequestValidationError(
            [{**e, "loc": ("body", *e["loc"])} for e in exc.errors(include_url=False)]
        ) from None
