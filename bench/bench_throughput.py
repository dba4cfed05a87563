"""Throughput and latency of the cached ``POST /v1/cage2d`` under a compiled load generator.

Starts ``caging serve`` in the embedded mode with 1, 2 and 4 API processes
(``CAGING_API_WORKERS``) on one SQLite file and cache directory, warms the cache with the
wrench's grasps (the first start builds the merge tree; later starts find it in the cache
directory), and drives the service with ``wrk`` (Debian's package, a C program) at 4
connections for the latency target and at more connections for the most requests per second.
For each run it prints requests per second, p50 and p99, errors and the CPU seconds the
generator and the service (every process it runs) spent, from ``/proc`` through psutil.

Errors are wrk's socket errors and non-2xx answers plus every answer of the service to the
route that was not a 200, read from its own metrics before and after the run (a 202 means a
query was not answered from the cache).

``--code DIR`` runs the service from another checkout instead (a worktree of an earlier
commit, for a before/after in the same run); one that has no ``CAGING_API_WORKERS`` runs one
process whatever is asked. ``--httpx`` also runs bench/bench_load.py's asyncio httpx client
at 4 in flight against each service, the generator the earlier numbers were taken with.

Usage::

    python bench/bench_throughput.py                          # 1, 2, 4 processes, 10 s per run
    python bench/bench_throughput.py --processes 2 --duration 3 --connections 4,64
    python bench/bench_throughput.py --code ../caging-previous --processes 1 --httpx
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import httpx
import psutil

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.bench_load import RAISED_RATE_LIMIT, Bench
from bench.servers import LiveService, embedded_service

__all__ = ["Run", "run_wrk", "run_benchmark", "parse_args", "main"]

TARGETS = {"p50_ms": 5.0, "p99_ms": 10.0, "rps": 1000.0}
"""Issue 13: at 4 requests in flight p50 and p99; requests per second at any concurrency."""

WRK_SCRIPT = Path(__file__).with_name("wrk_post.lua")
ROUTE = "/v1/cage2d"


@dataclass
class Run:
    """One load-generator run against one service."""

    label: str
    processes: int
    connections: int
    requests: int
    seconds: float
    p50_ms: float
    p99_ms: float
    errors: int
    generator_cpu_s: float
    service_cpu_s: float
    api_cpu_s: float
    load_avg: float
    generator: str = "wrk"

    @property
    def rps(self) -> float:
        return self.requests / self.seconds if self.seconds > 0 else math.nan

    @property
    def api_cpu_ms_per_request(self) -> float:
        """What one request costs the API processes, whatever else runs on the machine."""
        return self.api_cpu_s * 1e3 / self.requests if self.requests else math.nan


class ServiceCPU:
    """CPU seconds the service spends between :meth:`start` and :meth:`stop`, read from ``/proc``.

    ``total`` is every process of the service (the API processes, the Dask scheduler, nannies
    and workers); ``api`` only the processes that serve HTTP: those holding the listening
    socket, less the supervisor of several API processes (which then runs the shared
    cluster). With one API process the scheduler and nannies run in its event loop, so they
    count in ``api`` too (idle, a few per cent of a core).
    """

    def __init__(self, live: LiveService):
        port = int(live.base_url.rsplit(":", 1)[1])
        # System-wide, psutil names one process per socket; the shared socket's oldest holder is the command.
        owner = [
            c.pid for c in psutil.net_connections("tcp") if c.status == psutil.CONN_LISTEN and c.laddr.port == port
        ]
        if not owner or owner[0] is None:
            raise RuntimeError(f"nothing listens on port {port}")
        root = psutil.Process(owner[0])
        while (parent := root.parent()) is not None and _listens(parent, port):
            root = parent
        self.root = root.pid
        self.api = {p.pid for p in root.children() if _listens(p, port)} or {self.root}
        self.processes = len(self.api)
        """API processes actually running (a checkout without CAGING_API_WORKERS runs one)."""
        self._before: dict[int, float] = {}
        self.total_s = self.api_s = math.nan

    def _times(self) -> dict[int, float]:
        out: dict[int, float] = {}
        root = psutil.Process(self.root)
        for p in (root, *root.children(recursive=True)):
            try:
                t = p.cpu_times()
            except psutil.Error:
                continue
            out[p.pid] = t.user + t.system
        return out

    def start(self) -> None:
        self._before = self._times()

    def stop(self) -> None:
        used = {pid: t - self._before.get(pid, 0.0) for pid, t in self._times().items()}
        self.total_s = sum(used.values())
        self.api_s = sum(t for pid, t in used.items() if pid in self.api)


def _listens(proc: psutil.Process, port: int) -> bool:
    try:
        return any(c.status == psutil.CONN_LISTEN and c.laddr.port == port for c in proc.net_connections("tcp"))
    except psutil.Error:
        return False


def _non_ok_answers(live: LiveService) -> float:
    """How many answers to ``ROUTE`` were not 200, summed over the service's processes."""
    text = httpx.get(live.base_url + "/metrics", timeout=30).text
    count = 0.0
    for line in text.splitlines():
        if line.startswith("caging_http_request_duration_seconds_count{") and f'route="{ROUTE}"' in line:
            if 'status="200"' not in line:
                count += float(line.rsplit(" ", 1)[1])
    return count


