"""The chaos soak: mixed requests of several tenants against the distributed mode under faults.

Everything runs on loopback and is started here: a fresh schema in the PostgreSQL database
``test`` and a Redis database of its own (``CHAOS_REDIS_URL``, emptied first), each behind a TCP proxy this module
can cut; a Dask scheduler and two single-threaded workers; two API replicas. A seeded schedule
SIGKILLs workers, SIGKILLs and restarts one API replica, and cuts Redis and PostgreSQL for a
few seconds each while the requests run. The request count and every wait are bounded.

Afterwards it checks what the issue asks and returns the figures:

* no job lost: every accepted job ends succeeded, failed with a code, or cancelled;
* no idempotent submit computed twice: a duplicate submit returns the same job id, and every
  attempt beyond a job's first is explained by a fault reaction in the replicas' logs
  (a worker lost, or a stale job resubmitted after a replica or the store went away);
* every succeeded answer equals the same request run on a clean embedded service
  (timings aside);
* no 5xx other than 503 with a documented code, and those only during an outage (plus a grace);
* recovery: seconds from the end of the last fault until both replicas are ready and a new
  job submitted through each succeeds (measured while the rest of the workload runs, so the
  new jobs queue behind its jobs).

``python -m bench.chaos --requests 2000`` runs the full soak and prints its table;
``tests/e2e/test_chaos.py`` runs a short one in the default test selection.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import re
import signal
import statistics
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx

from .proxy import Proxy
from .servers import embedded_service, free_port, running_process, wait_http

__all__ = ["SoakReport", "main", "run_soak"]

CHAOS_REDIS_URL = os.environ.get("CAGING_TEST_CHAOS_REDIS_URL", "redis://127.0.0.1:6379/14")
"""The Redis database the soak uses; it must serve nothing else (it is emptied first)."""
CHAOS_POSTGRES_URL = "postgresql://postgres@127.0.0.1:5432/test"
"""The database the soak makes its schema in (the proxy in front of it is what the outage cuts)."""
REDIS_PORT = 6379
POSTGRES_PORT = 5432

DOCUMENTED_503 = {"database_unavailable", "cache_unavailable", "scheduler_unavailable"}
OUTAGE_GRACE_S = 15.0
"""A 503 this long after an outage ended still counts as during it (pools reconnect, stale
connections are found dead on first use)."""
FINAL = ("succeeded", "failed", "cancelled")
QUOTA_ACTIVE_JOBS = 3

TENANTS = ("acme", "birch", "cobalt", "noisy")


# faults -----------------------------------------------------------------------
class Replica:
    """One ``caging serve`` that can be SIGKILLed and started again on the same port."""

    def __init__(self, name: str, env: dict[str, str], log: Path):
        self.name = name
        self.port = free_port()
        self.env = {**os.environ, **env, "CAGING_PORT": str(self.port)}
        self.log = log
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen[bytes] | None = None

    def start(self) -> None:
        with open(self.log, "ab") as fh:
            self.proc = subprocess.Popen([sys.executable, "-m", "caging_cli", "serve"], stdout=fh, stderr=subprocess.STDOUT,
                                         stdin=subprocess.DEVNULL, env=self.env, start_new_session=True)
        wait_http(self.url + "/readyz", self.proc, self.log)

    def kill(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(30)
        self.proc = None

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.kill()
        self.proc = None


def _worker_children(nanny: subprocess.Popen[bytes]) -> list[int]:
    import psutil

    try:
        return [c.pid for c in psutil.Process(nanny.pid).children()]
    except psutil.Error:
        return []


# workload ---------------------------------------------------------------------
def waist(k: float) -> list[list[float]]:
    """An I-beam outline scaled by ``k`` (waist 2k between flanges 4k wide)."""
    base = [[0, 0], [4, 0], [4, 1], [3, 1], [3, 2], [4, 2], [4, 3], [0, 3], [0, 2], [1, 2], [1, 1], [0, 1]]
    return [[x * k, y * k] for x, y in base]


def waist_grasp(k: float) -> dict[str, Any]:
    return {"finger1": {"point": [k, 1.5 * k]}, "finger2": {"point": [3 * k, 1.5 * k]}}


def wavy(n: int, seed: float) -> list[list[float]]:
    import numpy as np

    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.3 * np.sin(7 * t + seed) + 0.05 * np.cos(31 * t)
    return np.column_stack([r * np.cos(t), r * np.sin(t)]).tolist()


def _mesh() -> dict[str, Any]:
    from solver.spatial.synthetic import crater_bipyramid

    m = crater_bipyramid(7, 9, 1.0, 2.0, 1.0, 2.0, (0.0, 0.13, 0.37))
    return {"type": "mesh", "vertices": m.vertices.tolist(), "faces": m.faces.tolist()}


GRASP3D = {"finger1": {"point": [0.05, 0.02, 1.1]}, "finger2": {"point": [0.0, -0.03, -1.1]}, "snap_tolerance": 0.2}
OP_WEIGHTS = {"new_object": 10, "cage2d_job": 22, "cached_query": 20, "grasps": 8, "robust3_job": 7, "cage3d_job": 4,
              "duplicate": 10, "cancel": 5, "poll": 6, "noisy_burst": 8}


# the run ----------------------------------------------------------------------
@dataclass
class Call:
    t: float
    tenant: str
    op: str
    status: int
    code: str | None
    seconds: float


@dataclass
class SoakReport:
    """What the soak measured (``rows()`` is the table)."""

    requests: int = 0
    seconds: float = 0.0
    faults: list[tuple[float, str]] = field(default_factory=list)
    outages: list[tuple[float, float, str]] = field(default_factory=list)
    calls: list[Call] = field(default_factory=list)
    jobs_accepted: int = 0
    jobs_lost: list[str] = field(default_factory=list)
    jobs_by_status: dict[str, int] = field(default_factory=dict)
    failed_codes: dict[str, int] = field(default_factory=dict)
    duplicate_submits: int = 0
    duplicate_id_mismatches: int = 0
    unexplained_reruns: list[str] = field(default_factory=list)
    explained_reruns: int = 0
    answers_compared: int = 0
    mismatches: list[str] = field(default_factory=list)
    bad_5xx: list[Call] = field(default_factory=list)
    documented_503: int = 0
    rerouted: int = 0
    recovery_s: float = float("nan")
    quiet_cached_ms: tuple[float, float] = (float("nan"), float("nan"))
    quiet_cached_ms_noisy_limited: tuple[float, float] = (float("nan"), float("nan"))
    noisy_quota_429: int = 0

    def ok(self) -> bool:
        return not (self.jobs_lost or self.duplicate_id_mismatches or self.unexplained_reruns or self.mismatches or self.bad_5xx)

    def rows(self) -> list[tuple[str, str]]:
        kinds: dict[str, int] = {}
        for _, what in self.faults:
            kinds[what] = kinds.get(what, 0) + 1
        return [
            ("requests (HTTP calls of the workload)", f"{self.requests}"),
            ("wall time of the workload, s", f"{self.seconds:.1f}"),
            ("faults injected", ", ".join(f"{n} {k}" for k, n in sorted(kinds.items()))),
            ("faults that started while the workload ran", f"{sum(t < self.seconds for t, _ in self.faults)} of {len(self.faults)}"),
            ("fault timeline, s into the workload (start-end)", ", ".join(f"{k} {a:.0f}-{b:.0f}" for a, b, k in self.outages)),
            ("jobs accepted", f"{self.jobs_accepted}"),
            ("jobs by final status", ", ".join(f"{k} {v}" for k, v in sorted(self.jobs_by_status.items()))),
            ("failed jobs by code", ", ".join(f"{k} {v}" for k, v in sorted(self.failed_codes.items())) or "-"),
            ("jobs lost", f"{len(self.jobs_lost)}"),
            ("duplicate submits / other job id", f"{self.duplicate_submits} / {self.duplicate_id_mismatches}"),
            ("re-runs explained by a fault / unexplained (computed twice)", f"{self.explained_reruns} / {len(self.unexplained_reruns)}"),
            ("answers compared with a clean service / mismatches", f"{self.answers_compared} / {len(self.mismatches)}"),
            ("documented 503 during outages / other 5xx", f"{self.documented_503} / {len(self.bad_5xx)}"),
            ("requests rerouted while a replica was down", f"{self.rerouted}"),
            ("quota 429 of the noisy tenant", f"{self.noisy_quota_429}"),
            ("quiet tenants' cached queries p50 / p95 ms (all)", "{:.1f} / {:.1f}".format(*self.quiet_cached_ms)),
            ("same while the noisy tenant was at its quota", "{:.1f} / {:.1f}".format(*self.quiet_cached_ms_noisy_limited)),
            ("recovery after the last fault, s", f"{self.recovery_s:.1f}"),
        ]


class _Driver:
    def __init__(self, replicas: list[Replica], keys: dict[str, str], seed: int, requests: int):
        self.replicas = replicas
        self.keys = keys
        self.rngs = {t: random.Random(f"{seed}-{t}") for t in TENANTS}
        self.budget = requests
        self.lock = threading.Lock()
        self.sent = 0
        self.t0 = time.monotonic()
        self.report = SoakReport()
        self.objects: dict[str, list[tuple[str, Any]]] = {t: [] for t in TENANTS}   # tenant -> [(id, meta)]
        self.geometry: dict[str, dict[str, Any]] = {}                             # object id -> create body
        self.jobs: dict[str, dict[str, Any]] = {}                                 # job id -> {tenant, body}
        self.bodies: dict[tuple[str, str], str] = {}                              # (tenant, body json) -> job id
        self.cached_answers: list[tuple[str, dict[str, Any], dict[str, Any]]] = []  # (tenant, body, result)
        self.clients = [httpx.Client(base_url=r.url, timeout=60) for r in replicas]
        self.noisy_limited: list[tuple[float, float]] = []

    def close(self) -> None:
        for c in self.clients:
            c.close()

    def now(self) -> float:
        return time.monotonic() - self.t0

    def take(self, n: int = 1) -> bool:
        with self.lock:
            if self.sent + n > self.budget:
                return False
            self.sent += n
            return True

    def call(self, tenant: str, op: str, method: str, url: str, **kw: Any) -> httpx.Response | None:
        """One request on a live replica (the other one if the first refuses the connection)."""
        headers = {"X-API-Key": self.keys[tenant]}
        order = self.rngs[tenant].sample(range(len(self.clients)), len(self.clients))
        for n, i in enumerate(order):
            t = time.monotonic()
            try:
                r = self.clients[i].request(method, url, headers=headers, **kw)
            except httpx.TransportError:
                with self.lock:
                    self.report.rerouted += 1
                if n + 1 < len(order):
                    continue
                time.sleep(0.5)
                return None
            code = None
            if r.headers.get("content-type", "").startswith("application/problem+json"):
                code = r.json().get("code")
            with self.lock:
                self.report.calls.append(Call(self.now(), tenant, op, r.status_code, code, time.monotonic() - t))
            if r.status_code in (429, 503):
                # A well-behaved client backs off (Retry-After, at most a second here).
                time.sleep(min(1.0, float(r.headers.get("retry-after", 0.5))))
            return r
        return None

    def _accepted(self, tenant: str, body: dict[str, Any], r: httpx.Response | None) -> None:
        if r is None or r.status_code not in (200, 202):
            return
        job = r.json()
        key = (tenant, json.dumps(body, sort_keys=True))
        with self.lock:
            self.jobs.setdefault(job["id"], {"tenant": tenant, "body": body})
            if key in self.bodies and self.bodies[key] != job["id"]:
                self.report.duplicate_id_mismatches += 1
            self.bodies.setdefault(key, job["id"])

    def _pick(self, tenant: str, kind: str) -> tuple[str, Any] | None:
        pool = [o for o in self.objects[tenant] if o[1][0] == kind]
        return self.rngs[tenant].choice(pool) if pool else None

    def _register(self, tenant: str, body: dict[str, Any], meta: tuple[str, Any]) -> str | None:
        if not self.take():
            return None
        r = self.call(tenant, "new_object", "POST", "/v1/objects", json=body)
        if r is not None and r.status_code in (200, 201):
            oid = r.json()["id"]
            with self.lock:
                self.geometry[oid] = body
                self.objects[tenant].append((oid, meta))
            return oid
        return None

    def _submit(self, tenant: str, body: dict[str, Any], op: str) -> httpx.Response | None:
        if not self.take():
            return None
        r = self.call(tenant, op, "POST", "/v1/jobs", json=body)
        self._accepted(tenant, body, r)
        return r

    def step(self, tenant: str) -> None:
        rng = self.rngs[tenant]
        op = rng.choices(list(OP_WEIGHTS), weights=list(OP_WEIGHTS.values()))[0]
        if tenant == "noisy":
            op = "noisy_burst"
        elif op == "noisy_burst":
            op = "cached_query"
        if op == "new_object" or not self.objects[tenant]:
            choice = rng.random()
            if choice < 0.7:
                k = round(rng.uniform(0.5, 9.5), 2)
                self._register(tenant, {"type": "polygon", "vertices": waist(k)}, ("waist", k))
            elif choice < 0.9:
                k = round(rng.uniform(0.5, 3.0), 2)
                self._register(tenant, {"type": "polygon", "vertices": [[0, 0], [4 * k, 0], [2 * k, 3 * k]]}, ("triangle", k))
            else:
                self._register(tenant, _mesh(), ("mesh", None))
            return
        if op in ("cage2d_job", "cached_query", "grasps", "duplicate", "cancel"):
            picked = self._pick(tenant, "waist")
            if picked is None:
                self._register(tenant, {"type": "polygon", "vertices": waist(2.0)}, ("waist", 2.0))
                return
            oid, (_, k) = picked
        if op == "cage2d_job":
            self._submit(tenant, {"kind": "cage2d", "object_id": oid, "grasp": waist_grasp(k)}, op)
        elif op == "cached_query":
            if not self.take():
                return
            body = {"object_id": oid, "grasp": waist_grasp(k)}
            r = self.call(tenant, op, "POST", "/v1/cage2d", json=body)
            if r is not None and r.status_code == 200:
                with self.lock:
                    self.cached_answers.append((tenant, body, r.json()))
            elif r is not None and r.status_code == 202:
                self._accepted(tenant, {"kind": "cage2d", **body}, r)
        elif op == "grasps":
            if self.take():
                r = self.call(tenant, op, "GET", f"/v1/objects/{oid}/grasps")
                if r is not None and r.status_code == 202:
                    self._accepted(tenant, {"kind": "grasps2d", "object_id": oid}, r)
        elif op == "robust3_job":
            picked = self._pick(tenant, "triangle")
            if picked is None:
                self._register(tenant, {"type": "polygon", "vertices": [[0, 0], [4, 0], [2, 3]]}, ("triangle", 1.0))
                return
            oid, (_, k) = picked
            self._submit(tenant, {"kind": "robust3", "object_id": oid, "triads": [[0, 1, 2]],
                                  "shapes": [[2.5 * k, 2.5 * k, 2.5 * k]], "grid": {"resolution": 8}}, op)
        elif op == "cage3d_job":
            picked = self._pick(tenant, "mesh")
            if picked is None:
                self._register(tenant, _mesh(), ("mesh", None))
                return
            self._submit(tenant, {"kind": "cage3d", "object_id": picked[0], "grasp": GRASP3D,
                                  "options": {"trace": rng.random() < 0.5}}, op)
        elif op == "duplicate":
            body = {"kind": "cage2d", "object_id": oid, "grasp": waist_grasp(k)}
            n = rng.randint(2, 3)
            if not self.take(n):
                return
            with ThreadPoolExecutor(n) as pool:
                rs = list(pool.map(lambda _: self.call(tenant, op, "POST", "/v1/jobs", json=body), range(n)))
            ids = {r.json()["id"] for r in rs if r is not None and r.status_code in (200, 202)}
            with self.lock:
                self.report.duplicate_submits += n
                if len(ids) > 1:
                    self.report.duplicate_id_mismatches += 1
            for r in rs:
                self._accepted(tenant, body, r)
        elif op == "cancel":
            seed = round(rng.uniform(0, 6.28), 3)
            big = {"type": "polygon", "vertices": wavy(1200, seed)}
            oid = self._register(tenant, big, ("wavy", seed))
            if oid is None:
                return
            body = {"kind": "grasps2d", "object_id": oid}
            r = self._submit(tenant, body, op)
            if r is not None and r.status_code in (200, 202) and self.take():
                time.sleep(rng.uniform(0.0, 0.5))
                d = self.call(tenant, op, "DELETE", r.headers["location"])
                if d is not None and d.status_code == 204:  # it had finished already: deleted
                    with self.lock:
                        self.jobs[r.json()["id"]]["deleted"] = True
        elif op == "poll":
            with self.lock:
                mine = [j for j, v in self.jobs.items() if v["tenant"] == tenant]
            if mine and self.take():
                self.call(tenant, op, "GET", f"/v1/jobs/{rng.choice(mine)}")
        elif op == "noisy_burst":
            seeds = [round(rng.uniform(0, 6.28), 4) for _ in range(QUOTA_ACTIVE_JOBS + 2)]
            for s in seeds:
                oid = self._register(tenant, {"type": "polygon", "vertices": wavy(400, s)}, ("wavy", s))
                if oid is None:
                    return
                r = self._submit(tenant, {"kind": "grasps2d", "object_id": oid}, op)
                if r is not None and r.status_code == 429 and r.json().get("code") == "quota_active_jobs":
                    with self.lock:
                        self.report.noisy_quota_429 += 1
                        self.noisy_limited.append((self.now() - 1.0, self.now() + 1.0))

    def run_tenant(self, tenant: str, deadline: float) -> None:
        while self.sent < self.budget and time.monotonic() < deadline:
            self.step(tenant)


def _fault_schedule(rng: random.Random) -> list[tuple[float, str]]:
    """At which fraction of the requests sent each fault starts: two worker kills, one API
    restart, one Redis outage and one PostgreSQL outage, in a seeded order, spread over the
    first three quarters of the workload."""
    kinds = ["worker_kill", "worker_kill", "api_restart", "redis_outage", "postgres_outage"]
    rng.shuffle(kinds)
    slots = len(kinds)
    return [(0.75 * (i + 0.3 + 0.4 * rng.random()) / slots, k) for i, k in enumerate(kinds)]


def _strip_timing(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _strip_timing(v) for k, v in value.items() if k != "elapsed_s"}
    if isinstance(value, list):
        return [_strip_timing(v) for v in value]
    return value


def _explained_attempts(logs: list[Path]) -> dict[str, int]:
    """job id -> attempts beyond the first that the replicas' logs explain."""
    out: dict[str, int] = {}
    pattern = re.compile(r"resubmitting (?:unfinished|stale) job|worker lost during job")
    for path in logs:
        for line in path.read_text(errors="replace").splitlines():
            if not line.startswith("{") or not pattern.search(line):
                continue
            with contextlib.suppress(ValueError):
                rec = json.loads(line)
                if rec.get("job_id"):
                    out[rec["job_id"]] = out.get(rec["job_id"], 0) + 1
    return out


