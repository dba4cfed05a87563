"""Job progress: from the solver's reports through the sandbox pipe and the store to ``GET /v1/jobs/{id}``."""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest
import sqlalchemy as sa

from service.jobs import job_progress
from service.sandbox import run_sandboxed
from service.store import Store
from service.tasks import ProgressRelay

from .conftest import A, Api

pytestmark = pytest.mark.anyio


def test_sandbox_passes_whole_reports_and_fractions() -> None:
    fractions: list[float] = []
    reports: list[dict] = []
    out = run_sandboxed(lambda p: (p(None, phase="search", nodes=512), p(0.5), {"x": 1})[2], 10, 256,
                        on_progress=fractions.append, on_report=reports.append)
    assert out["status"] == "ok"
    assert fractions == [0.5]
    assert reports == [{"progress": None, "phase": "search", "nodes": 512}, {"progress": 0.5}]


def test_relay_sends_phase_changes_at_once_and_throttles_node_counts(monkeypatch: pytest.MonkeyPatch) -> None:
    sent: list[tuple] = []
    clock = [100.0]
    monkeypatch.setattr("service.tasks.time.monotonic", lambda: clock[0])
    relay = ProgressRelay(lambda f, **kw: sent.append((f, kw)))
    relay(phase="building merge_tree", fraction=None, nodes=None)
    relay(phase="search", fraction=None, nodes=0)
    relay(phase=None, fraction=None, nodes=512)  # same instant: held back
    clock[0] += ProgressRelay.NODES_EVERY_S
    relay(phase=None, fraction=None, nodes=1024)
    relay(phase=None, fraction=0.9, nodes=None)  # a fraction goes out at once, with the held state
    assert sent == [
        (None, {"phase": "building merge_tree", "nodes": None}),
        (None, {"phase": "search", "nodes": 0}),
        (None, {"phase": "search", "nodes": 1024}),
        (0.9, {"phase": "search", "nodes": 1024}),
    ]


def test_progress_by_status() -> None:
    row = {"status": "running", "progress": 0.0, "progress_detail": {"phase": "search", "nodes": 4096}}
    assert job_progress(row).model_dump() == {"phase": "search", "fraction": None, "nodes_explored": 4096}
    assert job_progress({**row, "progress": 0.5}).fraction == 0.5
    assert job_progress({**row, "status": "queued"}).phase == "queued"
    done = job_progress({**row, "status": "succeeded", "progress": 1.0, "result": {"stats": {"nodes_explored": 4100}}})
    assert (done.phase, done.fraction, done.nodes_explored) == ("finished", 1.0, 4100)
    assert job_progress({**row, "status": "failed", "result": None}).nodes_explored == 4096
    assert job_progress({"status": "running", "progress": 0.0, "progress_detail": None}).phase == "running"


def test_a_store_made_before_progress_detail_gains_the_column(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'old.sqlite'}"
    old = Store(url)
    old.ensure_schema()
    with old.engine.begin() as conn:
        conn.execute(sa.text("ALTER TABLE caging_jobs DROP COLUMN progress_detail"))
    store = Store(url)
    row, created = store.create_job({"id": "jb_1", "tenant": "t", "kind": "cage2d", "object_id": "ob_1", "request": {}})
    assert created and row["progress_detail"] is None
    assert store.update_job("jb_1", progress_detail='{"phase": "search", "nodes": 7}')
    assert store.get_job("jb_1")["progress_detail"] == {"phase": "search", "nodes": 7}


async def test_a_running_job_shows_its_phase(api: Api) -> None:
    from .shapes import wavy

    verts = wavy(2400, seed=0.321)
    r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": verts}, headers=A)
    oid = r.json()["id"]
    r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": oid}, headers=A)
    loc = r.headers["location"]
    phases = set()
    for _ in range(600):
        job = (await api.client.get(loc, headers=A)).json()
        phases.add(job["progress"]["phase"])
        if job["status"] in ("succeeded", "failed", "cancelled"):
            break
        await asyncio.sleep(0.05)
    # The merge tree is missing from the cache and takes seconds to build at 2,400 vertices.
    assert "building merge_tree" in phases, phases
    # A finished job counts the nodes from its own result (a merge-tree lookup explores none).
    assert job["status"] == "succeeded" and job["progress"] == {"phase": "finished", "fraction": 1.0, "nodes_explored": 0}
