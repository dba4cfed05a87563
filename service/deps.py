"""``Annotated`` dependency aliases used by the routers."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request, Security
from fastapi.security import APIKeyHeader

from .services import Services

__all__ = ["ServicesDep", "Tenant", "api_key_header"]

api_key_header = APIKeyHeader(
    name="X-API-Key", auto_error=False, description="API key of a tenant (or Authorization: Bearer)."
)


async def _services(request: Request) -> Services:
    # async although it awaits nothing: FastAPI runs a plain function dependency in its thread
    # pool, a thread hop on every request for one attribute lookup.
    return request.app.state.services


ServicesDep = Annotated[Services, Depends(_services)]


async def _tenant(
    request: Request, services: ServicesDep, _key: Annotated[str | None, Security(api_key_header)] = None
) -> str:
    tenant = services.auth.tenant(request)
    await services.limiter.acquire(tenant)
    return tenant


Tenant = Annotated[str, Depends(_tenant)]
"""The authenticated, rate-limited tenant of the request."""
