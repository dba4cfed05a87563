"""Job domain service: idempotent creation, reading, listing, cancelling, waiting.

A job's id is ``"jb_"`` plus the first 40 hex digits of
``sha256(tenant | canonical request | solver version)``; the canonical
request is the request model dumped to JSON with sorted keys, defaults filled
in and inline geometry replaced by its object id. Submitting the same request
again therefore returns the same job. A job that was cancelled, or failed
because its worker died (``worker_lost``, ``job_crashed``), is queued again by
the resubmission; any other failure is an answer and is returned as it is.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from typing import Any

from anyio import to_thread
from pydantic import BaseModel

from schemas.jobs import Job, JobList, JobProgress, JobStatus
from solver import SOLVER_VERSION

from .engine import JobEngine
from .errors import Conflict, NotFound, ServiceError
from .kinds import get_kind
from .numbering import input_numbering, to_canonical_numbering
from .objects import ObjectService
from .quotas import Quotas
from .store import Store

__all__ = ["job_id_for", "canonical_request", "JobService", "to_job", "job_progress"]


def canonical_request(request: BaseModel, object_id: str) -> dict[str, Any]:
    """The request as stored and hashed: defaults filled, geometry replaced by ``object_id``.

    ``numbering`` is left out: a stored request is always in canonical numbering
    (:func:`service.numbering.to_canonical_numbering` translates the others first).
    So is a ``hole`` of None (fingers outside the object): requests from before holes
    were kept hash, and so keep their job ids, as they did; a hole index is part of it.
    """
    data = request.model_dump(mode="json", exclude={"object", "numbering"})
    if "hole" in data and data["hole"] is None:
        del data["hole"]
    data["object_id"] = object_id
    return data


def job_id_for(tenant: str, canonical: dict[str, Any]) -> str:
    """Deterministic job id of a tenant's canonical request."""
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(f"{tenant}\n{text}\n{SOLVER_VERSION}".encode()).hexdigest()
    return "jb_" + digest[:40]


_REQUEUE_CODES = {"cancelled", "worker_lost", "job_crashed"}
_REQUEUE_STATUSES = (JobStatus.CANCELLED, JobStatus.FAILED)

_JOB_PROBLEM_STATUS = {
    "cancelled": 409,
    "job_error": 500,
    "job_crashed": 500,
    "worker_lost": 500,
    "object_missing": 500,
}


def job_progress(row: dict[str, Any]) -> JobProgress:
    """The ``progress`` of a stored job: its status, or what its worker last reported."""
    detail = row.get("progress_detail") or {}
    if row["status"] == JobStatus.QUEUED:
        return JobProgress(phase="queued", fraction=0.0)
    if row["status"] in JobStatus.finished():
        # A finished search's own count is authoritative (the last report may be throttled away).
        stats = (row.get("result") or {}).get("stats") or {}
        nodes = stats.get("nodes_explored", detail.get("nodes"))
        return JobProgress(
            phase="finished",
            fraction=1.0 if row["status"] == JobStatus.SUCCEEDED else None,
            nodes_explored=nodes if isinstance(nodes, int) else None,
        )
    fraction = float(row["progress"])
    return JobProgress(
        phase=detail.get("phase") or "running",
        fraction=fraction if fraction > 0 else None,
        nodes_explored=detail.get("nodes"),
    )


def to_job(row: dict[str, Any]) -> Job:
    """The API view of a stored job."""
    problem = None
    if row["problem"]:
        p = row["problem"]
        code = p.get("code", "job_error")
        problem = {
            "type": f"https://caging.example/problems/{code}",
            "title": "Job cancelled" if code == "cancelled" else "Job failed",
            "status": _JOB_PROBLEM_STATUS.get(code, 422),
            "detail": p.get("detail"),
            "code": code,
            "location": p.get("location"),
        }
    return Job(
        id=row["id"],
        kind=row["kind"],
        status=row["status"],
        progress=job_progress(row),
        object_id=row["object_id"],
        attempts=row["attempts"],
        created_at=row["created_at"],
        updated_at=row["updated_at"],
        request=row["request"],
        result=row["result"],
        problem=problem,
    )


