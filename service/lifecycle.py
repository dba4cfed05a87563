"""Data lifecycle: deleting a tenant's objects and finished jobs, and the retention sweep.

* ``DELETE /v1/objects/{id}`` removes the tenant's registration and that tenant's jobs on the
  object (unfinished ones are cancelled first). Other tenants holding the same geometry keep
  theirs. When no tenant holds the object any more, the cache entries derived from it (merge
  trees, tunnel tables) are dropped, in the shared cache and in this process's memory.
* ``DELETE /v1/jobs/{id}`` of a finished job removes it (an unfinished one is cancelled, as
  before).
* With ``CAGING_RETENTION_S`` > 0, every ``CAGING_RETENTION_INTERVAL_S`` each API replica
  removes jobs finished longer ago than the retention age and cache entries nobody read or
  wrote for that long, and drops the entries of objects no tenant holds (a worker may write a
  tree after its object was deleted). Replicas sweeping at once do the same idempotent deletes.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Any

from anyio import to_thread

from schemas.jobs import JobStatus

from .answers import TreeAnswers
from .cache import Cache
from .engine import JobEngine
from .errors import NotFound, ServiceUnavailable
from .objects import ObjectService
from .settings import Settings
from .store import Store

__all__ = ["Lifecycle"]

log = logging.getLogger("caging.lifecycle")


class Lifecycle:
    """Deletes and the retention sweep of one app instance."""

    def __init__(
        self,
        settings: Settings,
        store: Store,
        cache: Cache,
        engine: JobEngine,
        objects: ObjectService,
        answers: TreeAnswers,
    ):
        self.settings = settings
        self.store = store
        self.cache = cache
        self.engine = engine
        self.objects = objects
        self.answers = answers
        self._task: asyncio.Task[Any] | None = None

    async def delete_object(self, tenant: str, object_id: str) -> None:
        """Remove ``tenant``'s object (404 if it has none) and its jobs; drop derived data if nobody holds it."""
        await to_thread.run_sync(self.objects.get, tenant, object_id)
        for job in await to_thread.run_sync(self.store.unfinished_jobs_of, tenant, object_id):
            await self.engine.cancel(job)
        gone = await to_thread.run_sync(self.store.delete_object, tenant, object_id)
        self.objects.forget(tenant, object_id)
        if not gone:
            raise NotFound("not_found", f"no object {object_id!r}", {"object_id": object_id})
        if not await to_thread.run_sync(self.store.object_held, object_id):
            await self._drop_derived(object_id)

    async def _drop_derived(self, object_id: str) -> None:
        self.answers.forget(object_id)
        try:
            dropped = await to_thread.run_sync(self.cache.drop_object, object_id)
        except ServiceUnavailable:
            log.warning(
                "cache unreachable; derived data of a deleted object is left to the retention sweep",
                extra={"object_id": object_id},
            )
            return
        log.info("derived data dropped", extra={"object_id": object_id, "entries": dropped})

    async def delete_job(self, tenant: str, job_id: str) -> bool:
        """Remove a finished job of ``tenant``; False when it is unfinished (the caller cancels it)."""
        row = await to_thread.run_sync(self.store.get_job, job_id, tenant)
        if row is None:
            raise NotFound("not_found", f"no job {job_id!r}", {"job_id": job_id})
        if row["status"] not in JobStatus.finished():
            return False
        if not await to_thread.run_sync(self.store.delete_finished_job, tenant, job_id):
            raise NotFound("not_found", f"no job {job_id!r}", {"job_id": job_id})
        return True

    def sweep(self) -> dict[str, int]:
        """One retention pass (blocking); returns what it removed."""
        age = self.settings.retention_s
        jobs = self.store.purge_finished_jobs(time.time() - age)
        entries = self.cache.sweep(age)
        cached = sorted(self.cache.cached_objects())
        held = self.store.held_objects(cached) if cached else set()
        orphans = [oid for oid in cached if oid not in held]
        for oid in orphans:
            entries += self.cache.drop_object(oid)
            self.answers.forget(oid)
        return {"jobs": jobs, "cache_entries": entries, "orphaned_objects": len(orphans)}

    def start(self) -> None:
        """Run the sweep in the background when retention is on."""
        if self.settings.retention_s > 0 and self._task is None:
            self._task = asyncio.create_task(self._loop())

    async def close(self) -> None:
        if self._task is not None:
            self._task.cancel()
            self._task = None

    async def _loop(self) -> None:
        while True:
            await asyncio.sleep(self.settings.retention_interval_s)
            try:
                removed = await to_thread.run_sync(self.sweep)
                log.info("retention sweep", extra=removed)
            except Exception as exc:  # a store or cache outage: try again next interval
                log.warning("retention sweep failed", extra={"error": repr(exc)})
