"""An app with an embedded one-worker Dask cluster, shared per test module."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, AsyncIterator

import httpx
import pytest

from service.app import create_app
from service.settings import Settings

A = {"X-API-Key": "key-a"}
B = {"X-API-Key": "key-b"}


def settings_for(root: Path, **overrides: Any) -> Settings:
    values: dict[str, Any] = {
        "database_url": f"sqlite:///{root / 'jobs.sqlite'}",
        "cache_url": str(root / "cache"),
        "workers": 1,
        "api_keys": "key-a:alice,key-b:bob",
        "rate_limit_per_s": 1000.0,
        "rate_burst": 1000,
        "max_vertices": 3000,
    }
    values.update(overrides)
    return Settings(**values)


@dataclass
class Api:
    app: Any
    client: httpx.AsyncClient

    @property
    def services(self) -> Any:
        return self.app.state.services

    def metric(self, name: str, **labels: str) -> float:
        value = self.services.metrics.registry.get_sample_value(name, labels)
        return 0.0 if value is None else value


@pytest.fixture(scope="module")
def anyio_backend() -> str:
    return "asyncio"


async def open_api(settings: Settings) -> AsyncIterator[Api]:
    app = create_app(settings)
    async with app.router.lifespan_context(app):
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://testserver", timeout=60) as client:
            yield Api(app, client)


@pytest.fixture(scope="module")
async def api(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str) -> AsyncIterator[Api]:
    async for a in open_api(settings_for(tmp_path_factory.mktemp("svc"))):
        yield a
