"""Per-job limits through the whole engine: wall clock, memory, and a hung worker."""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
from typing import AsyncIterator

import psutil
import pytest

from .conftest import A, Api, open_api, settings_for
from .shapes import unique_waist, wavy

pytestmark = pytest.mark.anyio

SLOW_N = 6000
"""Vertices of a grasps2d job that outlasts the tight fixture's 1.5 s: the compiled merge-tree build
alone takes 3.3 s at 6000 here (2200, the size these tests used before it, now takes about 0.5 s)."""


@pytest.fixture(scope="module")
async def tight(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str) -> AsyncIterator[Api]:
    s = settings_for(tmp_path_factory.mktemp("tight"), job_timeout_s=1.5, job_overdue_grace_s=1.0, max_vertices=SLOW_N)
    async for a in open_api(s):
        yield a


@pytest.fixture(scope="module")
async def small_memory(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str) -> AsyncIterator[Api]:
    s = settings_for(tmp_path_factory.mktemp("mem"), job_memory_mb=96)
    async for a in open_api(s):
        yield a


async def _run(api: Api, verts: list, wait: float = 30) -> dict:
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
    assert r.status_code in (200, 201), r.text
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    r = await api.client.get(r.headers["location"], params={"wait": wait}, headers=A)
    return r.json()


async def test_wall_clock_limit(tight: Api) -> None:
    job = await _run(tight, wavy(SLOW_N, seed=3.0))
    assert job["status"] == "failed" and job["problem"]["code"] == "time_limit", job
    assert "1.5 s" in job["problem"]["detail"]


async def test_memory_limit(small_memory: Api) -> None:
    job = await _run(small_memory, wavy(2200, seed=4.0))
    assert job["status"] == "failed" and job["problem"]["code"] == "memory_limit", job
    assert "96 MiB" in job["problem"]["detail"]
    small = await _run(small_memory, unique_waist(6.1))
    assert small["status"] == "succeeded"


def _workers() -> list[psutil.Process]:
    out = []
    for child in psutil.Process().children():
        try:
            if "spawn_main" in " ".join(child.cmdline()):
                out.append(child)
        except psutil.Error:
            pass
    return out


async def test_hung_worker_fails_the_job_instead_of_leaving_it_running(tight: Api) -> None:
    r = await tight.client.post("/v1/objects", json={"type": "polygon", "vertices": wavy(SLOW_N, seed=5.0)}, headers=A)
    r = await tight.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    loc = r.headers["location"]
    for _ in range(200):
        if (await tight.client.get(loc, headers=A)).json()["status"] == "running":
            break
        await asyncio.sleep(0.02)
    workers = _workers()
    assert workers
    for w in workers:
        os.kill(w.pid, signal.SIGSTOP)
    try:
        job = (await tight.client.get(loc, params={"wait": 20}, headers=A)).json()
    finally:
        for w in workers:
            # The nanny may reap a killed worker before the SIGCONT arrives.
            with contextlib.suppress(ProcessLookupError):
                os.kill(w.pid, signal.SIGKILL)
                os.kill(w.pid, signal.SIGCONT)
    assert job["status"] == "failed" and job["problem"]["code"] == "time_limit", job
    assert "no answer from the worker" in job["problem"]["detail"]