@contextlib.contextmanager
def _postgres_schema() -> Iterator[str]:
    """A fresh schema in the database ``test`` (as the end-to-end tests use), dropped on exit."""
    import psycopg

    name = f"chaos_{os.getpid()}_{random.SystemRandom().getrandbits(32):08x}"
    with psycopg.connect(CHAOS_POSTGRES_URL, autocommit=True) as conn:
        conn.execute(f'CREATE SCHEMA "{name}"')
    try:
        yield name
    finally:
        with psycopg.connect(CHAOS_POSTGRES_URL, autocommit=True) as conn:
            conn.execute(f'DROP SCHEMA IF EXISTS "{name}" CASCADE')


@contextlib.contextmanager
def _stack(workdir: Path, keys_env: str) -> Iterator[tuple[list[Replica], list[subprocess.Popen[bytes]], Proxy, Proxy]]:
    import redis

    redis.Redis.from_url(CHAOS_REDIS_URL).flushdb()
    db_index = CHAOS_REDIS_URL.rsplit("/", 1)[-1]
    with _postgres_schema() as schema, contextlib.ExitStack() as stack:
        pg, rd = Proxy(POSTGRES_PORT).start(), Proxy(REDIS_PORT).start()
        stack.callback(pg.cut)
        stack.callback(rd.cut)
        db_proxied = f"postgresql+psycopg://postgres@127.0.0.1:{pg.port}/test?options=-csearch_path%3D{schema}"
        shared = {"CAGING_DATABASE_URL": db_proxied, "CAGING_CACHE_URL": f"redis://127.0.0.1:{rd.port}/{db_index}"}
        sched_port = free_port()
        address = f"tcp://127.0.0.1:{sched_port}"
        stack.enter_context(running_process(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(sched_port),
             "--dashboard-address", f"127.0.0.1:{free_port()}"],
            workdir / "scheduler.log", {"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"}))
        nannies = [stack.enter_context(running_process(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "1", "--nthreads", "1",
             "--no-dashboard", "--preload", "service.preload", "--name", f"chaos-worker-{i}"],
            workdir / f"worker-{i}.log", shared)) for i in range(2)]
        env = {**shared, "CAGING_SCHEDULER_ADDRESS": address, "CAGING_API_KEYS": keys_env, "CAGING_HOST": "127.0.0.1",
               "CAGING_QUOTA_ACTIVE_JOBS": str(QUOTA_ACTIVE_JOBS), "CAGING_RATE_LIMIT_PER_S": "1000",
               "CAGING_RATE_BURST": "2000", "CAGING_JOB_MAX_ATTEMPTS": "4"}
        replicas = [Replica(f"api-{i}", env, workdir / f"api-{i}.log") for i in range(2)]
        for r in replicas:
            stack.callback(r.stop)
        with ThreadPoolExecutor(len(replicas)) as pool:
            list(pool.map(Replica.start, replicas))
        yield replicas, nannies, pg, rd


