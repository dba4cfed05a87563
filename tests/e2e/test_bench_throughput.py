"""bench/bench_throughput.py for one second, so that it does not go stale (not a measurement).

Needs ``wrk`` (Debian package; ``.ci/run`` installs it).
"""

from __future__ import annotations

import shutil

import pytest

from bench.bench_throughput import format_table, parse_args, run_benchmark, verdict


@pytest.mark.skipif(shutil.which("wrk") is None, reason="wrk is not installed (apt-get install wrk)")
def test_the_throughput_benchmark_runs_against_two_api_processes() -> None:
    runs = run_benchmark(parse_args(["--processes", "2", "--connections", "4", "--duration", "1"]))
    assert len(runs) == 1
    run = runs[0]
    assert run.processes == 2 and run.connections == 4
    # Every request was a cached answer (a 202 or any other status would count as an error).
    assert run.requests > 0 and run.errors == 0
    assert 0 < run.p50_ms <= run.p99_ms
    assert run.api_cpu_s > 0 and run.generator_cpu_s > 0
    assert len(format_table(runs).splitlines()) == 3
    assert any(line.startswith("throughput:") for line in verdict(runs))
