"""Start the service and what it runs on, as real processes on loopback.

Used by the load benchmark (``bench/bench_load.py``) and the black-box contract tests
(``tests/contract``): both talk to a real ``caging serve`` over HTTP, in the embedded mode
(SQLite file, cache directory, LocalCluster started by the service) or the distributed mode
(PostgreSQL database, Redis cache, a Dask scheduler and workers started here).

Every process is started by this module and stopped by its own pid when its context exits.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Mapping

import httpx

__all__ = [
    "LiveService",
    "free_port",
    "running_process",
    "wait_http",
    "postgres_database",
    "empty_redis",
    "dask_cluster",
    "embedded_service",
    "distributed_service",
    "IBEAM",
    "IBEAM_GRASP",
    "IBEAM_ESCAPE_BOUNDS",
]

IBEAM = [[0, 0], [4, 0], [4, 1], [3, 1], [3, 2], [4, 2], [4, 3], [0, 3], [0, 2], [1, 2], [1, 1], [0, 1]]
"""An I-beam outline: a waist 2 wide between two flanges 4 wide. The black-box checks' query."""
IBEAM_GRASP = {"finger1": {"point": [1.0, 1.5]}, "finger2": {"point": [3.0, 1.5]}}
"""Two fingers squeezing the waist."""
IBEAM_ESCAPE_BOUNDS = (2.0, 4.0)
"""The escape opening lies in (2, 4]: closing below the waist width 2 is impossible, and
sliding both fingers out along a flange's inner edge and over its outer corners escapes at 4."""

START_TIMEOUT_S = 90.0
"""Longest wait for a process to answer on its port (a LocalCluster start included)."""

POSTGRES_ADMIN_URL = os.environ.get("CAGING_TEST_POSTGRES_ADMIN", "postgresql://postgres@127.0.0.1:5432/postgres")
"""A PostgreSQL role allowed to create databases (this machine: trust auth on loopback)."""

REDIS_URL = os.environ.get("CAGING_TEST_REDIS_URL", "redis://127.0.0.1:6379/11")
"""The Redis database the distributed mode caches in. It must serve nothing else: each
distributed start empties it, so that every run begins with a cold cache."""


@dataclass(frozen=True)
class LiveService:
    """A running ``caging serve``.

    Attributes
    ----------
    base_url : str
        ``http://127.0.0.1:<port>``.
    api_key : str
        A key of ``tenant``; send it as ``Authorization: Bearer <key>`` or ``X-API-Key``.
    tenant : str
        The tenant the key belongs to.
    mode : str
        ``embedded`` or ``distributed``.
    log_path : Path
        The service's combined stdout and stderr.
    """

    base_url: str
    api_key: str
    tenant: str
    mode: str
    log_path: Path

    @property
    def headers(self) -> dict[str, str]:
        """Request headers that authenticate as ``tenant``."""
        return {"Authorization": f"Bearer {self.api_key}"}


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _stop(proc: subprocess.Popen, grace_s: float = 15.0) -> None:
    """Stop a process group this module started: SIGTERM, then SIGKILL after ``grace_s``."""
    if proc.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, 15)
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, 9)
        proc.wait(timeout=grace_s)


@contextlib.contextmanager
def running_process(argv: list[str], log_path: Path, env: Mapping[str, str] | None = None) -> Iterator[subprocess.Popen]:
    """Run ``argv`` in its own process group with output to ``log_path``; stop it on exit.

    Its own group, so that stopping it also stops the worker processes it spawned.
    """
    log_path.parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "ab") as log:
        proc = subprocess.Popen(
            argv,
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env={**os.environ, **(env or {})},
            start_new_session=True,
        )
    try:
        yield proc
    finally:
        _stop(proc)


def wait_http(url: str, proc: subprocess.Popen, log_path: Path, timeout_s: float = START_TIMEOUT_S) -> None:
    """Poll ``url`` until it answers 200; fail early (with the log) if ``proc`` exits."""
    deadline = time.monotonic() + timeout_s
    last = "no answer"
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"{proc.args!r} exited with {proc.returncode}:\n{_tail(log_path)}")
        try:
            resp = httpx.get(url, timeout=2.0)
            if resp.status_code == 200:
                return
            last = f"HTTP {resp.status_code}: {resp.text[:200]}"
        except httpx.HTTPError as exc:
            last = repr(exc)
        time.sleep(0.25)
    raise RuntimeError(f"{url} not ready after {timeout_s:.0f} s ({last}):\n{_tail(log_path)}")