def _inject(kind: str, replicas: list[Replica], nannies: list[subprocess.Popen[bytes]], pg: Proxy, rd: Proxy,
            rng: random.Random, outage_s: float) -> tuple[float, float]:
    """Run one fault; returns (start, end) on the monotonic clock."""
    start = time.monotonic()
    if kind == "worker_kill":
        pids = [p for n in nannies for p in _worker_children(n)]
        if pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(rng.choice(pids), signal.SIGKILL)
    elif kind == "api_restart":
        victim = replicas[rng.randrange(len(replicas))]
        victim.kill()
        victim.start()
    elif kind == "redis_outage":
        rd.cut()
        time.sleep(outage_s)
        rd.start()
    elif kind == "postgres_outage":
        pg.cut()
        time.sleep(outage_s)
        pg.start()
    return start, time.monotonic()


def _wait_all(driver: _Driver, deadline: float) -> dict[str, dict[str, Any]]:
    final: dict[str, dict[str, Any]] = {}
    pending = list(driver.jobs)
    while pending and time.monotonic() < deadline:
        still = []
        for jid in pending:
            tenant = driver.jobs[jid]["tenant"]
            try:
                r = driver.clients[0].get(f"/v1/jobs/{jid}", params={"wait": 2}, headers={"X-API-Key": driver.keys[tenant]})
            except httpx.TransportError:
                still.append(jid)
                continue
            if r.status_code == 404 and driver.jobs[jid].get("deleted"):
                final[jid] = {"id": jid, "status": "deleted after finishing", "attempts": 1}
                continue
            job = r.json() if r.status_code == 200 else None
            if job is not None and job["status"] in FINAL:
                final[jid] = job
            else:
                still.append(jid)
        pending = still
    return final


