"""Operations: liveness, readiness, Prometheus metrics."""

from __future__ import annotations

from anyio import to_thread
from fastapi import APIRouter, Response
from prometheus_client import CONTENT_TYPE_LATEST

from ..deps import ServicesDep
from ..problems import PROBLEM_RESPONSES
from .responses import json_response

__all__ = ["router"]

router = APIRouter(tags=["ops"])


@router.get("/healthz", name="healthz", summary="Liveness: the process answers")
async def healthz() -> dict[str, str]:
    return {"status": "ok"}


@router.get(
    "/readyz",
    name="readyz",
    summary="Readiness: job store, cache and scheduler reachable",
    responses={503: PROBLEM_RESPONSES[503]},
)
async def readyz(services: ServicesDep) -> Response:
    await to_thread.run_sync(services.store.ping)
    await to_thread.run_sync(services.cache.ping)
    services.engine.ready()
    return json_response(
        {"status": "ready", "scheduler": "embedded" if services.settings.scheduler_address is None else "external"}
    )


@router.get(
    "/metrics",
    name="metrics",
    summary="Prometheus metrics",
    response_class=Response,
    responses={200: {"content": {CONTENT_TYPE_LATEST: {}}, "description": "Text exposition format."}},
)
async def metrics(services: ServicesDep) -> Response:
    data = await to_thread.run_sync(services.metrics.exposition)
    return Response(data, media_type=CONTENT_TYPE_LATEST)
