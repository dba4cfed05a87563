"""The job store: objects and jobs per tenant, the source of truth for job state.

SQLAlchemy Core on SQLite (a file, the embedded default) or PostgreSQL (a URL,
shared by API replicas). Every read takes the tenant, so one tenant can never
see another's records. A database that cannot be reached raises
:class:`service.errors.ServiceUnavailable` (HTTP 503), never a 500.
"""

from __future__ import annotations

import base64
import functools
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import sqlalchemy as sa
from sqlalchemy.exc import DBAPIError, IntegrityError, OperationalError, ProgrammingError

from schemas.jobs import JobStatus

from .errors import ServiceUnavailable

__all__ = ["Store"]


def _names(statuses: tuple[str, ...]) -> list[str]:
    # Plain strings for the driver: JobStatus members are str subclasses, and a driver may adapt by exact type.
    return [str(s) for s in statuses]


_UNFINISHED = _names(JobStatus.unfinished())
_FINISHED = _names(JobStatus.finished())

_meta = sa.MetaData()

objects = sa.Table(
    "caging_objects",
    _meta,
    sa.Column("tenant", sa.String(128), primary_key=True),
    sa.Column("id", sa.String(64), primary_key=True),
    sa.Column("kind", sa.String(16), nullable=False),
    sa.Column("geometry", sa.Text, nullable=False),
    sa.Column("report", sa.Text, nullable=False),
    sa.Column("n_vertices", sa.Integer, nullable=False),
    sa.Column("n_faces", sa.Integer),
    sa.Column("created_at", sa.Float, nullable=False),
)

jobs = sa.Table(
    "caging_jobs",
    _meta,
    sa.Column("id", sa.String(64), primary_key=True),
    sa.Column("tenant", sa.String(128), nullable=False),
    sa.Column("kind", sa.String(32), nullable=False),
    sa.Column("object_id", sa.String(64), nullable=False),
    sa.Column("request", sa.Text, nullable=False),
    sa.Column("status", sa.String(16), nullable=False),
    sa.Column("progress", sa.Float, nullable=False, default=0.0),
    sa.Column("progress_detail", sa.Text),
    sa.Column("attempts", sa.Integer, nullable=False, default=0),
    sa.Column("crashes", sa.Integer, nullable=False, default=0),
    sa.Column("result", sa.Text),
    sa.Column("problem", sa.Text),
    sa.Column("created_at", sa.Float, nullable=False),
    sa.Column("updated_at", sa.Float, nullable=False),
    sa.Column("started_at", sa.Float),
    sa.Column("finished_at", sa.Float),
    sa.Index("ix_caging_jobs_tenant_created", "tenant", "created_at", "id"),
    sa.Index("ix_caging_jobs_status", "status"),
)

F = TypeVar("F", bound=Callable[..., Any])


