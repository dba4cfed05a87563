"""The job store on SQLite and on PostgreSQL: idempotent inserts, tenant scoping, cursors, outages."""

from __future__ import annotations

import uuid
from pathlib import Path
from typing import Iterator

import pytest
import sqlalchemy as sa

from service.errors import ServiceUnavailable
from service.store import Store, decode_cursor

PG = "postgresql+psycopg://postgres@127.0.0.1:5432/test"


@pytest.fixture(params=["sqlite", "postgresql"])
def store(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Store]:
    if request.param == "sqlite":
        yield Store(f"sqlite:///{tmp_path / 'j.sqlite'}")
        return
    schema = f"t_{uuid.uuid4().hex[:12]}"
    admin = sa.create_engine(PG)
    with admin.begin() as conn:
        conn.execute(sa.text(f"CREATE SCHEMA {schema}"))
    s = Store(f"{PG}?options=-csearch_path%3D{schema}")
    yield s
    s.engine.dispose()
    with admin.begin() as conn:
        conn.execute(sa.text(f"DROP SCHEMA {schema} CASCADE"))
    admin.dispose()


def job(i: int, tenant: str = "t1") -> dict:
    return {"id": f"jb_{tenant}_{i:03d}", "tenant": tenant, "kind": "cage2d", "object_id": "ob_x", "request": {"i": i}}


def test_objects_scoped_and_idempotent(store: Store) -> None:
    rec = {"id": "ob_1", "kind": "polygon", "geometry": {"vertices": [[0, 0]]}, "report": {}, "n_vertices": 1}
    assert store.put_object("a", rec)[1] is True
    assert store.put_object("a", rec)[1] is False
    assert store.get_object("b", "ob_1") is None
    assert store.get_object("a", "ob_1")["geometry"] == {"vertices": [[0, 0]]}


def test_jobs_idempotent_scoped_paginated(store: Store) -> None:
    for i in range(9):
        assert store.create_job(job(i))[1] is True
    assert store.create_job(job(3))[1] is False
    store.create_job(job(0, tenant="t2"))
    assert store.get_job("jb_t1_001", tenant="t2") is None
    seen, cursor = [], None
    while True:
        rows, cursor = store.list_jobs("t1", 4, cursor)
        seen += [r["id"] for r in rows]
        if cursor is None:
            break
    assert sorted(seen) == [f"jb_t1_{i:03d}" for i in range(9)] and len(seen) == 9
    assert store.update_job("jb_t1_002", only_if=("queued",), status="succeeded", result={"ok": 1})
    assert not store.update_job("jb_t1_002", only_if=("queued",), status="failed")
    assert store.get_job("jb_t1_002")["result"] == {"ok": 1}
    assert store.bump("jb_t1_002", "attempts") == 1 and store.bump("jb_t1_002", "attempts") == 2
    assert {r["id"] for r in store.unfinished_jobs()} == {f"jb_t1_{i:03d}" for i in range(9) if i != 2} | {"jb_t2_000"}
    assert ("cage2d", "succeeded", 1) in store.count_by_state()
    rows, _ = store.list_jobs("t1", 100, status="succeeded")
    assert [r["id"] for r in rows] == ["jb_t1_002"]


def test_bad_cursor() -> None:
    with pytest.raises(ValueError):
        decode_cursor("%%%")


@pytest.mark.parametrize("url", ["postgresql+psycopg://postgres@127.0.0.1:1/test"])
def test_database_down_is_service_unavailable(url: str) -> None:
    s = Store(url)
    with pytest.raises(ServiceUnavailable) as e:
        s.get_job("jb_x")
    assert e.value.code == "database_unavailable" and e.value.status == 503
