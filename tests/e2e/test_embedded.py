"""End to end over HTTP against ``caging serve`` in the embedded mode (LocalCluster, SQLite, cache dir).

Faults: kill -9 of the Dask worker in the middle of a job, a worker killed on
every attempt, and an API killed with jobs queued and running.
"""

from __future__ import annotations

import os
import signal
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Iterator

import httpx
import pytest

from solver.planar import cage2d
from solver.polygon import normalize_polygon

from ..service.shapes import WRENCH, wavy
from .conftest import A, B, KEYS
from .procs import Api, wait_job, wait_status


def embedded_env(root: Path, **extra: str) -> dict[str, str]:
    env = {
        "CAGING_DATABASE_URL": f"sqlite:///{root / 'jobs.sqlite'}",
        "CAGING_CACHE_URL": str(root / "cache"),
        "CAGING_WORKERS": "1",
        "CAGING_API_KEYS": KEYS,
        "CAGING_MAX_VERTICES": "3000",
        "CAGING_JOB_MAX_ATTEMPTS": "2",
        "CAGING_LOG_LEVEL": "INFO",
    }
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Api]:
    root = tmp_path_factory.mktemp("embedded")
    api = Api(embedded_env(root), root / "api.log").start()
    yield api
    api.stop()


@pytest.fixture(scope="module")
def http(server: Api) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=server.url, timeout=60) as c:
        yield c


def test_wrench_register_list_solve_render(http: httpx.Client) -> None:
    r = http.post("/v1/objects", files={"file": ("wrench.dxf", Path(WRENCH).read_bytes())}, headers=A)
    assert r.status_code in (200, 201), r.text
    obj = r.json()
    r = http.get(f"/v1/objects/{obj['id']}/grasps", headers=A)
    if r.status_code == 202:
        wait_job(http, r.headers["location"], A)
        r = http.get(f"/v1/objects/{obj['id']}/grasps", headers=A)
    assert r.status_code == 200, r.text
    grasps = r.json()["grasps"]
    assert len(grasps) >= 1
    g = grasps[0]
    grasp = {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}
    r = http.post("/v1/jobs", json={"kind": "cage2d", "object_id": obj["id"], "grasp": grasp}, headers=A)
    assert r.status_code in (200, 202) and r.headers["location"].startswith("/v1/jobs/jb_")
    job = wait_job(http, r.headers["location"], A)
    assert job["status"] == "succeeded", job
    direct = cage2d(normalize_polygon(obj["geometry"]["vertices"])[0], grasp).to_dict()
    assert job["result"]["escape_opening"] == pytest.approx(direct["escape_opening"], rel=1e-12)
    assert job["result"]["escape_opening"] == pytest.approx(g["escape_opening"], rel=1e-12)
    svg = http.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert svg.status_code == 200 and ET.fromstring(svg.text).tag.endswith("svg")
    before = _metric(http, 'caging_cache_requests_total{result="hit",what="merge_tree",where="api"}')
    r = http.post("/v1/cage2d", json={"object_id": obj["id"], "grasp": grasp}, headers=A)
    assert r.status_code == 200 and r.json()["escape_opening"] == job["result"]["escape_opening"]
    assert _metric(http, 'caging_cache_requests_total{result="hit",what="merge_tree",where="api"}') == before + 1
    assert _metric(http, 'caging_cache_requests_total{result="miss",what="merge_tree",where="worker"}') == 1
    assert _metric(http, 'caging_jobs{kind="cage2d",status="succeeded"}') >= 1


def _metric(http: httpx.Client, sample: str) -> float:
    for line in http.get("/metrics").text.splitlines():
        if line.startswith(sample + " "):
            return float(line.split()[-1])
    return 0.0


