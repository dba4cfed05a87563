"""Per-job limits: wall clock, memory, crashes and cancellation in the forked sandbox."""

from __future__ import annotations

import os
import signal
import time

import numpy as np

from service.sandbox import run_sandboxed
from solver.errors import GeometryError


def test_result_and_progress() -> None:
    seen: list[float] = []
    out = run_sandboxed(lambda p: (p(0.25), p(0.75), {"x": 1})[2], 10, 256, seen.append)
    assert out == {"status": "ok", "result": {"x": 1}} and seen == [0.25, 0.75]


def test_wall_clock_limit_kills_the_child() -> None:
    t0 = time.monotonic()
    out = run_sandboxed(lambda p: time.sleep(30), 0.5, 256)
    assert out["status"] == "timeout" and time.monotonic() - t0 < 3


def test_memory_limit() -> None:
    out = run_sandboxed(lambda p: float(np.ones(400 * 2**20 // 8).sum()), 20, 128)
    assert out["status"] == "error" and out["error"]["code"] == "memory_limit"
    ok = run_sandboxed(lambda p: float(np.ones(4 * 2**20 // 8).sum()), 20, 128)
    assert ok["status"] == "ok"


def test_crash_is_contained() -> None:
    out = run_sandboxed(lambda p: os.kill(os.getpid(), signal.SIGSEGV), 10, 256)
    assert out["status"] == "error" and out["error"]["code"] == "job_crashed" and "signal 11" in out["error"]["message"]
    assert os.getpid() > 0  # still here


def test_solver_errors_keep_their_code() -> None:
    def bad(p):
        raise GeometryError("self_intersection", "crossing edges", {"point": [1.0, 2.0]})

    out = run_sandboxed(bad, 10, 256)
    assert out["error"]["code"] == "self_intersection" and out["error"]["location"] == {"point": [1.0, 2.0]}
    out = run_sandboxed(lambda p: 1 / 0, 10, 256)
    assert out["error"]["code"] == "job_error" and "ZeroDivisionError" in out["error"]["message"]


def test_stop_request() -> None:
    t0 = time.monotonic()
    out = run_sandboxed(lambda p: time.sleep(30), 60, 256, should_stop=lambda: time.monotonic() - t0 > 0.3)
    assert out["status"] == "stopped" and time.monotonic() - t0 < 3