def _wait_port(port: int, proc: subprocess.Popen, log_path: Path, timeout_s: float = START_TIMEOUT_S) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"{proc.args!r} exited with {proc.returncode}:\n{_tail(log_path)}")
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=1.0):
            return
        time.sleep(0.25)
    raise RuntimeError(f"nothing listens on port {port} after {timeout_s:.0f} s:\n{_tail(log_path)}")


def _tail(path: Path, lines: int = 40) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return "(no log)"


@contextlib.contextmanager
def postgres_database(admin_url: str = POSTGRES_ADMIN_URL) -> Iterator[str]:
    """A fresh PostgreSQL database; yields its SQLAlchemy URL and drops it on exit."""
    import psycopg

    name = f"caging_live_{os.getpid()}_{secrets.token_hex(4)}"
    with psycopg.connect(admin_url, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    base = admin_url.rsplit("/", 1)[0].replace("postgresql://", "postgresql+psycopg://", 1)
    try:
        yield f"{base}/{name}"
    finally:
        with psycopg.connect(admin_url, autocommit=True) as conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def empty_redis(url: str = REDIS_URL) -> str:
    """Empty the harness's Redis database (``REDIS_URL``) and return its URL."""
    import redis

    redis.Redis.from_url(url).flushdb()
    return url


@contextlib.contextmanager
def dask_cluster(workdir: Path, n_workers: int = 2, env: Mapping[str, str] | None = None) -> Iterator[str]:
    """A ``dask scheduler`` and ``n_workers`` single-threaded ``dask worker`` processes.

    Yields the scheduler address (``tcp://127.0.0.1:<port>``). The workers get ``env`` (the
    service's ``CAGING_*`` settings), as workers on other machines would.
    """
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    sched_log = workdir / "scheduler.log"
    with contextlib.ExitStack() as stack:
        sched = stack.enter_context(
            running_process(
                [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                 "--port", str(port), "--dashboard-address", f"127.0.0.1:{free_port()}"],
                sched_log,
                # The service counts worker crashes itself (CAGING_JOB_MAX_ATTEMPTS).
                {"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"},
            )
        )
        _wait_port(port, sched, sched_log)
        for i in range(n_workers):
            stack.enter_context(
                running_process(
                    [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "1",
                     "--nthreads", "1", "--no-dashboard", "--preload", "service.preload", "--name", f"bench-worker-{i}"],
                    workdir / f"worker-{i}.log",
                    env,
                )
            )
        yield address


def _service_env(port: int, api_key: str, tenant: str, extra: Mapping[str, str] | None) -> dict[str, str]:
    return {
        "CAGING_HOST": "127.0.0.1",
        "CAGING_PORT": str(port),
        "CAGING_API_KEYS": f"{api_key}:{tenant}",
        **(extra or {}),
    }


@contextlib.contextmanager
def _serve(workdir: Path, mode: str, env: dict[str, str], tenant: str, api_key: str) -> Iterator[LiveService]:
    port = int(env["CAGING_PORT"])
    log_path = workdir / f"service-{mode}.log"
    argv = [sys.executable, "-m", "caging_cli", "serve"]
    with running_process(argv, log_path, env) as proc:
        wait_http(f"http://127.0.0.1:{port}/readyz", proc, log_path)
        yield LiveService(f"http://127.0.0.1:{port}", api_key, tenant, mode, log_path)


@contextlib.contextmanager
def embedded_service(workdir: Path, extra_env: Mapping[str, str] | None = None, tenant: str = "bench") -> Iterator[LiveService]:
    """``caging serve`` on its defaults: SQLite in ``workdir``, a cache directory, a LocalCluster."""
    api_key = secrets.token_urlsafe(16)
    env = _service_env(free_port(), api_key, tenant, {
        "CAGING_DATABASE_URL": f"sqlite:///{workdir / 'jobs.sqlite'}",
        "CAGING_CACHE_URL": str(workdir / "cache"),
        **(extra_env or {}),
    })
    with _serve(workdir, "embedded", env, tenant, api_key) as live:
        yield live


@contextlib.contextmanager
def distributed_service(
    workdir: Path, extra_env: Mapping[str, str] | None = None, n_workers: int = 2, tenant: str = "bench"
) -> Iterator[LiveService]:
    """``caging serve`` against a fresh PostgreSQL database, an emptied Redis database (``REDIS_URL``)
    and a Dask cluster started here."""
    api_key = secrets.token_urlsafe(16)
    with postgres_database() as db_url:
        shared = {"CAGING_DATABASE_URL": db_url, "CAGING_CACHE_URL": empty_redis(), **(extra_env or {})}
        with dask_cluster(workdir, n_workers, shared) as address:
            env = _service_env(free_port(), api_key, tenant, {**shared, "CAGING_SCHEDULER_ADDRESS": address})
            with _serve(workdir, "distributed", env, tenant, api_key) as live:
                yield live
