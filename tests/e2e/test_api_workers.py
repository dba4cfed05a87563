"""``caging serve --api-workers 2`` in the embedded mode: two API processes behind one port.

They share the SQLite store, the cache directory and one embedded Dask cluster started by the
command (not one per process), and a metrics scrape sums both processes' counters.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import psutil
import pytest

from solver.planar import cage2d
from solver.polygon import normalize_polygon

from ..service.shapes import wavy
from .conftest import A
from .procs import ROOT, Api, wait_job
from .test_embedded import embedded_env


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Api]:
    root = tmp_path_factory.mktemp("api-workers")
    api = Api(embedded_env(root, CAGING_API_WORKERS="2", CAGING_WORKERS="1"), root / "api.log").start()
    yield api
    api.stop()


def _processes(server: Api) -> tuple[set[int], list[psutil.Process]]:
    """The pids holding the listening socket (less the command's own) and the command's other children."""
    assert server.proc is not None
    children = psutil.Process(server.proc.pid).children()
    api = {
        p.pid
        for p in children
        if any(c.status == psutil.CONN_LISTEN and c.laddr.port == server.port for c in p.net_connections("tcp"))
    }
    return api, [p for p in children if p.pid not in api]


def _metric(client: httpx.Client, sample: str) -> float:
    for line in client.get("/metrics").text.splitlines():
        if line.startswith(sample + " "):
            return float(line.split()[-1])
    return 0.0


def test_two_processes_share_the_port_and_one_cluster(server: Api) -> None:
    api, others = _processes(server)
    assert len(api) == 2, api
    assert server.proc is not None and all(psutil.Process(pid).ppid() == server.proc.pid for pid in api)
    # CAGING_WORKERS=1: one Dask worker process for the whole service, started by the command.
    workers = [p for p in others if "spawn_main" in " ".join(p.cmdline())]
    assert len(workers) == 1, [p.cmdline() for p in others]


def test_jobs_finish_and_answers_match_the_library(server: Api) -> None:
    verts = wavy(60, seed=2.5)
    with httpx.Client(base_url=server.url, timeout=60) as http:
        r = http.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
        assert r.status_code in (200, 201), r.text
        obj = r.json()
        r = http.post("/v1/jobs", json={"kind": "grasps2d", "object_id": obj["id"]}, headers=A)
        assert r.status_code in (200, 202), r.text
        job = wait_job(http, r.headers["location"], A)
        assert job["status"] == "succeeded", job
        grasps = [g for g in job["result"]["grasps"] if g.get("escape_opening") is not None][:3]
        assert grasps
    polygon = normalize_polygon(obj["geometry"]["vertices"])[0]
    for g in grasps:
        grasp = {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}
        direct = cage2d(polygon, grasp).to_dict()
        # New connections each time, so that both processes answer some of them.
        for _ in range(6):
            r = httpx.post(
                server.url + "/v1/cage2d", json={"object_id": obj["id"], "grasp": grasp}, headers=A, timeout=60
            )
            assert r.status_code == 200, r.text
            assert r.json()["escape_opening"] == pytest.approx(direct["escape_opening"], rel=1e-12)


def test_metrics_are_summed_over_the_processes(server: Api) -> None:
    api, _ = _processes(server)
    with httpx.Client(base_url=server.url, timeout=60) as http:
        before = _metric(http, 'caging_http_request_duration_seconds_count{method="GET",route="/healthz",status="200"}')
    # Set by the command for the processes it starts (its own /proc environ predates it).
    directory = Path(psutil.Process(min(api)).environ()["PROMETHEUS_MULTIPROC_DIR"])
    n = 0
    # Fresh connections until both processes have answered some (each then has its own file).
    for _ in range(20):
        for _ in range(10):
            assert httpx.get(server.url + "/healthz", timeout=30).status_code == 200
            n += 1
        writers = {int(p.stem.rsplit("_", 1)[1]) for p in directory.glob("histogram_*.db")}
        if api <= writers:
            break
    assert api <= writers, (api, writers)
    with httpx.Client(base_url=server.url, timeout=60) as http:
        after = _metric(http, 'caging_http_request_duration_seconds_count{method="GET",route="/healthz",status="200"}')
    assert after - before == n


def test_a_bad_process_count_is_a_one_line_error(tmp_path: Path) -> None:
    env = {**os.environ, **embedded_env(tmp_path), "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "caging_cli", "serve", "--api-workers", "0"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "CAGING_API_WORKERS" in done.stderr, done.stderr