def _recovery(driver: _Driver, since: float, deadline: float) -> float:
    """Seconds from ``since`` until both replicas are ready and a new job succeeds through each."""
    k = round(random.Random(since).uniform(10.0, 11.0), 3)
    headers = {"X-API-Key": driver.keys["acme"]}
    body_obj = {"type": "polygon", "vertices": waist(k)}
    for client in driver.clients:
        while time.monotonic() < deadline:
            try:
                if client.get("/readyz").status_code == 200:
                    oid = client.post("/v1/objects", json=body_obj, headers=headers).json()["id"]
                    r = client.post("/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": waist_grasp(k)}, headers=headers)
                    if r.status_code in (200, 202):
                        job = client.get(r.headers["location"], params={"wait": 20}, headers=headers).json()
                        if job["status"] == "succeeded":
                            break
            except (httpx.HTTPError, ValueError, KeyError):
                pass
            time.sleep(0.2)
        k += 0.001
        body_obj = {"type": "polygon", "vertices": waist(k)}
    return time.monotonic() - since


def _compare_on_clean_service(driver: _Driver, final: dict[str, dict[str, Any]], workdir: Path, limit: int | None) -> None:
    """Run every distinct succeeded request again on a fresh embedded service; record mismatches."""
    report = driver.report
    distinct: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {}
    for job in final.values():
        if job["status"] == "succeeded":
            distinct.setdefault(json.dumps(job["request"], sort_keys=True), (job["request"], job["result"]))
    for _, body, result in driver.cached_answers:
        req = {"kind": "cage2d", **body}
        distinct.setdefault(json.dumps(req, sort_keys=True) + "#sync", (req | {"_sync": True}, result))
    items = list(distinct.values())[:limit]
    clean_dir = workdir / "clean"
    clean_dir.mkdir(exist_ok=True)
    with embedded_service(clean_dir, {"CAGING_WORKERS": "2"}) as live, httpx.Client(base_url=live.base_url, timeout=120) as http:
        registered: set[str] = set()
        for req, expected in items:
            oid = req["object_id"]
            if oid not in registered:
                r = http.post("/v1/objects", json=driver.geometry[oid], headers=live.headers)
                assert r.status_code in (200, 201) and r.json()["id"] == oid, r.text
                registered.add(oid)
            if req.get("_sync"):
                body = {k: v for k, v in req.items() if k not in ("_sync", "kind")}
                r = http.post("/v1/cage2d", json=body, headers=live.headers)
                if r.status_code == 202:
                    r = http.get(r.headers["location"], params={"wait": 60}, headers=live.headers)
                    got = r.json().get("result")
                else:
                    got = r.json()
            else:
                r = http.post("/v1/jobs", json=req, headers=live.headers)
                got = http.get(r.headers["location"], params={"wait": 60}, headers=live.headers).json().get("result")
            report.answers_compared += 1
            if _strip_timing(got) != _strip_timing(expected):
                report.mismatches.append(f"{req['kind']} on {oid}")