def run_wrk(live: LiveService, bodies: Path, connections: int, duration_s: int, threads: int, label: str) -> Run:
    """One wrk run; returns its numbers (the service's CPU from ``/proc``, wrk's from its rusage)."""
    wrk = shutil.which("wrk")
    if wrk is None:
        raise RuntimeError("wrk is not installed (Debian: apt-get install wrk)")
    argv = [
        wrk, f"-t{min(threads, connections)}", f"-c{connections}", f"-d{max(1, duration_s)}s", "--timeout", "10s",
        "-s", str(WRK_SCRIPT), live.base_url + ROUTE, "--", str(bodies), f"Authorization: Bearer {live.api_key}",
    ]  # fmt: skip
    cpu = ServiceCPU(live)
    before_non_ok = _non_ok_answers(live)
    before_children = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu.start()
    done = subprocess.run(argv, capture_output=True, text=True)
    cpu.stop()
    if done.returncode != 0:
        raise RuntimeError(f"wrk failed ({done.returncode}): {done.stderr.strip() or done.stdout.strip()}")
    out = done.stdout
    after_children = resource.getrusage(resource.RUSAGE_CHILDREN)
    generator_cpu = (after_children.ru_utime - before_children.ru_utime) + (
        after_children.ru_stime - before_children.ru_stime
    )
    summary = json.loads(out.strip().splitlines()[-1])
    socket_errors = sum(summary[k] for k in ("connect", "read", "write", "timeout"))
    non_ok = _non_ok_answers(live) - before_non_ok
    return Run(
        label=label,
        processes=cpu.processes,
        connections=connections,
        requests=int(summary["requests"]),
        seconds=summary["duration_us"] / 1e6,
        p50_ms=summary["p50_us"] / 1e3,
        p99_ms=summary["p99_us"] / 1e3,
        errors=int(socket_errors + summary["status"] + non_ok),
        generator_cpu_s=generator_cpu,
        service_cpu_s=cpu.total_s,
        api_cpu_s=cpu.api_s,
        load_avg=os.getloadavg()[0],
    )


def run_httpx(live: LiveService, bench: Bench, n: int, label: str) -> Run:
    """bench/bench_load.py's cached scenario (asyncio httpx, 4 in flight) with the same accounting."""
    cpu = ServiceCPU(live)
    me = psutil.Process()
    mine = me.cpu_times()
    cpu.start()
    res = asyncio.run(bench.cached(n, 4))
    cpu.stop()
    now = me.cpu_times()
    return Run(
        label=label,
        processes=cpu.processes,
        connections=4,
        requests=res.n_ok + res.n_errors,
        seconds=res.wall_s,
        p50_ms=res.percentile_ms(50),
        p99_ms=res.percentile_ms(99),
        errors=res.n_errors,
        generator_cpu_s=(now.user - mine.user) + (now.system - mine.system),
        service_cpu_s=cpu.total_s,
        api_cpu_s=cpu.api_s,
        load_avg=os.getloadavg()[0],
        generator="httpx",
    )


