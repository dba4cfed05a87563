"""The job engine: Dask distributed behind a durable job store.

Dask is not a durable queue, so the store owns job state and the engine only
moves jobs along: :meth:`JobEngine.submit` hands a queued job to Dask,
worker events mark it running and report progress, and the future's outcome
is written back. Embedded mode starts a ``LocalCluster`` of worker processes
(under ``caging serve --api-workers N`` the command starts it once and every API process
connects to it, :data:`SHARED_CLUSTER_ENV`); scaled out, the same code connects to
``CAGING_SCHEDULER_ADDRESS``.

Durability rules
----------------
* While running, the engine touches its in-flight jobs every
  :data:`HEARTBEAT_S`. A queued or running job nobody touched for
  ``3 * HEARTBEAT_S`` (its replica went away, or this one restarted) is
  resubmitted: at start, and by the watchdog afterwards. Jobs are
  deterministic and keyed by content, so the rare duplicate run is harmless.
* A job whose worker dies (``KilledWorker``, lost future) is retried until
  ``job_max_attempts`` crashes, then fails with code ``worker_lost``. In the
  embedded cluster Dask's own ``allowed-failures`` is 0 so that every crash is
  counted here; a separate scheduler keeps its own retries on top.
"""

from __future__ import annotations

import asyncio
import json
import logging
import os
import time
from functools import partial
from typing import Any

from anyio import to_thread

from schemas.jobs import JobStatus
from solver import SOLVER_VERSION

from .cache import Cache
from .errors import ServiceUnavailable
from .metrics import Metrics
from .settings import Settings
from .store import Store
from .tasks import TOPIC, cancel_key, run_job

__all__ = ["JobEngine", "HEARTBEAT_S", "SHARED_CLUSTER_ENV", "embedded_cluster_options"]

HEARTBEAT_S = 2.0
SHARED_CLUSTER_ENV = "CAGING_EMBEDDED_SCHEDULER"
"""Where ``caging serve --api-workers N`` tells its API processes the address of the one embedded
LocalCluster it started for all of them (an internal variable, not a setting: with it, an
embedded-mode process connects to that cluster instead of starting its own)."""
log = logging.getLogger("caging.engine")


def embedded_cluster_options(settings: Settings) -> dict[str, Any]:
    """The ``LocalCluster`` keyword arguments of the embedded mode (run them under
    ``distributed.scheduler.allowed-failures: 0`` so that every crash is counted by the engine)."""
    return {
        "n_workers": settings.workers,
        "threads_per_worker": 1,
        "processes": True,
        "memory_limit": settings.worker_memory_limit,
        "dashboard_address": ":0",
        "silence_logs": logging.WARNING,
        "preload": ["service.preload"],
    }