class JobService:
    """Jobs of a tenant."""

    def __init__(self, store: Store, engine: JobEngine, objects: ObjectService, quotas: Quotas | None = None):
        self.store = store
        self.engine = engine
        self.objects = objects
        self.quotas = quotas

    async def drawing(
        self,
        tenant: str,
        job_id: str,
        views: Callable[[str], dict[str, Callable[..., Any]]],
        view: str | None,
        fmt: str,
    ) -> Any:
        """A succeeded job's drawing: ``views(kind)`` maps view names to renderers, the first the default.

        Raises
        ------
        Conflict
            ``job_not_finished`` (409) while the job has not succeeded.
        NotFound
            ``no_rendering`` when the kind has no drawing in ``fmt``.
        ServiceError
            ``unknown_view`` for a view the kind does not have.
        """
        row = await self.get(tenant, job_id)
        if row["status"] != JobStatus.SUCCEEDED:
            raise Conflict(
                "job_not_finished",
                f"job {job_id} is {row['status']}; only a succeeded job can be drawn",
                {"job_id": job_id},
            )
        kind_views = views(row["kind"])
        if not kind_views:
            raise NotFound("no_rendering", f"job kind {row['kind']!r} has no {fmt} drawing", {"job_id": job_id})
        name = view or next(iter(kind_views))
        if name not in kind_views:
            raise ServiceError(
                "unknown_view",
                f"job kind {row['kind']!r} has the views {', '.join(kind_views)}, not {name!r}",
                {"field": "view"},
            )
        obj = await to_thread.run_sync(self.objects.get, tenant, row["object_id"])
        return await to_thread.run_sync(kind_views[name], obj["geometry"], row["request"], row["result"])

    async def resolve(self, tenant: str, request: Any) -> tuple[dict[str, Any], dict[str, Any]]:
        """The stored object a request refers to (registering inline geometry first) and its canonical request.

        The canonical request has the references of a ``numbering: input`` request
        mapped to canonical numbering, and has passed the kind's submit check.
        """
        canon = None
        kind = get_kind(request.kind)
        if kind.derive is not None:
            request = await to_thread.run_sync(kind.derive, request)
        if request.object is not None:
            canon = await to_thread.run_sync(self.objects.canonical_from_json, request.object)
            out, _ = await to_thread.run_sync(self.objects.save, tenant, canon)
            object_id = out.id
        else:
            object_id = request.object_id
        obj = await to_thread.run_sync(self.objects.get, tenant, object_id)
        if not kind.accepts(obj["kind"]):
            raise ServiceError(
                "wrong_object_kind",
                f"job kind {kind.name!r} needs a {kind.object_kind}, object {object_id} is a {obj['kind']}",
                {"field": "object_id"},
            )
        canonical = canonical_request(request, obj["id"])
        if request.numbering == "input" and canon is not None:
            numbering = await to_thread.run_sync(input_numbering, request.object, canon, canonical.get("hole"))
            canonical = to_canonical_numbering(canonical, numbering, canon.hole_map)
        await self.check(request.kind, obj, canonical)
        return obj, canonical

    async def check(self, kind_name: str, obj: dict[str, Any], canonical: dict[str, Any]) -> None:
        """The kind's submit check of a canonical request on its object."""
        kind = get_kind(kind_name)
        if kind.check is not None:
            # What the object alone rules out (feature indices, triads out of range, too many
            # triads) costs a 422 here, not a job; some checks count, so off the event loop.
            await to_thread.run_sync(kind.check, obj["geometry"], canonical)

    async def create(self, tenant: str, request: Any) -> tuple[dict[str, Any], bool]:
        """Create (or find) the job of ``request``; returns (row, newly_created)."""
        obj, canonical = await self.resolve(tenant, request)
        return await self.create_canonical(tenant, request.kind, obj["id"], canonical)

    async def create_canonical(
        self, tenant: str, kind: str, object_id: str, canonical: dict[str, Any]
    ) -> tuple[dict[str, Any], bool]:
        """Create (or find) the job of a resolved canonical request (:meth:`resolve`)."""
        row: dict[str, Any] = {
            "id": job_id_for(tenant, canonical),
            "tenant": tenant,
            "kind": kind,
            "object_id": object_id,
            "request": canonical,
        }
        if self.quotas is not None:
            existing = await to_thread.run_sync(self.store.get_job, row["id"])
            if existing is None or (
                existing["status"] in _REQUEUE_STATUSES and (existing["problem"] or {}).get("code") in _REQUEUE_CODES
            ):
                await to_thread.run_sync(self.quotas.check_jobs, tenant)
        job, created = await to_thread.run_sync(self.store.create_job, row)
        if created:
            await self.engine.submit(job)
        elif job["status"] in _REQUEUE_STATUSES and (job["problem"] or {}).get("code") in _REQUEUE_CODES:
            requeued = await to_thread.run_sync(
                lambda: self.store.update_job(
                    job["id"],
                    only_if=(job["status"],),
                    status=JobStatus.QUEUED,
                    progress=0.0,
                    progress_detail=None,
                    problem=None,
                    result=None,
                    crashes=0,
                )
            )
            fresh = await to_thread.run_sync(self.store.get_job, job["id"]) if requeued else None
            if fresh is not None:
                job = fresh
                await self.engine.submit(job)
                created = True
        return job, created

    async def get(self, tenant: str, job_id: str) -> dict[str, Any]:
        row = await to_thread.run_sync(self.store.get_job, job_id, tenant)
        if row is None:
            raise NotFound("not_found", f"no job {job_id!r}", {"job_id": job_id})
        return row

    async def wait(self, tenant: str, job_id: str, seconds: float) -> dict[str, Any]:
        """The job after waiting up to ``seconds`` for it to finish."""
        await self.get(tenant, job_id)
        if seconds > 0:
            await self.engine.wait(job_id, seconds)
        return await self.get(tenant, job_id)

    async def cancel(self, tenant: str, job_id: str) -> dict[str, Any]:
        row = await self.get(tenant, job_id)
        await self.engine.cancel(row)
        return await self.get(tenant, job_id)

    async def list(self, tenant: str, limit: int, cursor: str | None, status: str | None) -> JobList:
        try:
            rows, nxt = await to_thread.run_sync(self.store.list_jobs, tenant, limit, cursor, status)
        except ValueError as exc:
            raise ServiceError("invalid_cursor", str(exc), {"field": "cursor"}) from None
        return JobList(items=[to_job(r) for r in rows], next_cursor=nxt)
