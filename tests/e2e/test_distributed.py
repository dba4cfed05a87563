"""End to end in the distributed mode: a Dask scheduler and worker started here,
PostgreSQL and Redis of this machine behind proxies this test can switch off.

Faults: kill -9 of the worker mid-job, the same job submitted concurrently,
Redis stopped and PostgreSQL stopped (503 with a problem body, then recovery).
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterator

import httpx
import pytest
import sqlalchemy as sa

from bench.proxy import Proxy
from solver.planar import cage2d
from solver.polygon import normalize_polygon

from ..service.shapes import WAIST, WAIST_GRASP, unique_waist, wavy
from .conftest import A, KEYS
from .procs import Api, Daemon, free_port, wait_job, wait_status

PG_ADMIN = "postgresql+psycopg://postgres@127.0.0.1:5432/test"


class Stack:
    def __init__(self, api: Api, worker: Daemon, redis: Proxy, pg: Proxy):
        self.api, self.worker, self.redis, self.pg = api, worker, redis, pg


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    root = tmp_path_factory.mktemp("distributed")
    schema = f"e2e_{uuid.uuid4().hex[:10]}"
    admin = sa.create_engine(PG_ADMIN)
    with admin.begin() as conn:
        conn.execute(sa.text(f"CREATE SCHEMA {schema}"))
    redis, pg = Proxy(6379).start(), Proxy(5432).start()
    port = free_port()
    dask_bin = str(Path(sys.executable).with_name("dask")) if Path(sys.executable).with_name("dask").exists() else shutil.which("dask")
    sched_env = {"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"}
    scheduler = Daemon([dask_bin, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], root / "scheduler.log", sched_env)
    worker = Daemon([dask_bin, "worker", f"tcp://127.0.0.1:{port}", "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                     "--memory-limit", "2GiB", "--preload", "service.preload"], root / "worker.log")
    env = {
        "CAGING_DATABASE_URL": f"postgresql+psycopg://postgres@127.0.0.1:{pg.port}/test?options=-csearch_path%3D{schema}",
        "CAGING_CACHE_URL": f"redis://127.0.0.1:{redis.port}/0",
        "CAGING_SCHEDULER_ADDRESS": f"tcp://127.0.0.1:{port}",
        "CAGING_API_KEYS": KEYS,
        "CAGING_MAX_VERTICES": "3000",
        "CAGING_JOB_MAX_ATTEMPTS": "3",
    }
    api = None
    try:
        api = Api(env, root / "api.log").start()
        _wait_for_worker(api)
        yield Stack(api, worker, redis, pg)
    finally:
        if api is not None:
            api.stop()
        worker.stop()
        scheduler.stop()
        redis.cut()
        pg.cut()
        with admin.begin() as conn:
            conn.execute(sa.text(f"DROP SCHEMA IF EXISTS {schema} CASCADE"))
        admin.dispose()


def _wait_for_worker(api: Api) -> None:
    with httpx.Client(base_url=api.url, timeout=30) as http:
        r = http.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(0.5)}, headers=A)
        r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
        job = wait_job(http, r.headers["location"], A, timeout=120)
        assert job["status"] == "succeeded", job["problem"]


@pytest.fixture(scope="module")
def http(stack: Stack) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=stack.api.url, timeout=60) as c:
        yield c


def test_job_roundtrip_on_external_workers(http: httpx.Client) -> None:
    r = http.get("/readyz")
    assert r.status_code == 200 and r.json()["scheduler"] == "external"
    r = http.post("/v1/jobs", json={"kind": "cage2d", "object": {"type": "polygon", "vertices": WAIST}, "grasp": WAIST_GRASP}, headers=A)
    job = wait_job(http, r.headers["location"], A)
    assert job["status"] == "succeeded"
    direct = cage2d(normalize_polygon(WAIST)[0], WAIST_GRASP).to_dict()
    assert job["result"]["escape_opening"] == pytest.approx(direct["escape_opening"], rel=1e-12)


def _submitted(http: httpx.Client) -> float:
    for line in http.get("/metrics").text.splitlines():
        if line.startswith('caging_jobs_submitted_total{kind="cage2d"} '):
            return float(line.split()[-1])
    return 0.0


def test_same_job_submitted_concurrently_is_computed_once(http: httpx.Client) -> None:
    verts = unique_waist(1.37)
    body = {"kind": "cage2d", "object": {"type": "polygon", "vertices": verts},
            "grasp": {"finger1": {"point": [1.37, 1.5 * 1.37]}, "finger2": {"point": [3 * 1.37, 1.5 * 1.37]}}}
    before = _submitted(http)
    with ThreadPoolExecutor(8) as pool:
        rs = list(pool.map(lambda _: httpx.post(http.base_url.join("/v1/jobs"), json=body, headers=A, timeout=60), range(8)))
    assert all(r.status_code in (200, 202) for r in rs), [r.text for r in rs]
    assert len({r.json()["id"] for r in rs}) == 1
    assert [r.status_code for r in rs].count(202) == 1
    job = wait_job(http, rs[0].headers["location"], A)
    assert job["status"] == "succeeded" and job["attempts"] == 1
    assert _submitted(http) - before == 1


def test_kill_worker_mid_job(stack: Stack, http: httpx.Client) -> None:
    # Large enough that the merge tree is still being built when the worker dies.
    r = http.post("/v1/objects", json={"type": "polygon", "vertices": wavy(2400, seed=0.77)}, headers=A)
    r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    loc = r.headers["location"]
    wait_status(http, loc, A, "running")
    time.sleep(0.3)
    pids = stack.worker.children()
    assert pids
    for pid in pids:
        os.kill(pid, signal.SIGKILL)
    job = wait_job(http, loc, A, timeout=180)
    assert job["status"] in ("succeeded", "failed"), job
    if job["status"] == "failed":
        assert job["problem"]["code"] in ("worker_lost",), job
    else:
        assert job["attempts"] >= 2


def test_redis_down_gives_503_then_recovers(stack: Stack, http: httpx.Client) -> None:
    stack.redis.cut()
    try:
        r = http.get("/readyz")
        assert r.status_code == 503 and r.json()["code"] == "cache_unavailable"
        assert r.headers["content-type"].startswith("application/problem+json")
        body = {"object": {"type": "polygon", "vertices": unique_waist(2.71)},
                "grasp": {"finger1": {"point": [2.71, 1.5 * 2.71]}, "finger2": {"point": [3 * 2.71, 1.5 * 2.71]}}}
        r = http.post("/v1/cage2d", json=body, headers=A)
        assert r.status_code == 503 and r.json()["code"] == "cache_unavailable", r.text
    finally:
        stack.redis.start()
    assert http.get("/readyz").status_code == 200
    r = http.post("/v1/cage2d", json=body, headers=A)
    assert r.status_code in (200, 202), r.text


def test_postgres_down_gives_503_then_recovers(stack: Stack, http: httpx.Client) -> None:
    stack.pg.cut()
    try:
        for method, path, kw in (("GET", "/v1/jobs", {}), ("GET", "/readyz", {}),
                                 ("POST", "/v1/objects", {"json": {"type": "polygon", "vertices": unique_waist(3.3)}})):
            r = http.request(method, path, headers=A, **kw)
            assert r.status_code == 503 and r.json()["code"] == "database_unavailable", (path, r.text)
            assert r.headers["content-type"].startswith("application/problem+json")
    finally:
        stack.pg.start()
    deadline = time.monotonic() + 20
    while http.get("/readyz").status_code != 200:
        assert time.monotonic() < deadline
        time.sleep(0.2)
    r = http.post("/v1/objects", json={"type": "polygon", "vertices": unique_waist(3.3)}, headers=A)
    assert r.status_code == 201
    r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    assert wait_job(http, r.headers["location"], A)["status"] == "succeeded"
