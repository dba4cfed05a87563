"""What a Dask worker runs for one job attempt.

:func:`run_job` takes a plain dict (no live objects, so any worker on any
machine can run it), looks the kind up in :mod:`service.kinds`, and runs it
in :func:`service.sandbox.run_sandboxed`. It reports ``running`` and progress
on the Dask event topic :data:`TOPIC`, stops early when the API writes the
job's cancel marker into the cache, and never raises for a job-level failure:
it returns ``{"status": "succeeded", "result", "events"}``,
``{"status": "failed", "problem"}`` or ``{"status": "cancelled"}``.
Only the loss of the worker itself surfaces to the API (as Dask's
``KilledWorker`` or a lost future).
"""

from __future__ import annotations

import time
from typing import Any

from solver.progress import reporting

from .cache import key, make_cache
from .kinds import RunContext, get_kind

__all__ = ["TOPIC", "run_job", "cancel_key", "ProgressRelay"]

TOPIC = "caging-jobs"


def cancel_key(job_id: str, attempt: int) -> str:
    """Cache key whose presence asks the workers to stop one attempt of ``job_id``."""
    return key("cancel", f"{job_id}-{attempt}")


def _emit(msg: dict[str, Any]) -> None:
    try:
        from distributed import get_worker

        get_worker().log_event(TOPIC, msg)
    except ValueError:
        pass  # not on a Dask worker (direct calls in tests): nobody to tell


class ProgressRelay:
    """Passes :mod:`solver.progress` reports of a job to its sandbox's progress pipe.

    Holds the whole state (phase, nodes) so that every message is complete; a
    new phase or fraction goes out at once, node counts at most every
    :data:`NODES_EVERY_S` seconds (a search reports hundreds per second).
    """

    NODES_EVERY_S = 0.5

    def __init__(self, send: Any):
        self.send = send
        self.phase: str | None = None
        self.nodes: int | None = None
        self.last = 0.0

    def __call__(self, *, phase: str | None, fraction: float | None, nodes: int | None) -> None:
        changed = fraction is not None or (phase is not None and phase != self.phase)
        self.phase = phase or self.phase
        self.nodes = nodes if nodes is not None else self.nodes
        now = time.monotonic()
        if changed or now - self.last >= self.NODES_EVERY_S:
            self.last = now
            self.send(fraction, phase=self.phase, nodes=self.nodes)


def run_job(payload: dict[str, Any]) -> dict[str, Any]:
    """Run one attempt of a job described by ``payload``.

    Parameters
    ----------
    payload : dict
        ``job_id, kind, object_id, geometry, request, cache_url, timeout_s,
        memory_mb`` (see :meth:`service.engine.JobEngine.payload`).
    """
    from .sandbox import run_sandboxed

    job_id = payload["job_id"]
    kind = get_kind(payload["kind"])
    cache_url = payload["cache_url"]
    parent_cache = make_cache(cache_url)
    started = time.time()
    _emit({"job_id": job_id, "status": "running", "progress": 0.0, "started_at": started})

    def body(progress: Any) -> dict[str, Any]:
        ctx = RunContext(payload["object_id"], make_cache(cache_url), progress, {})
        with reporting(ProgressRelay(progress)):
            result = kind.run(ctx, payload["geometry"], payload["request"])
        return {"result": result, "events": ctx.events}

    def stop() -> bool:
        try:
            return parent_cache.get(cancel_key(job_id, int(payload["attempt"]))) is not None
        except Exception:  # a cache outage must not kill the job; it only delays cancellation
            return False

    outcome = run_sandboxed(
        body,
        timeout_s=float(payload["timeout_s"]),
        memory_mb=int(payload["memory_mb"]),
        should_stop=stop,
        on_report=lambda msg: _emit({**msg, "job_id": job_id, "status": "running"}),
    )
    elapsed = time.time() - started
    if outcome["status"] == "ok":
        return {"status": "succeeded", **outcome["result"], "elapsed_s": elapsed}
    if outcome["status"] == "stopped":
        return {"status": "cancelled", "elapsed_s": elapsed}
    if outcome["status"] == "timeout":
        return {
            "status": "failed",
            "problem": {
                "code": "time_limit",
                "detail": f"the job ran longer than its {payload['timeout_s']:g} s wall-clock limit",
            },
            "elapsed_s": elapsed,
        }
    err = outcome["error"]
    return {
        "status": "failed",
        "problem": {
            "code": err["code"],
            "detail": err["message"],
            "location": err.get("location"),
            "expected": err.get("expected", False),
        },
        "elapsed_s": elapsed,
    }