class JobEngine:
    """Submits jobs to Dask and records what happens to them.

    Parameters
    ----------
    settings : Settings
    store : Store
    cache : Cache
        Where the cancel markers go (the workers read the same cache).
    metrics : Metrics
    """

    def __init__(self, settings: Settings, store: Store, cache: Cache, metrics: Metrics):
        self.settings = settings
        self.store = store
        self.cache = cache
        self.metrics = metrics
        self.cluster: Any = None
        self.client: Any = None
        self._futures: dict[str, Any] = {}
        self._attempt: dict[str, int] = {}
        self._waiters: dict[str, asyncio.Event] = {}
        self._running_since: dict[str, float] = {}
        self._tasks: set[asyncio.Task[Any]] = set()
        self._watchdog: asyncio.Task[Any] | None = None

    # lifecycle ---------------------------------------------------------------
    async def start(self) -> None:
        """Connect to (or start) the Dask cluster and resubmit unfinished jobs."""
        import dask
        from distributed import Client, LocalCluster

        address = self.settings.scheduler_address or os.environ.get(SHARED_CLUSTER_ENV)
        if address:
            self.client = await Client(address, asynchronous=True, timeout="10s")
        else:
            with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                self.cluster = await LocalCluster(**embedded_cluster_options(self.settings), asynchronous=True)
            self.client = await Client(self.cluster, asynchronous=True)
        self.client.subscribe_topic(TOPIC, self._on_event)
        await self.recover()
        self._watchdog = asyncio.create_task(self._watch())

    async def close(self) -> None:
        if self._watchdog is not None:
            self._watchdog.cancel()
        for t in list(self._tasks):
            t.cancel()
        if self.client is not None:
            await self.client.close()
        if self.cluster is not None:
            await self.cluster.close()

    def ready(self) -> None:
        """Raise :class:`ServiceUnavailable` unless the scheduler is connected."""
        if self.client is None or self.client.status != "running":
            raise ServiceUnavailable("scheduler_unavailable", "the Dask scheduler is not connected")

    async def recover(self) -> int:
        """Resubmit the unfinished jobs nobody is tending (not touched for ``3 * HEARTBEAT_S``).

        Jobs touched more recently belong to a live replica, or to this one if it
        restarted within seconds; the watchdog picks those up once they go stale.
        Returns how many were resubmitted.
        """
        stale = time.time() - 3 * HEARTBEAT_S
        count = 0
        for job in await to_thread.run_sync(self.store.unfinished_jobs):
            if job["id"] not in self._futures and job["updated_at"] < stale:
                log.info("resubmitting unfinished job", extra={"job_id": job["id"], "status": job["status"]})
                await self.submit(job)
                count += 1
        return count

    # submission --------------------------------------------------------------
    def payload(self, job: dict[str, Any], geometry: dict[str, Any], attempt: int) -> dict[str, Any]:
        """The plain dict a worker needs to run one attempt of ``job``."""
        return {
            "job_id": job["id"],
            "attempt": attempt,
            "kind": job["kind"],
            "object_id": job["object_id"],
            "geometry": geometry,
            "request": job["request"],
            "cache_url": self.settings.cache_url,
            "timeout_s": self.settings.job_timeout_s,
            "memory_mb": self.settings.job_memory_mb,
            "solver_version": SOLVER_VERSION,
        }

    async def submit(self, job: dict[str, Any]) -> None:
        """Hand a queued job (a store record) to Dask."""
        obj = await to_thread.run_sync(self.store.get_object, job["tenant"], job["object_id"])
        if obj is None:
            await self._finish(
                job["id"],
                job["kind"],
                "failed",
                problem={"code": "object_missing", "detail": "the job's object is gone"},
            )
            return
        attempt = await to_thread.run_sync(self.store.bump, job["id"], "attempts")
        payload = self.payload(job, obj["geometry"], attempt)
        try:
            future = self.client.submit(run_job, payload, key=f"caging-{job['id']}-{attempt}", pure=False, retries=0)
        except Exception as exc:  # scheduler gone: the job stays queued in the store; the watchdog resubmits it
            log.warning("submission failed; job left queued", extra={"job_id": job["id"], "error": repr(exc)})
            return
        self._futures[job["id"]] = future
        self._attempt[job["id"]] = attempt
        self._running_since.pop(job["id"], None)
        self.metrics.jobs_submitted.labels(kind=job["kind"]).inc()
        task = asyncio.create_task(self._track_logged(job["id"], job["kind"], future))
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def _track_logged(self, job_id: str, kind: str, future: Any) -> None:
        try:
            await self._track(job_id, kind, future)
        except ServiceUnavailable as exc:
            # The outcome could not be written; the job stays unfinished and the watchdog reruns it.
            log.warning("could not record a job outcome", extra={"job_id": job_id, "error": exc.message})

    async def _track(self, job_id: str, kind: str, future: Any) -> None:
        try:
            out = await future
        except asyncio.CancelledError:
            if self._futures.get(job_id) is future:
                self._futures.pop(job_id, None)
            raise
        except Exception as exc:  # KilledWorker, lost or cancelled future: the worker, not the job, failed
            if self._futures.get(job_id) is not future:
                return
            self._futures.pop(job_id, None)
            await self._worker_failed(job_id, kind, exc)
            return
        if self._futures.get(job_id) is future:
            self._futures.pop(job_id, None)
            self._running_since.pop(job_id, None)
        status = out.get("status")
        for what in out.get("events", {}).get("cache_hit", []):
            self.metrics.cache.labels(what=what, result="hit", where="worker").inc()
        for what in out.get("events", {}).get("cache_miss", []):
            self.metrics.cache.labels(what=what, result="miss", where="worker").inc()
        self.metrics.job_duration.labels(kind=kind, status=status).observe(float(out.get("elapsed_s", 0.0)))
        if status == "succeeded":
            await self._finish(job_id, kind, "succeeded", result=out["result"])
        elif status == "cancelled":
            await self._finish(
                job_id, kind, "cancelled", problem={"code": "cancelled", "detail": "the job was cancelled"}
            )
        else:
            await self._finish(job_id, kind, "failed", problem=out.get("problem") or {"code": "job_error"})

    async def _worker_failed(self, job_id: str, kind: str, exc: Exception) -> None:
        job = await to_thread.run_sync(self.store.get_job, job_id)
        if job is None or job["status"] in JobStatus.finished():
            return
        crashes = await to_thread.run_sync(self.store.bump, job_id, "crashes")
        log.warning("worker lost during job", extra={"job_id": job_id, "crashes": crashes, "error": repr(exc)})
        if crashes >= self.settings.job_max_attempts:
            await self._finish(
                job_id,
                kind,
                "failed",
                problem={
                    "code": "worker_lost",
                    "detail": f"the worker running this job died {crashes} times ({type(exc).__name__}); giving up",
                },
            )
            return
        await to_thread.run_sync(
            lambda: self.store.update_job(
                job_id, only_if=JobStatus.unfinished(), status="queued", progress=0.0, progress_detail=None
            )
        )
        await self.submit(job)

    async def _finish(
        self, job_id: str, kind: str, status: str, result: Any = None, problem: dict[str, Any] | None = None
    ) -> None:
        now = time.time()
        values: dict[str, Any] = {"status": status, "finished_at": now}
        if status == "succeeded":
            values.update(result=result, progress=1.0, problem=None)
        else:
            values.update(problem=problem)
        changed = await to_thread.run_sync(
            lambda: self.store.update_job(job_id, only_if=JobStatus.unfinished(), **values)
        )
        if changed:
            self.metrics.jobs_finished.labels(kind=kind, status=status).inc()
            log.info("job finished", extra={"job_id": job_id, "status": status, "code": (problem or {}).get("code")})
        self._notify(job_id)

    def _on_event(self, event: Any) -> None:
        _, msg = event
        job_id = msg.get("job_id")
        if not isinstance(job_id, str):
            return
        values: dict[str, Any] = {"status": "running"}
        if msg.get("progress") is not None:
            values["progress"] = min(max(float(msg["progress"]), 0.0), 0.99)
        if "phase" in msg or "nodes" in msg:
            values["progress_detail"] = json.dumps({"phase": msg.get("phase"), "nodes": msg.get("nodes")})
        if "started_at" in msg:
            values["progress_detail"] = None  # a new attempt: what the last one said is stale
            values["started_at"] = float(msg["started_at"])
            if job_id in self._futures:
                self._running_since[job_id] = time.monotonic()
        task = asyncio.ensure_future(
            to_thread.run_sync(lambda: self.store.update_job(job_id, only_if=JobStatus.unfinished(), **values))
        )
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    # cancellation and waiting -------------------------------------------------
    async def cancel(self, job: dict[str, Any]) -> bool:
        """Cancel an unfinished job; returns False if it had already finished."""
        changed = await to_thread.run_sync(
            lambda: self.store.update_job(
                job["id"],
                only_if=JobStatus.unfinished(),
                status="cancelled",
                finished_at=time.time(),
                problem={"code": "cancelled", "detail": "cancelled by the client"},
            )
        )
        if not changed:
            return False
        attempt = self._attempt.get(job["id"], job["attempts"])
        await to_thread.run_sync(self.cache.put, cancel_key(job["id"], attempt), b"1")
        future = self._futures.pop(job["id"], None)
        if future is not None:
            await future.cancel()
        self.metrics.jobs_finished.labels(kind=job["kind"], status="cancelled").inc()
        self._notify(job["id"])
        return True

    def _notify(self, job_id: str) -> None:
        event = self._waiters.pop(job_id, None)
        if event is not None:
            event.set()

    async def wait(self, job_id: str, timeout_s: float) -> None:
        """Return when ``job_id`` finishes or ``timeout_s`` passes (checks the store each second)."""
        deadline = time.monotonic() + timeout_s
        while True:
            # Register before reading so that a finish in between still wakes us.
            event = self._waiters.setdefault(job_id, asyncio.Event())
            job = await to_thread.run_sync(self.store.get_job, job_id)
            if job is None or job["status"] in JobStatus.finished():
                return
            left = deadline - time.monotonic()
            if left <= 0:
                return
            try:
                await asyncio.wait_for(event.wait(), timeout=min(left, 1.0))
            except TimeoutError:
                pass

    # watchdog ---------------------------------------------------------------
    async def _watch(self) -> None:
        while True:
            await asyncio.sleep(HEARTBEAT_S)
            try:
                await self._heartbeat()
            except Exception as exc:  # keep watching through a store outage
                log.warning("watchdog pass failed", extra={"error": repr(exc)})

    async def _heartbeat(self) -> None:
        if self.cluster is not None and len(self.cluster.workers) < self.settings.workers:
            # A nanny whose worker is killed again while it restarts can give up; the
            # LocalCluster then drops it. Start replacements so queued jobs do not wait forever.
            log.warning(
                "embedded cluster lost workers; starting replacements",
                extra={"have": len(self.cluster.workers), "want": self.settings.workers},
            )
            self.cluster.scale(self.settings.workers)
        overdue = self.settings.job_timeout_s + self.settings.job_overdue_grace_s
        for job_id in list(self._futures):
            since = self._running_since.get(job_id)
            if since is not None and time.monotonic() - since > overdue:
                # The sandbox kills an attempt at its limit; a worker that cannot even do that is hung.
                future = self._futures.pop(job_id)
                self._running_since.pop(job_id, None)
                await future.cancel()
                kind = (await to_thread.run_sync(self.store.get_job, job_id) or {}).get("kind", "unknown")
                await self._finish(
                    job_id,
                    kind,
                    "failed",
                    problem={
                        "code": "time_limit",
                        "detail": f"no answer from the worker {overdue:g} s after the job started",
                    },
                )
                continue
            await to_thread.run_sync(partial(self.store.update_job, job_id, only_if=JobStatus.unfinished()))
        stale = time.time() - 3 * HEARTBEAT_S
        for job in await to_thread.run_sync(self.store.unfinished_jobs):
            if job["id"] not in self._futures and job["updated_at"] < stale:
                log.info("resubmitting stale job", extra={"job_id": job["id"]})
                await self.submit(job)
