"""The FastAPI application factory.

``create_app(settings)`` wires the components (:mod:`service.services`),
installs the problem+json handlers, the middleware (request ids and logs,
body limit, CORS only when configured) and the routers. Operation ids are
``{tag}-{name}`` (``jobs-create``), stable for generated clients.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import APIRouter, FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.routing import APIRoute
from fastapi.staticfiles import StaticFiles
from pydantic import TypeAdapter

from schemas.objects import ObjectCreate
from schemas.problem import Problem
from solver import SOLVER_VERSION

from .fastpath import PATH as FAST_PATH
from .fastpath import Cage2DFastPath
from .kinds import load_kinds
from .logs import configure_logging
from .middleware import BodyLimitMiddleware, RequestContextMiddleware
from .problems import install_handlers
from .routers import cage2d, jobs, objects, ops
from .services import Services, build_services
from .settings import Settings, get_settings

__all__ = ["create_app", "create_app_from_env", "operation_id"]

log = logging.getLogger("caging.api")

VIEWER_DIR = Path(__file__).with_name("viewer")
"""The viewer's static files, served at ``/viewer`` (the page calls the public API with the key typed in)."""


def operation_id(route: APIRoute) -> str:
    """``{first tag}-{route name}``."""
    tag = route.tags[0] if route.tags else "default"
    return f"{tag}-{route.name}"


def create_app(settings: Settings | None = None, services: Services | None = None) -> FastAPI:
    """Build the app.

    Parameters
    ----------
    settings : Settings, optional
        Defaults to the environment (:func:`get_settings`).
    services : Services, optional
        Pre-built components (tests); built from ``settings`` otherwise.
    """
    settings = settings or get_settings()
    configure_logging(settings.log_level)
    load_kinds()
    services = services or build_services(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        try:
            services.store.ensure_schema()
        except Exception as exc:  # the store may come up later; /readyz and 503s report it meanwhile
            log.warning("job store not reachable at start", extra={"error": repr(exc)})
        await services.engine.start()
        services.lifecycle.start()
        log.info(
            "service started",
            extra={"scheduler": settings.scheduler_address or "embedded", "database": _redact(settings.database_url)},
        )
        try:
            yield
        finally:
            await services.lifecycle.close()
            await services.engine.close()
            await services.limiter.close()

    app = FastAPI(
        title="Caging as a service",
        version=SOLVER_VERSION,
        summary="Exact two- and three-finger caging of polygons and polyhedra.",
        lifespan=lifespan,
        generate_unique_id_function=operation_id,
        openapi_tags=[
            {"name": "objects", "description": "Content-addressed geometry."},
            {"name": "jobs", "description": "Durable solver jobs."},
            {"name": "cage2d", "description": "Synchronous planar queries."},
            {"name": "ops", "description": "Health, readiness, metrics."},
        ],
    )
    app.state.services = services
    install_handlers(app)
    app.include_router(objects.router)
    app.include_router(jobs.make_router())
    app.include_router(cage2d.router)
    app.include_router(ops.router)
    app.mount("/viewer", StaticFiles(directory=VIEWER_DIR, html=True), name="viewer")
    # Innermost, so that the answers it gives pass the same CORS, body limit, request id, log and metrics.
    app.add_middleware(Cage2DFastPath, services=services, route=_route(cage2d.router, "POST", FAST_PATH))
    origins = settings.cors_list()
    if origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=origins,
            allow_methods=["GET", "POST", "DELETE"],
            allow_headers=["X-API-Key", "Authorization", "Content-Type"],
            expose_headers=["Location", "Retry-After"],
        )
    app.add_middleware(BodyLimitMiddleware, max_bytes=settings.max_body_bytes)
    app.add_middleware(RequestContextMiddleware, metrics=services.metrics)
    _extend_openapi(app)
    return app


def _route(router: APIRouter, method: str, path: str) -> APIRoute:
    """The router's route of ``method path``."""
    for route in router.routes:
        if isinstance(route, APIRoute) and route.path == path and method in (route.methods or ()):
            return route
    raise LookupError(f"no route {method} {path}")


def create_app_from_env() -> FastAPI:
    """The app of one process of ``caging serve --api-workers N`` (a uvicorn factory).

    uvicorn starts each worker process from this import string, so only the environment reaches
    it: :func:`caging_cli.serve.serve` puts its command-line flags there before starting them.
    """
    return create_app(Settings())


def _extend_openapi(app: FastAPI) -> None:
    """Add the components that routes reference by hand (ObjectCreate, Problem)."""
    base = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is not None:
            return app.openapi_schema
        schema = base()
        comps = schema.setdefault("components", {}).setdefault("schemas", {})
        for name, model in (("ObjectCreate", TypeAdapter(ObjectCreate)), ("Problem", TypeAdapter(Problem))):
            js = model.json_schema(ref_template="#/components/schemas/{model}", mode="validation")
            for def_name, d in js.pop("$defs", {}).items():
                comps.setdefault(def_name, d)
            comps.setdefault(name, js)
        app.openapi_schema = schema
        return schema

    app.openapi = openapi  # type: ignore[method-assign]


def _redact(url: str) -> str:
    """A database URL without its password."""
    if "@" in url and "://" in url:
        scheme, rest = url.split("://", 1)
        creds, host = rest.rsplit("@", 1)
        return f"{scheme}://{creds.split(':')[0]}:***@{host}"
    return url
