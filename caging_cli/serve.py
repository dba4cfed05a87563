"""``caging serve``: run the HTTP service with uvicorn; ``caging hash-key``: make an API key entry.

The service itself (uvicorn, FastAPI) loads only when a subcommand runs, so
``caging --help`` stays light.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["register", "serve", "hash_key"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``serve`` subcommand."""
    p = subparsers.add_parser("serve", help="run the HTTP service (settings from CAGING_* environment variables)")
    p.add_argument("--host", default=None, help="bind address (default CAGING_HOST or 127.0.0.1)")
    p.add_argument("--port", type=int, default=None, help="port (default CAGING_PORT or 8000)")
    p.add_argument("--log-level", default=None, help="log level (default CAGING_LOG_LEVEL or INFO)")
    p.add_argument(
        "--api-workers",
        type=int,
        default=None,
        help="API processes behind the one port (default CAGING_API_WORKERS or 1)",
    )
    p.set_defaults(handler=serve)
    h = subparsers.add_parser(
        "hash-key",
        help="make a new API key and print it with its CAGING_API_KEYS entry (sha256:<hex>:tenant)",
        description="Prints a new random key (give it to the client) and the entry to configure (only its hash). "
        "With --stdin, hashes the key read from standard input instead of making one.",
    )
    h.add_argument("tenant", help="the tenant the key acts as")
    h.add_argument("--stdin", action="store_true", help="hash the key read from standard input (one line)")
    h.set_defaults(handler=hash_key)


def serve(args: argparse.Namespace) -> int:
    """Start uvicorn on the app built from the environment (plus the flags)."""
    import uvicorn

    from service.auth import check_bind
    from service.settings import Settings

    flags = (("host", args.host), ("port", args.port), ("log_level", args.log_level), ("api_workers", args.api_workers))
    overrides = {k: v for k, v in flags if v is not None}
    try:
        settings = Settings(**overrides)
    except ValueError as exc:
        print(f"caging serve: error: {_first_error(exc)}", file=sys.stderr)
        return 2
    check_bind(settings)
    if settings.api_workers > 1:
        return _serve_processes(settings)
    from service.app import create_app

    app = create_app(settings)
    uvicorn.run(
        app,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level.lower(),
        access_log=False,
        timeout_graceful_shutdown=10,
    )
    return 0


def _first_error(exc: ValueError) -> str:
    """One line of a settings validation error: the field and what is wrong with it."""
    errors = getattr(exc, "errors", None)
    if callable(errors):
        first = errors()[0]
        name = "CAGING_" + "_".join(str(p) for p in first["loc"]).upper()
        return f"{name}: {first['msg']}"
    return str(exc).splitlines()[0]


def _serve_processes(settings: Any) -> int:
    """Run ``settings.api_workers`` uvicorn worker processes behind one port.

    What the processes share and what each keeps is on docs/deployment.md. In short: the
    embedded LocalCluster is started here, once, and every process connects to it as a client
    (one cluster per process would multiply the worker processes and their memory); the job
    store's tables are created here so that the processes do not race to create them; metrics
    are summed over the processes through a Prometheus multiprocess directory that lives as
    long as this command.
    """
    import contextlib
    import logging
    import os
    import tempfile
    import threading

    import uvicorn

    from service.engine import HEARTBEAT_S, SHARED_CLUSTER_ENV, embedded_cluster_options
    from service.logs import configure_logging
    from service.store import Store

    configure_logging(settings.log_level)
    log = logging.getLogger("caging.serve")
    try:
        Store(settings.database_url).ensure_schema()
    except Exception as exc:  # as in one process: the store may come up later; /readyz reports it meanwhile
        log.warning("job store not reachable at start", extra={"error": repr(exc)})
    env = {
        "CAGING_HOST": settings.host,
        "CAGING_PORT": str(settings.port),
        "CAGING_LOG_LEVEL": settings.log_level,
        "CAGING_API_WORKERS": str(settings.api_workers),
    }
    with contextlib.ExitStack() as stack:
        if not settings.scheduler_address:
            import dask
            from distributed import LocalCluster

            with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                cluster = stack.enter_context(LocalCluster(**embedded_cluster_options(settings)))
            env[SHARED_CLUSTER_ENV] = cluster.scheduler_address
            stop = threading.Event()
            keeper = threading.Thread(
                target=_keep_workers, args=(cluster, settings.workers, stop, HEARTBEAT_S, log), daemon=True
            )
            keeper.start()
            stack.callback(stop.set)
        env["PROMETHEUS_MULTIPROC_DIR"] = stack.enter_context(tempfile.TemporaryDirectory(prefix="caging-metrics-"))
        os.environ.update(env)
        log.info("starting API processes", extra={"processes": settings.api_workers, "port": settings.port})
        uvicorn.run(
            "service.app:create_app_from_env",
            factory=True,
            workers=settings.api_workers,
            host=settings.host,
            port=settings.port,
            log_level=settings.log_level.lower(),
            access_log=False,
            timeout_graceful_shutdown=10,
        )
    return 0


def _keep_workers(cluster: Any, want: int, stop: Any, period_s: float, log: Any) -> None:
    """Start replacements when the shared cluster has lost workers (what the engine does for its own cluster).

    A nanny whose worker is killed again while it restarts can give up, and the LocalCluster then
    drops it; without replacements queued jobs would wait forever.
    """
    while not stop.wait(period_s):
        try:
            have = len(cluster.workers)
            if have < want:
                log.warning("embedded cluster lost workers; starting replacements", extra={"have": have, "want": want})
                cluster.scale(want)
        except Exception as exc:  # the cluster is closing; the loop ends with the command
            log.warning("could not check the embedded cluster", extra={"error": repr(exc)})


def hash_key(args: argparse.Namespace) -> int:
    """Print ``key=<new key>`` and ``entry=sha256:<hex>:<tenant>`` (only the entry with ``--stdin``)."""
    from service import keys

    tenant = args.tenant.strip()
    if not tenant or "," in tenant:
        print("caging hash-key: error: the tenant must be non-empty and contain no comma", file=sys.stderr)
        return 2
    if args.stdin:
        key = sys.stdin.readline().rstrip("\r\n")
        if not key:
            print("caging hash-key: error: no key on standard input", file=sys.stderr)
            return 2
    else:
        key = keys.new_key()
        print(f"key={key}")
    print(f"entry={keys.hash_key(key)}:{tenant}")
    return 0