def _warm(live: LiveService, bodies: Path, processes: int) -> Bench:
    """Register the wrench, solve its target grasps, and let every API process answer each of them once."""
    bench = Bench(live, 4)
    asyncio.run(bench.warm_up())
    bodies.write_text("".join(json.dumps(t, separators=(",", ":")) + "\n" for t in bench.targets))
    # A process answers a query from its own memory only after it answered it once: a short
    # unmeasured run over many connections reaches every process with every body.
    run_wrk(live, bodies, max(8, 4 * processes), 1 + processes // 2, 2, "warm-up")
    return bench


def format_table(runs: Sequence[Run]) -> str:
    """The runs as a Markdown table."""
    rows = [
        "| code | generator | API processes | connections | requests | req/s | p50 ms | p99 ms | errors "
        "| generator CPU s | service CPU s | API CPU ms/request | load |",
        "|" + "---|" * 13,
    ]
    for r in runs:
        rows.append(
            f"| {r.label} | {r.generator} | {r.processes} | {r.connections} | {r.requests} | {r.rps:.0f} | "
            f"{r.p50_ms:.2f} | {r.p99_ms:.2f} | {r.errors} | {r.generator_cpu_s:.1f} | {r.service_cpu_s:.1f} | "
            f"{r.api_cpu_ms_per_request:.2f} | {r.load_avg:.1f} |"
        )
    return "\n".join(rows)


def verdict(runs: Sequence[Run]) -> list[str]:
    """Met or missed for each target, on the best run of this code."""
    lines = []
    at4 = [r for r in runs if r.connections == 4 and r.generator == "wrk"]
    if at4:
        best = min(at4, key=lambda r: r.p99_ms)
        for name, value, target in (("p50", best.p50_ms, TARGETS["p50_ms"]), ("p99", best.p99_ms, TARGETS["p99_ms"])):
            met = "met" if value <= target else "MISSED"
            lines.append(
                f"{name} at 4 connections: {value:.2f} ms ({best.processes} processes; target <= {target:g}) {met}"
            )
    if runs:
        top = max((r for r in runs if r.generator == "wrk"), key=lambda r: r.rps, default=None)
        if top is not None:
            met = "met" if top.rps >= TARGETS["rps"] else "MISSED"
            lines.append(
                f"throughput: {top.rps:.0f} req/s ({top.processes} processes, {top.connections} connections; "
                f"target >= {TARGETS['rps']:g}) {met}"
            )
    return lines


def run_benchmark(args: argparse.Namespace) -> list[Run]:
    """Every requested process count against one working directory; returns the runs."""
    runs: list[Run] = []
    label = args.label or ("this checkout" if args.code is None else Path(args.code).name)
    extra = {**RAISED_RATE_LIMIT, "CAGING_WORKERS": "1", "CAGING_LOG_LEVEL": args.log_level}
    if args.code is not None:
        # Safe path: without it ``python -m`` puts the working directory (this checkout) first.
        extra.update(PYTHONPATH=str(Path(args.code).resolve()), PYTHONSAFEPATH="1")
    with tempfile.TemporaryDirectory(prefix="caging-throughput-") as tmp:
        workdir = Path(tmp)
        bodies = workdir / "bodies.jsonl"
        for n in args.processes:
            with embedded_service(workdir, {**extra, "CAGING_API_WORKERS": str(n)}) as live:
                t0 = time.perf_counter()
                bench = _warm(live, bodies, n)
                print(f"[{label}, {n} processes] warm-up {time.perf_counter() - t0:.1f} s", flush=True)
                for c in args.connections:
                    run = run_wrk(live, bodies, c, args.duration, args.threads, label)
                    print(format_table([run]).splitlines()[-1], flush=True)
                    runs.append(run)
                if args.httpx:
                    run = run_httpx(live, bench, args.httpx_requests, label)
                    print(format_table([run]).splitlines()[-1], flush=True)
                    runs.append(run)
    return runs


def _ints(text: str) -> list[int]:
    return [int(v) for v in text.split(",") if v]


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line (the smoke test builds its arguments with it too)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("--processes", type=_ints, default=[1, 2, 4], help="comma-separated API process counts")
    parser.add_argument("--connections", type=_ints, default=[4, 32], help="comma-separated wrk connections")
    parser.add_argument("--duration", type=int, default=10, help="seconds per wrk run")
    parser.add_argument("--threads", type=int, default=1, help="wrk threads (each a core's worth of work at most)")
    parser.add_argument("--code", default=None, help="run the service from this checkout instead")
    parser.add_argument("--label", default=None, help="what the code column says")
    parser.add_argument("--log-level", default="INFO", help="the service's CAGING_LOG_LEVEL (INFO logs every request)")
    parser.add_argument("--httpx", action="store_true", help="also run bench_load.py's httpx client at 4 in flight")
    parser.add_argument("--httpx-requests", type=int, default=2000, help="requests of the httpx run")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    runs = run_benchmark(parse_args(argv))
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f} (cores: {os.cpu_count()})\n")
    print(format_table(runs))
    print()
    for line in verdict(runs):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