def _percentiles(values: list[float]) -> tuple[float, float]:
    if len(values) < 2:
        return (values[0] * 1000, values[0] * 1000) if values else (float("nan"), float("nan"))
    qs = statistics.quantiles(values, n=20)
    return statistics.median(values) * 1000, qs[18] * 1000


def run_soak(workdir: Path, requests: int = 200, seed: int = 15, outage_s: float = 3.0, time_limit_s: float = 600.0,
             compare_limit: int | None = None) -> SoakReport:
    """Run the soak; every phase is bounded by ``time_limit_s`` overall.

    Parameters
    ----------
    workdir : Path
        Logs and the clean service's files.
    requests : int
        HTTP calls of the workload (the drain, the recovery probe and the comparison are extra).
    seed : int
        Seeds the workload and the fault schedule.
    outage_s : float
        Length of each Redis and PostgreSQL outage.
    """
    from service.keys import hash_key

    workdir.mkdir(parents=True, exist_ok=True)
    hard_deadline = time.monotonic() + time_limit_s
    keys = {t: f"chaos-{t}-{seed}-{os.getpid()}" for t in TENANTS}
    keys_env = ",".join(f"{hash_key(k)}:{t}" for t, k in keys.items())
    with _stack(workdir, keys_env) as (replicas, nannies, pg, rd):
        driver = _Driver(replicas, keys, seed, requests)
        report = driver.report
        report.requests = requests
        schedule = _fault_schedule(random.Random(seed + 1))
        fault_rng = random.Random(seed + 2)
        windows: list[tuple[float, float, str]] = []
        workload_done = threading.Event()

        def faults() -> None:
            for at, kind in schedule:
                while driver.sent < at * driver.budget and not workload_done.is_set() and time.monotonic() < hard_deadline:
                    time.sleep(0.05)
                start, end = _inject(kind, replicas, nannies, pg, rd, fault_rng, outage_s)
                windows.append((start - driver.t0, end - driver.t0, kind))
                report.faults.append((start - driver.t0, kind))
            # Probed while the rest of the workload runs: healthy again under load.
            report.recovery_s = _recovery(driver, time.monotonic(), hard_deadline)

        try:
            workload_deadline = hard_deadline - min(180.0, time_limit_s / 2)
            with ThreadPoolExecutor(len(TENANTS) + 1) as pool:
                fault_future = pool.submit(faults)
                futures = [pool.submit(driver.run_tenant, t, workload_deadline) for t in TENANTS]
                for f in futures:
                    f.result()
                report.seconds = driver.now()
                workload_done.set()  # faults not yet due (a workload cut short by its deadline) start now
                fault_future.result()
            report.outages = windows
            final = _wait_all(driver, min(hard_deadline, time.monotonic() + 120))
            report.jobs_accepted = len(driver.jobs)
            report.jobs_lost = [j for j in driver.jobs if j not in final]
            for job in final.values():
                report.jobs_by_status[job["status"]] = report.jobs_by_status.get(job["status"], 0) + 1
                if job["status"] == "failed":
                    code = (job.get("problem") or {}).get("code") or "no code"
                    report.failed_codes[code] = report.failed_codes.get(code, 0) + 1
            explained = _explained_attempts([r.log for r in replicas])
            for jid, job in final.items():
                extra = job["attempts"] - 1
                if extra > explained.get(jid, 0):
                    report.unexplained_reruns.append(jid)
                report.explained_reruns += min(max(extra, 0), explained.get(jid, 0))
            outage_windows = [(s, e) for s, e, k in windows if k in ("redis_outage", "postgres_outage", "api_restart")]
            for call in report.calls:
                if call.status < 500:
                    continue
                during = any(s - 1.0 <= call.t <= e + OUTAGE_GRACE_S for s, e in outage_windows)
                if call.status == 503 and call.code in DOCUMENTED_503 and during:
                    report.documented_503 += 1
                else:
                    report.bad_5xx.append(call)
            quiet = [c for c in report.calls if c.op == "cached_query" and c.tenant != "noisy" and c.status == 200]
            report.quiet_cached_ms = _percentiles([c.seconds for c in quiet])
            limited = [c.seconds for c in quiet if any(a <= c.t <= b for a, b in driver.noisy_limited)]
            report.quiet_cached_ms_noisy_limited = _percentiles(limited)
            _compare_on_clean_service(driver, final, workdir, compare_limit)
        finally:
            driver.close()
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=15)
    parser.add_argument("--time-limit", type=float, default=None, help="seconds the whole soak may take")
    parser.add_argument("--workdir", type=Path, default=Path(".chaos"))
    args = parser.parse_args(argv)
    limit = args.time_limit or 600.0 + args.requests * 0.6
    report = run_soak(args.workdir, args.requests, args.seed, time_limit_s=limit)
    print("| measure | value |\n|---|---|")
    for name, value in report.rows():
        print(f"| {name} | {value} |")
    for call in report.bad_5xx[:10]:
        print(f"unexpected {call.status} {call.code} at {call.t:.1f} s ({call.op})", file=sys.stderr)
    return 0 if report.ok() else 1


if __name__ == "__main__":
    sys.exit(main())
