"""The HTTP service: FastAPI app, job engine, job store, cache, auth, settings.

Modules
-------
app          the application factory ``create_app(settings)``
settings     ``CAGING_*`` environment settings (pydantic-settings)
services     the container wiring the components below; ``deps`` holds the route aliases
routers/     thin HTTP routers (objects, jobs, cage2d, ops)
objects      object registration (parsing, limits, canonical form, storage)
hashing      canonical geometry and content-hash ids
jobs         job domain service (idempotent ids, listing, cancelling, waiting)
kinds        the job-kind registry (how a solver family plugs in)
kinds_*      the registered kinds (planar: cage2d, grasps2d)
engine       Dask submission, worker events, retries, resubmission, watchdog
tasks        what a Dask worker runs; ``sandbox`` forks it with its limits
store        SQLAlchemy job store (SQLite or PostgreSQL)
cache        derived-data cache (directory or Redis), npz/JSON only
answers      merge-tree lookups in the API process for the synchronous paths
auth         API keys, tenants, loopback rule, rate limit
problems     RFC 9457 problem responses and the error code catalogue
middleware   request ids, access logs, metrics timing, body limit
metrics, logs, render2d, preload

The command line (``caging serve`` among it) lives above this package, in :mod:`caging_cli`.
"""
