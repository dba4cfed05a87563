"""The per-tenant rate limit counted in Redis across API replicas (the real Redis on loopback).

Two app instances share one Redis (a database of its own, ``CAGING_TEST_REDIS_LIMIT_URL``) and
one job store, as two replicas do. Their lifespans are not entered: the limit is checked before
any route touches the job engine, and ``GET /v1/jobs`` needs only the store.
"""

from __future__ import annotations

import asyncio
import os
import socket
import uuid
from pathlib import Path
from typing import AsyncIterator

import httpx
import pytest

from service.app import create_app
from service.auth import RateLimiter, SharedRateLimiter
from service.errors import RateLimited

from .conftest import settings_for

pytestmark = pytest.mark.anyio

REDIS_URL = os.environ.get("CAGING_TEST_REDIS_LIMIT_URL", "redis://127.0.0.1:6379/12")


@pytest.fixture
async def replicas(tmp_path: Path, anyio_backend: str) -> AsyncIterator[tuple[list[httpx.AsyncClient], dict[str, str], list]]:
    tenant = f"limit-{uuid.uuid4().hex[:12]}"
    key = uuid.uuid4().hex
    settings = settings_for(tmp_path, cache_url=REDIS_URL, api_keys=f"{key}:{tenant}", rate_limit_per_s=0.2, rate_burst=6)
    apps = [create_app(settings) for _ in range(2)]
    clients = [httpx.AsyncClient(transport=httpx.ASGITransport(app=a), base_url="http://testserver") for a in apps]
    limiters = [a.state.services.limiter for a in apps]
    try:
        await limiters[0]._redis.ping()
    except Exception:  # the assertion below says what is missing
        pytest.fail(f"Redis at {REDIS_URL} is needed for this test")
    yield clients, {"X-API-Key": key}, limiters
    for c in clients:
        await c.aclose()
    await limiters[0]._redis.delete(limiters[0].bucket_key(tenant))
    for lim in limiters:
        await lim._redis.aclose()


async def test_two_replicas_share_one_bucket(replicas: tuple[list[httpx.AsyncClient], dict[str, str], list]) -> None:
    clients, headers, limiters = replicas
    assert all(isinstance(lim, SharedRateLimiter) for lim in limiters)
    # Burst 6 at 0.2/s: alternating between the replicas, the seventh and eighth request are
    # refused; each replica alone would have let eight through.
    codes = [(await clients[i % 2].get("/v1/jobs", headers=headers)).status_code for i in range(8)]
    assert codes[:6] == [200] * 6 and codes[6:] == [429, 429], codes
    r = await clients[1].get("/v1/jobs", headers=headers)
    assert r.status_code == 429 and r.json()["code"] == "rate_limited" and int(r.headers["retry-after"]) >= 1


async def test_concurrent_requests_on_both_replicas_never_overspend() -> None:
    """The script is atomic: 40 concurrent acquisitions on two limiters spend exactly the burst."""
    tenant = f"limit-{uuid.uuid4().hex[:12]}"
    limiters = [SharedRateLimiter(REDIS_URL, rate=0.01, burst=15) for _ in range(2)]

    async def one(i: int) -> bool:
        try:
            await limiters[i % 2].acquire(tenant)
            return True
        except RateLimited:
            return False

    try:
        results = await asyncio.gather(*(one(i) for i in range(40)))
        assert sum(results) == 15
    finally:
        await limiters[0]._redis.delete(limiters[0].bucket_key(tenant))
        for lim in limiters:
            await lim._redis.aclose()


async def test_without_redis_the_limit_is_per_process_and_an_outage_falls_back(tmp_path: Path) -> None:
    settings = settings_for(tmp_path, rate_limit_per_s=0.2, rate_burst=3)
    assert isinstance(create_app(settings).state.services.limiter, RateLimiter)
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        dead = f"redis://127.0.0.1:{sock.getsockname()[1]}/0"
    limiter = SharedRateLimiter(dead, rate=0.2, burst=3)
    outcomes = []
    for _ in range(5):
        try:
            await limiter.acquire("t")
            outcomes.append(200)
        except RateLimited:
            outcomes.append(429)
    assert outcomes == [200, 200, 200, 429, 429]
    await limiter._redis.aclose()