def _guarded(fn: F) -> F:
    """Turn lost-connection errors into a 503 problem."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except IntegrityError:
            raise
        except (OperationalError, DBAPIError) as exc:
            raise ServiceUnavailable(
                "database_unavailable", f"the job store is unreachable: {type(exc.orig).__name__}"
            ) from None

    return wrapper  # type: ignore[return-value]


def _job_row(row: Any) -> dict[str, Any]:
    d = dict(row._mapping)
    d["request"] = json.loads(d["request"])
    d["result"] = json.loads(d["result"]) if d["result"] else None
    d["problem"] = json.loads(d["problem"]) if d["problem"] else None
    d["progress_detail"] = json.loads(d["progress_detail"]) if d.get("progress_detail") else None
    return d


class Store:
    """Objects and jobs.

    Parameters
    ----------
    url : str
        SQLAlchemy URL; ``sqlite:///path`` creates the parent directory.
    """

    def __init__(self, url: str):
        kwargs: dict[str, Any] = {"pool_pre_ping": True}
        if url.startswith("sqlite"):
            path = url.split("///", 1)[-1]
            if path and path != ":memory:":
                Path(path).parent.mkdir(parents=True, exist_ok=True)
            kwargs["connect_args"] = {"check_same_thread": False, "timeout": 30}
        else:
            kwargs["connect_args"] = {"connect_timeout": 2}
            kwargs["pool_size"] = 10
        self.url = url
        self.engine = sa.create_engine(url, **kwargs)
        if url.startswith("sqlite"):
            sa.event.listen(self.engine, "connect", _sqlite_pragmas)
        self._schema_ready = False

    @_guarded
    def ensure_schema(self) -> None:
        """Create the tables if missing (idempotent; safe with several replicas)."""
        if not self._schema_ready:
            try:
                _meta.create_all(self.engine)
            except (IntegrityError, ProgrammingError):
                _meta.create_all(self.engine)  # a concurrent replica was creating them; check again
            self._add_progress_detail()
            self._schema_ready = True

    def _add_progress_detail(self) -> None:
        """Add the ``progress_detail`` column to a job table made before it existed."""
        columns = {c["name"] for c in sa.inspect(self.engine).get_columns("caging_jobs")}
        if "progress_detail" not in columns:
            try:
                with self.engine.begin() as conn:
                    conn.execute(sa.text("ALTER TABLE caging_jobs ADD COLUMN progress_detail TEXT"))
            except (OperationalError, ProgrammingError):
                pass  # a concurrent replica added it first

    @_guarded
    def ping(self) -> None:
        with self.engine.connect() as conn:
            conn.execute(sa.text("SELECT 1"))
        self.ensure_schema()

    # objects -----------------------------------------------------------------
    @_guarded
    def put_object(self, tenant: str, record: dict[str, Any]) -> tuple[dict[str, Any], bool]:
        """Insert an object for ``tenant`` unless present; returns (record, created)."""
        self.ensure_schema()
        row = {
            "tenant": tenant,
            "id": record["id"],
            "kind": record["kind"],
            "geometry": json.dumps(record["geometry"]),
            "report": json.dumps(record["report"]),
            "n_vertices": record["n_vertices"],
            "n_faces": record.get("n_faces"),
            "created_at": time.time(),
        }
        try:
            with self.engine.begin() as conn:
                conn.execute(objects.insert().values(**row))
            created = True
        except IntegrityError:
            created = False
        got = self.get_object(tenant, record["id"])
        assert got is not None
        return got, created

    @_guarded
    def get_object(self, tenant: str, object_id: str) -> dict[str, Any] | None:
        self.ensure_schema()
        with self.engine.connect() as conn:
            row = conn.execute(objects.select().where(objects.c.tenant == tenant, objects.c.id == object_id)).first()
        if row is None:
            return None
        d = dict(row._mapping)
        d["geometry"] = json.loads(d["geometry"])
        d["report"] = json.loads(d["report"])
        return d

    @_guarded
    def delete_object(self, tenant: str, object_id: str) -> bool:
        """Remove ``tenant``'s registration of an object and that tenant's jobs on it; False if it had none."""
        self.ensure_schema()
        with self.engine.begin() as conn:
            gone = conn.execute(objects.delete().where(objects.c.tenant == tenant, objects.c.id == object_id)).rowcount
            if gone:
                conn.execute(jobs.delete().where(jobs.c.tenant == tenant, jobs.c.object_id == object_id))
        return gone > 0

    @_guarded
    def object_held(self, object_id: str) -> bool:
        """Whether any tenant still holds the object."""
        self.ensure_schema()
        with self.engine.connect() as conn:
            return (
                conn.execute(sa.select(objects.c.tenant).where(objects.c.id == object_id).limit(1)).first() is not None
            )

    @_guarded
    def held_objects(self, object_ids: list[str]) -> set[str]:
        """Those of ``object_ids`` that some tenant holds."""
        self.ensure_schema()
        held: set[str] = set()
        with self.engine.connect() as conn:
            for i in range(0, len(object_ids), 500):
                chunk = object_ids[i : i + 500]
                held.update(
                    r[0] for r in conn.execute(sa.select(objects.c.id).where(objects.c.id.in_(chunk)).distinct())
                )
        return held

    @_guarded
    def object_usage(self, tenant: str) -> tuple[int, int]:
        """(objects, bytes) that ``tenant`` stores; bytes count the stored geometry and report text."""
        self.ensure_schema()
        size = sa.func.coalesce(sa.func.sum(sa.func.length(objects.c.geometry) + sa.func.length(objects.c.report)), 0)
        with self.engine.connect() as conn:
            n, nbytes = conn.execute(sa.select(sa.func.count(), size).where(objects.c.tenant == tenant)).one()
        return int(n), int(nbytes)

    # jobs --------------------------------------------------------------------
    @_guarded
    def create_job(self, job: dict[str, Any]) -> tuple[dict[str, Any], bool]:
        """Insert a queued job unless one with its id exists; returns (job, created)."""
        self.ensure_schema()
        now = time.time()
        row = {
            "id": job["id"],
            "tenant": job["tenant"],
            "kind": job["kind"],
            "object_id": job["object_id"],
            "request": json.dumps(job["request"], sort_keys=True),
            "status": "queued",
            "progress": 0.0,
            "attempts": 0,
            "crashes": 0,
            "created_at": now,
            "updated_at": now,
        }
        try:
            with self.engine.begin() as conn:
                conn.execute(jobs.insert().values(**row))
            created = True
        except IntegrityError:
            created = False
        got = self.get_job(job["id"])
        assert got is not None
        return got, created

    @_guarded
    def get_job(self, job_id: str, tenant: str | None = None) -> dict[str, Any] | None:
        """A job by id; with ``tenant``, only if it belongs to that tenant."""
        self.ensure_schema()
        q = jobs.select().where(jobs.c.id == job_id)
        if tenant is not None:
            q = q.where(jobs.c.tenant == tenant)
        with self.engine.connect() as conn:
            row = conn.execute(q).first()
        return None if row is None else _job_row(row)

    @_guarded
    def update_job(self, job_id: str, only_if: tuple[str, ...] | None = None, **values: Any) -> bool:
        """Set fields of a job (``result``/``problem`` as dicts); ``only_if`` restricts to those statuses."""
        for k in ("result", "problem"):
            if k in values and values[k] is not None:
                values[k] = json.dumps(values[k])
        if "status" in values:
            values["status"] = str(values["status"])
        values["updated_at"] = time.time()
        q = jobs.update().where(jobs.c.id == job_id)
        if only_if:
            q = q.where(jobs.c.status.in_(_names(only_if)))
        with self.engine.begin() as conn:
            return conn.execute(q.values(**values)).rowcount > 0

    @_guarded
    def bump(self, job_id: str, column: str) -> int:
        """Increment ``attempts`` or ``crashes`` and return the new value."""
        col = jobs.c[column]
        with self.engine.begin() as conn:
            conn.execute(jobs.update().where(jobs.c.id == job_id).values({column: col + 1, "updated_at": time.time()}))
            return int(conn.execute(sa.select(col).where(jobs.c.id == job_id)).scalar_one())

    @_guarded
    def list_jobs(
        self, tenant: str, limit: int, cursor: str | None = None, status: str | None = None
    ) -> tuple[list[dict[str, Any]], str | None]:
        """A page of the tenant's jobs, newest first, and the cursor of the next page."""
        self.ensure_schema()
        q = jobs.select().where(jobs.c.tenant == tenant)
        if status:
            q = q.where(jobs.c.status == str(status))
        if cursor:
            created, job_id = decode_cursor(cursor)
            q = q.where(sa.or_(jobs.c.created_at < created, sa.and_(jobs.c.created_at == created, jobs.c.id < job_id)))
        q = q.order_by(jobs.c.created_at.desc(), jobs.c.id.desc()).limit(limit + 1)
        with self.engine.connect() as conn:
            rows = [_job_row(r) for r in conn.execute(q)]
        nxt = None
        if len(rows) > limit:
            rows = rows[:limit]
            nxt = encode_cursor(rows[-1]["created_at"], rows[-1]["id"])
        return rows, nxt

    @_guarded
    def unfinished_jobs(self) -> list[dict[str, Any]]:
        """Every queued or running job, oldest first (resubmitted after a restart)."""
        self.ensure_schema()
        with self.engine.connect() as conn:
            rows = conn.execute(jobs.select().where(jobs.c.status.in_(_UNFINISHED)).order_by(jobs.c.created_at))
            return [_job_row(r) for r in rows]

    @_guarded
    def unfinished_jobs_of(self, tenant: str, object_id: str) -> list[dict[str, Any]]:
        """``tenant``'s queued or running jobs on one object."""
        self.ensure_schema()
        q = jobs.select().where(jobs.c.tenant == tenant, jobs.c.object_id == object_id, jobs.c.status.in_(_UNFINISHED))
        with self.engine.connect() as conn:
            return [_job_row(r) for r in conn.execute(q)]

    @_guarded
    def delete_finished_job(self, tenant: str, job_id: str) -> bool:
        """Remove a finished job of ``tenant``; False if there is none (or it is not finished)."""
        self.ensure_schema()
        q = jobs.delete().where(jobs.c.id == job_id, jobs.c.tenant == tenant, jobs.c.status.in_(_FINISHED))
        with self.engine.begin() as conn:
            return conn.execute(q).rowcount > 0

    @_guarded
    def active_jobs(self, tenant: str) -> int:
        """How many of ``tenant``'s jobs are queued or running."""
        self.ensure_schema()
        q = sa.select(sa.func.count()).where(jobs.c.tenant == tenant, jobs.c.status.in_(_UNFINISHED))
        with self.engine.connect() as conn:
            return int(conn.execute(q).scalar_one())

    @_guarded
    def purge_finished_jobs(self, before: float) -> int:
        """Remove every job that finished before the time ``before``; returns how many."""
        self.ensure_schema()
        q = jobs.delete().where(jobs.c.status.in_(_FINISHED), jobs.c.finished_at < before)
        with self.engine.begin() as conn:
            return int(conn.execute(q).rowcount)

    @_guarded
    def count_by_state(self) -> list[tuple[str, str, int]]:
        """(kind, status, count) over all tenants, for the metrics."""
        self.ensure_schema()
        with self.engine.connect() as conn:
            rows = conn.execute(
                sa.select(jobs.c.kind, jobs.c.status, sa.func.count()).group_by(jobs.c.kind, jobs.c.status)
            )
            return [(k, s, int(n)) for k, s, n in rows]


def encode_cursor(created_at: float, job_id: str) -> str:
    return base64.urlsafe_b64encode(json.dumps([created_at, job_id]).encode()).decode().rstrip("=")


def decode_cursor(cursor: str) -> tuple[float, str]:
    """Parse a cursor; a malformed one raises ``ValueError``."""
    try:
        raw = base64.urlsafe_b64decode(cursor + "=" * (-len(cursor) % 4))
        created, job_id = json.loads(raw)
        return float(created), str(job_id)
    except Exception as exc:  # any garbage a client sends is a bad cursor, whatever the decoder raises
        raise ValueError(f"malformed cursor: {exc}") from None


def _sqlite_pragmas(dbapi_conn: Any, _record: Any) -> None:
    cur = dbapi_conn.cursor()
    cur.execute("PRAGMA journal_mode=WAL")
    cur.execute("PRAGMA busy_timeout=30000")
    cur.close()