def test_tenants_are_isolated(http: httpx.Client) -> None:
    r = http.post("/v1/objects", json={"type": "polygon", "vertices": wavy(40, seed=1.0)}, headers=A)
    oid = r.json()["id"]
    r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    jid = r.json()["id"]
    for path in (f"/v1/objects/{oid}", f"/v1/objects/{oid}/grasps", f"/v1/jobs/{jid}", f"/v1/jobs/{jid}/render.svg"):
        rb = http.get(path, headers=B)
        assert rb.status_code == 404 and rb.json()["code"] == "not_found", path
    assert http.delete(f"/v1/jobs/{jid}", headers=B).status_code == 404
    assert jid not in {j["id"] for j in http.get("/v1/jobs?limit=100", headers=B).json()["items"]}
    assert http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=B).status_code == 404
    assert http.get("/v1/jobs").status_code == 401
    wait_job(http, f"/v1/jobs/{jid}", A)


def _long_job(http: httpx.Client, seed: float, n: int = 1300) -> str:
    r = http.post("/v1/objects", json={"type": "polygon", "vertices": wavy(n, seed=seed)}, headers=A)
    assert r.status_code in (200, 201), r.text
    r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    assert r.status_code == 202, r.text
    return r.headers["location"]


def _kill_workers(server: Api) -> list[int]:
    pids = server.worker_pids()
    assert pids, "no worker process found"
    for pid in pids:
        os.kill(pid, signal.SIGKILL)
    return pids


def test_kill_worker_mid_job_the_job_still_ends(server: Api, http: httpx.Client) -> None:
    loc = _long_job(http, seed=0.31)
    wait_status(http, loc, A, "running")
    time.sleep(0.3)
    _kill_workers(server)
    job = wait_job(http, loc, A, timeout=180)
    assert job["status"] == "succeeded" or (job["status"] == "failed" and job["problem"]["code"]), job
    assert job["status"] == "succeeded" and job["attempts"] == 2


def test_worker_killed_on_every_attempt_fails_after_bounded_attempts(server: Api, http: httpx.Client) -> None:
    loc = _long_job(http, seed=0.47)
    killed: set[int] = set()
    deadline = time.monotonic() + 150
    while True:
        job = http.get(loc, headers=A).json()
        if job["status"] in ("succeeded", "failed", "cancelled"):
            break
        if job["status"] == "running" and job["attempts"] not in killed:
            time.sleep(0.3)
            _kill_workers(server)
            killed.add(job["attempts"])
        assert time.monotonic() < deadline, job
        time.sleep(0.05)
    assert job["status"] == "failed" and job["problem"]["code"] == "worker_lost" and job["attempts"] == 2, job
    assert "died 2 times" in job["problem"]["detail"]
    # Resubmitting a job lost to worker deaths queues it again (other failures are answers and stay).
    r = http.post("/v1/jobs", json=job["request"], headers=A)
    assert r.status_code == 202 and r.json()["status"] == "queued" and r.json()["id"] == job["id"]
    assert wait_job(http, loc, A, timeout=120)["status"] == "succeeded"
    # The cluster recovered: a new job runs too.
    r = http.post("/v1/objects", json={"type": "polygon", "vertices": wavy(30, seed=2.0)}, headers=A)
    r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    assert wait_job(http, r.headers["location"], A)["status"] == "succeeded"
    # The cluster recovered: a new job runs.
    r = http.post("/v1/objects", json={"type": "polygon", "vertices": wavy(30, seed=2.0)}, headers=A)
    r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": r.json()["id"]}, headers=A)
    assert wait_job(http, r.headers["location"], A)["status"] == "succeeded"


def test_api_killed_with_jobs_queued_and_running_loses_none(server: Api, http: httpx.Client) -> None:
    """Last in the module: it kills the shared server and leaves a restarted one for teardown."""
    locs = [_long_job(http, seed=1.0 + i, n=900) for i in range(3)]
    wait_status(http, locs[0], A, "running")
    states = [http.get(loc, headers=A).json()["status"] for loc in locs]
    assert "queued" in states and "running" in states, states
    server.kill()
    server.start()
    jobs = [wait_job(http, loc, A, timeout=180) for loc in locs]
    assert [j["status"] for j in jobs] == ["succeeded"] * 3, jobs
    assert all(j["attempts"] >= 2 for j in jobs)
