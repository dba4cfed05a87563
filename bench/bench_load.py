"""Load benchmark of the HTTP service on loopback: latency, throughput and errors.

Starts ``caging serve`` itself, in the embedded mode (SQLite, cache directory, LocalCluster)
and the distributed mode (PostgreSQL, Redis, a Dask scheduler and workers started here), and
drives it with an asyncio httpx client. Every scenario sends a bounded number of requests
and stops by itself. Scenarios:

cached
    ``POST /v1/cage2d`` on the wrench outline for grasps whose answer is already cached
    (each target is solved once before the clock starts).
grasps
    ``GET /v1/objects/{id}/grasps`` of the wrench (merge tree cached).
new-jobs
    ``POST /v1/jobs`` of a polygon never seen before (the 12-vertex I-beam scaled by a fresh
    factor), then a long poll until it finishes. Latency is submit-to-finished.
mixed
    90 % cached queries, 10 % new-job submissions, interleaved; the new jobs are then
    awaited (their completion counts in the error rate, not in the latency).

The per-tenant rate limit is raised for the run (the benchmark measures the service, not
its limiter); everything else is the service's default configuration.

Usage::

    python bench/bench_load.py                      # both modes, default counts
    python bench/bench_load.py --mode embedded --cached 2000 --jobs 50 --mixed 1000
    python bench/bench_load.py --url http://127.0.0.1:8000 --api-key KEY   # a running service
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import itertools
import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Awaitable, Callable, Iterator, Sequence

import httpx
import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.servers import IBEAM, IBEAM_GRASP, LiveService, distributed_service, embedded_service  # noqa: E402

__all__ = ["ScenarioResult", "run_benchmark", "main"]

TARGETS = {"p50_ms": 10.0, "p99_ms": 50.0, "rps": 300.0, "errors": 0}
"""Targets of the cached scenario on a 2-core machine (issue 3)."""

RAISED_RATE_LIMIT = {"CAGING_RATE_LIMIT_PER_S": "1000000", "CAGING_RATE_BURST": "1000000"}



@dataclass
class ScenarioResult:
    """Latencies and failures of one scenario.

    Attributes
    ----------
    latencies_s : list of float
        One per successful measured operation.
    errors : dict
        Failure description -> count (non-2xx answers, failed jobs, transport errors).
    wall_s : float
        Wall-clock time of the measured phase.
    server_ms : list of float
        The service's own duration of each request (its access log), where the log is known.
    load_avg : float
        The machine's 1-minute load average after the scenario (other processes count too).
    """

    name: str
    mode: str
    latencies_s: list[float] = field(default_factory=list)
    errors: dict[str, int] = field(default_factory=dict)
    wall_s: float = 0.0
    note: str = ""
    server_ms: list[float] = field(default_factory=list)
    load_avg: float = math.nan

    @property
    def n_ok(self) -> int:
        return len(self.latencies_s)

    @property
    def n_errors(self) -> int:
        return sum(self.errors.values())

    def error(self, what: str) -> None:
        self.errors[what] = self.errors.get(what, 0) + 1

    def percentile_ms(self, q: float) -> float:
        return float(np.percentile(self.latencies_s, q) * 1e3) if self.latencies_s else math.nan

    @property
    def throughput(self) -> float:
        return (self.n_ok + self.n_errors) / self.wall_s if self.wall_s > 0 else math.nan


def wrench_vertices() -> list[list[float]]:
    """The wrench outline's vertices (the repository's real test outline)."""
    from solver.readers2d import from_file

    from tests.datafiles import WRENCH

    polygon, _ = from_file(WRENCH)
    return polygon.vertices.tolist()


def _check(resp: httpx.Response, result: ScenarioResult, ok: Sequence[int] = (200, 201, 202)) -> bool:
    if resp.status_code in ok:
        return True
    code = ""
    if resp.headers.get("content-type", "").startswith("application/problem+json"):
        code = " " + str(resp.json().get("code"))
    result.error(f"HTTP {resp.status_code}{code}")
    return False


async def _drive(n: int, concurrency: int, op: Callable[[int], Awaitable[None]]) -> float:
    """Run ``op(0..n-1)`` on ``concurrency`` workers; return the wall time."""
    counter = itertools.count()

    async def worker() -> None:
        while (i := next(counter)) < n:
            await op(i)

    t0 = time.perf_counter()
    await asyncio.gather(*(worker() for _ in range(concurrency)))
    return time.perf_counter() - t0


async def _timed(client: httpx.AsyncClient, result: ScenarioResult, method: str, url: str, **kw: Any) -> httpx.Response | None:
    t0 = time.perf_counter()
    try:
        resp = await client.request(method, url, **kw)
    except httpx.HTTPError as exc:
        result.error(type(exc).__name__)
        return None
    if _check(resp, result):
        result.latencies_s.append(time.perf_counter() - t0)
        return resp
    return None


async def _wait_job(client: httpx.AsyncClient, location: str, result: ScenarioResult, deadline_s: float = 120.0) -> bool:
    """Long-poll a job until it is finished; count a failure or a time-out as an error."""
    t_end = time.perf_counter() + deadline_s
    while time.perf_counter() < t_end:
        try:
            resp = await client.get(location, params={"wait": 10}, timeout=30.0)
        except httpx.HTTPError as exc:
            result.error(type(exc).__name__)
            return False
        if not _check(resp, result, ok=(200,)):
            return False
        status = resp.json()["status"]
        if status == "succeeded":
            return True
        if status in ("failed", "cancelled"):
            problem = resp.json().get("problem") or {}
            result.error(f"job {status} {problem.get('code')}")
            return False
    result.error("job not finished in time")
    return False


def _new_job_request(k: int, salt: float) -> dict[str, Any]:
    """A cage2d job of a polygon no earlier request used (scale 1 + salt + k / 1000)."""
    scale = 1.0 + salt + k * 1e-3
    fingers = [IBEAM_GRASP[f]["point"] for f in ("finger1", "finger2")]
    return {
        "kind": "cage2d",
        "object": {"type": "polygon", "vertices": (np.asarray(IBEAM, dtype=float) * scale).tolist()},
        "grasp": {f: {"point": (np.asarray(p) * scale).tolist()} for f, p in zip(("finger1", "finger2"), fingers)},
    }


class Bench:
    """The scenarios against one live service."""

    def __init__(self, live: LiveService, concurrency: int):
        self.live = live
        self.concurrency = concurrency
        self.salt = (time.time() % 1000.0) / 10.0
        self.object_id = ""
        self.targets: list[dict[str, Any]] = []

    def client(self, concurrency: int | None = None) -> httpx.AsyncClient:
        c = concurrency or self.concurrency
        return httpx.AsyncClient(
            base_url=self.live.base_url,
            headers=self.live.headers,
            timeout=60.0,
            limits=httpx.Limits(max_connections=c, max_keepalive_connections=c),
        )

    async def warm_up(self, n_targets: int = 8) -> None:
        """Register the wrench, list its grasps, solve each target grasp once."""
        async with self.client() as client:
            resp = await client.post("/v1/objects", json={"type": "polygon", "vertices": wrench_vertices()})
            resp.raise_for_status()
            self.object_id = resp.json()["id"]
            resp = await client.get(f"/v1/objects/{self.object_id}/grasps", timeout=300.0)
            if resp.status_code == 202:
                if not await _wait_job(client, resp.headers["location"], ScenarioResult("warm-up", "")):
                    raise RuntimeError(f"building the wrench's merge tree failed: {resp.headers['location']}")
                resp = await client.get(f"/v1/objects/{self.object_id}/grasps", timeout=300.0)
            resp.raise_for_status()
            grasps = [g for g in resp.json()["grasps"] if g.get("escape_opening") is not None]
            if not grasps:
                raise RuntimeError("the wrench has no immobilizing grasp with an escape opening")
            for g in grasps[:n_targets]:
                body = {
                    "object_id": self.object_id,
                    "grasp": {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}},
                }
                resp = await client.post("/v1/cage2d", json=body, timeout=300.0)
                if resp.status_code == 202:
                    ok = await _wait_job(client, resp.headers["location"], ScenarioResult("warm-up", ""))
                    if not ok:
                        raise RuntimeError(f"warm-up job failed: {resp.headers['location']}")
                    resp = await client.post("/v1/cage2d", json=body, timeout=300.0)
                resp.raise_for_status()
                self.targets.append(body)

    async def cached(self, n: int, concurrency: int) -> ScenarioResult:
        result = ScenarioResult("cached cage2d", self.live.mode, note=f"{concurrency} in flight")
        async with self.client(concurrency) as client:
            async def op(i: int) -> None:
                resp = await _timed(client, result, "POST", "/v1/cage2d", json=self.targets[i % len(self.targets)])
                if resp is not None and resp.status_code != 200:
                    result.latencies_s.pop()
                    result.error(f"HTTP {resp.status_code} (not answered from cache)")
            result.wall_s = await _drive(n, concurrency, op)
        return result

    async def grasps(self, n: int) -> ScenarioResult:
        result = ScenarioResult("cached grasps", self.live.mode, note=f"{self.concurrency} in flight")
        async with self.client() as client:
            async def op(i: int) -> None:
                await _timed(client, result, "GET", f"/v1/objects/{self.object_id}/grasps")
            result.wall_s = await _drive(n, self.concurrency, op)
        return result

    async def new_jobs(self, n: int, concurrency: int) -> ScenarioResult:
        result = ScenarioResult("new small jobs", self.live.mode, note=f"submit-to-finished, {concurrency} in flight")
        async with self.client(concurrency) as client:
            async def op(i: int) -> None:
                t0 = time.perf_counter()
                try:
                    resp = await client.post("/v1/jobs", json=_new_job_request(i, self.salt))
                except httpx.HTTPError as exc:
                    result.error(type(exc).__name__)
                    return
                if _check(resp, result, ok=(202,)) and await _wait_job(client, resp.headers["location"], result):
                    result.latencies_s.append(time.perf_counter() - t0)
            result.wall_s = await _drive(n, concurrency, op)
        return result

    async def mixed(self, n: int) -> ScenarioResult:
        result = ScenarioResult("mixed 90/10", self.live.mode, note=f"{self.concurrency} in flight; new jobs awaited after")
        locations: list[str] = []
        async with self.client() as client:
            async def op(i: int) -> None:
                if i % 10 == 9:
                    resp = await _timed(client, result, "POST", "/v1/jobs", json=_new_job_request(100_000 + i, self.salt))
                    if resp is not None:
                        locations.append(resp.headers["location"])
                else:
                    await _timed(client, result, "POST", "/v1/cage2d", json=self.targets[i % len(self.targets)])
            result.wall_s = await _drive(n, self.concurrency, op)
            finished = ScenarioResult("", "")
            await asyncio.gather(*(_wait_job(client, loc, finished) for loc in locations))
            for what, count in finished.errors.items():
                result.errors[what] = result.errors.get(what, 0) + count
        return result


async def _run_all(live: LiveService, args: argparse.Namespace, out: list[ScenarioResult]) -> list[ScenarioResult]:
    """Warm up, then run every scenario, appending each result to ``out`` as it finishes."""
    bench = Bench(live, args.concurrency)
    t0 = time.perf_counter()
    await bench.warm_up()
    print(f"[{live.mode}] warm-up (register wrench, merge tree, {len(bench.targets)} targets): "
          f"{time.perf_counter() - t0:.1f} s", flush=True)
    scenarios: list[tuple[str, Callable[[], Awaitable[ScenarioResult]]]] = [
        (f"cached x{c}", lambda c=c: bench.cached(args.cached, c)) for c in args.cached_concurrency
    ]
    scenarios += [
        ("grasps", lambda: bench.grasps(args.grasps)),
        ("new-jobs", lambda: bench.new_jobs(args.jobs, args.job_concurrency)),
        ("mixed", lambda: bench.mixed(args.mixed)),
    ]
    for name, run in scenarios:
        offset = _log_size(live.log_path)
        res = await run()
        res.server_ms = _server_durations(live.log_path, offset)
        res.load_avg = os.getloadavg()[0]
        print(f"[{live.mode}] {name}: {res.n_ok} ok, {res.n_errors} errors in {res.wall_s:.1f} s", flush=True)
        out.append(res)
    return out


def _log_size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError:
        return 0


def _server_durations(path: Path, offset: int) -> list[float]:
    """``duration_ms`` of the access-log lines written after ``offset`` (the service's JSON log).

    Job polls are left out: a long poll's duration is its wait, not its cost.
    """
    out: list[float] = []
    try:
        with open(path, "rb") as fh:
            fh.seek(offset)
            lines = fh.read().splitlines()
    except OSError:
        return out
    for line in lines:
        if not line.startswith(b"{"):
            continue
        with contextlib.suppress(ValueError):
            rec = json.loads(line)
            long_poll = rec.get("method") == "GET" and rec.get("route") == "/v1/jobs/{job_id}"
            if rec.get("msg") == "request" and "duration_ms" in rec and not long_poll:
                out.append(float(rec["duration_ms"]))
    return out


@contextlib.contextmanager
def _service(mode: str, workdir: Path, n_workers: int) -> Iterator[LiveService]:
    if mode == "embedded":
        with embedded_service(workdir, {**RAISED_RATE_LIMIT, "CAGING_WORKERS": str(n_workers)}) as live:
            yield live
    else:
        with distributed_service(workdir, RAISED_RATE_LIMIT, n_workers=n_workers) as live:
            yield live


def run_benchmark(args: argparse.Namespace) -> list[ScenarioResult]:
    """Run every scenario in every requested mode; return the results."""
    results: list[ScenarioResult] = []
    if args.url:
        live = LiveService(args.url.rstrip("/"), args.api_key, "?", "external", Path("/dev/null"))
        return asyncio.run(_run_all(live, args, []))
    modes = ("embedded", "distributed") if args.mode == "both" else (args.mode,)
    for mode in modes:
        with tempfile.TemporaryDirectory(prefix=f"caging-bench-{mode}-") as tmp:
            done: list[ScenarioResult] = []
            try:
                with _service(mode, Path(tmp), args.workers) as live:
                    asyncio.run(_run_all(live, args, done))
            except (RuntimeError, httpx.HTTPError) as exc:
                # One mode failing must not lose the other's numbers; the row says what broke.
                log_tail = "\n".join(_tail_lines(Path(tmp) / f"service-{mode}.log", 20))
                print(f"[{mode}] FAILED: {exc!r}\n{log_tail}", flush=True)
                failed = ScenarioResult("(mode failed)", mode, note=repr(exc)[:120])
                failed.error(type(exc).__name__)
                done.append(failed)
        if len(modes) > 1:
            print(format_table(done), flush=True)
        results.extend(done)
    return results


def _tail_lines(path: Path, n: int) -> list[str]:
    try:
        return path.read_text(errors="replace").splitlines()[-n:]
    except OSError:
        return []


def format_table(results: list[ScenarioResult]) -> str:
    """The results as a Markdown table."""
    head = ("| mode | scenario | requests | p50 ms | p99 ms | req/s | errors | error rate | server p50 ms "
            "| load | note |")
    rows = [head, "|" + "---|" * 11]
    for r in results:
        total = r.n_ok + r.n_errors
        rate = r.n_errors / total if total else math.nan
        errs = ", ".join(f"{k} x{v}" for k, v in r.errors.items()) or "0"
        server = f"{np.median(r.server_ms):.1f}" if r.server_ms else "-"
        rows.append(
            f"| {r.mode} | {r.name} | {total} | {r.percentile_ms(50):.1f} | {r.percentile_ms(99):.1f} | "
            f"{r.throughput:.0f} | {errs} | {rate:.2%} | {server} | {r.load_avg:.1f} | {r.note} |"
        )
    return "\n".join(rows)


def verdict(results: list[ScenarioResult]) -> list[str]:
    """One line per cached-scenario target: met or missed, with the measured value."""
    lines = []
    for r in results:
        if r.name != "cached cage2d":
            continue
        checks = [
            ("p50", r.percentile_ms(50), "<=", TARGETS["p50_ms"], "ms"),
            ("p99", r.percentile_ms(99), "<=", TARGETS["p99_ms"], "ms"),
            ("throughput", r.throughput, ">=", TARGETS["rps"], "req/s"),
            ("errors", r.n_errors, "<=", TARGETS["errors"], ""),
        ]
        for label, value, op, target, unit in checks:
            met = value <= target if op == "<=" else value >= target
            lines.append(f"{r.mode} cached ({r.note}) {label}: {value:.1f}{unit} (target {op} {target:g}{unit}) "
                         f"{'met' if met else 'MISSED'}")
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mode", choices=("embedded", "distributed", "both"), default="both")
    parser.add_argument("--url", help="benchmark a running service instead of starting one")
    parser.add_argument("--api-key", default="", help="key for --url")
    parser.add_argument("--cached", type=int, default=10_000, help="cached cage2d requests")
    parser.add_argument("--grasps", type=int, default=2_000, help="cached grasps-listing requests")
    parser.add_argument("--jobs", type=int, default=100, help="new small jobs")
    parser.add_argument("--mixed", type=int, default=3_000, help="requests of the mixed scenario")
    parser.add_argument("--cached-concurrency", type=lambda v: [int(c) for c in v.split(",")], default=[1, 4, 16],
                        help="comma-separated requests in flight for the cached scenario (one run each)")
    parser.add_argument("--concurrency", type=int, default=16, help="requests in flight (grasps, mixed)")
    parser.add_argument("--job-concurrency", type=int, default=8, help="new jobs in flight")
    parser.add_argument("--workers", type=int, default=2, help="Dask worker processes")
    args = parser.parse_args(argv)
    results = run_benchmark(args)
    print()
    print(format_table(results))
    print()
    for line in verdict(results):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
