"""Run one job attempt in a forked child with a wall-clock and a memory limit.

The child inherits the worker's imported modules (so a fork costs
milliseconds, not an interpreter start), sets ``RLIMIT_AS`` to the worker's
current address space plus the job's memory allowance, runs the callable and
writes JSON lines to a pipe: ``{"progress": f}`` while working and finally
``{"ok": result}`` or ``{"error": {...}}``. The parent kills the child when
the wall-clock limit passes or ``should_stop()`` turns true (cancellation).
A child that dies without an answer (a segfault, the OOM killer) becomes an
error with code ``job_crashed``; a :class:`MemoryError` becomes
``memory_limit``. A crashing job therefore cannot take its Dask worker down.
"""

from __future__ import annotations

import json
import os
import resource
import select
import signal
import time
import traceback
from collections.abc import Callable
from typing import Any

import psutil

__all__ = ["SandboxOutcome", "run_sandboxed"]

_POLL_S = 0.05
_PR_SET_PDEATHSIG = 1


class SandboxOutcome(dict):
    """``{"status": "ok"|"error"|"timeout"|"stopped", "result"|"error": ...}``."""


def _plain(value: Any) -> Any:
    """JSON form of numpy scalars and arrays that solver results may carry."""
    import numpy as np

    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"Object of type {type(value).__name__} is not JSON serializable")


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent (the worker) dies."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass  # not Linux: an orphaned attempt runs to its end and its answer is dropped


def _child(fn: Callable[[Callable[[float], None]], Any], wfd: int, memory_bytes: int) -> None:
    try:
        _die_with_parent()
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        base = psutil.Process().memory_info().vms
        limit = base + memory_bytes
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        out = os.fdopen(wfd, "w", buffering=1)

        def progress(fraction: float | None, **detail: Any) -> None:
            out.write(json.dumps({"progress": None if fraction is None else float(fraction), **detail}) + "\n")

        try:
            result = fn(progress)
            line = json.dumps({"ok": result}, allow_nan=False, default=_plain)
        except MemoryError:
            line = json.dumps(
                {"error": {"code": "memory_limit", "message": f"the job needed more than {memory_bytes // 2**20} MiB"}}
            )
        except Exception as exc:  # the job's own failure, reported with its code when it has one
            code = getattr(exc, "code", None)
            line = json.dumps(
                {
                    "error": {
                        "code": code if isinstance(code, str) else "job_error",
                        "message": getattr(exc, "message", None) or f"{type(exc).__name__}: {exc}",
                        "location": getattr(exc, "location", None) or None,
                        "expected": code is not None,
                        "traceback": None if code is not None else traceback.format_exc(limit=8),
                    }
                },
                default=str,
            )
        out.write(line + "\n")
        out.flush()
    finally:
        os._exit(0)


def run_sandboxed(
    fn: Callable[[Callable[[float], None]], Any],
    timeout_s: float,
    memory_mb: int,
    on_progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    on_report: Callable[[dict[str, Any]], None] | None = None,
) -> SandboxOutcome:
    """Run ``fn(progress)`` in a forked child.

    Parameters
    ----------
    fn : callable
        Takes a ``progress(fraction, **detail)`` callback (``fraction`` may be
        None; ``detail``: JSON-able fields such as ``phase`` and ``nodes``),
        returns a JSON-able value.
    timeout_s : float
        Wall-clock limit.
    memory_mb : int
        Address space the child may add to what it inherits.
    on_progress, should_stop : callable, optional
        Progress sink (the fractions) and a cancellation check, polled about 20 times a second.
    on_report : callable, optional
        Gets every progress message whole (``{"progress": fraction or None, **detail}``).

    Returns
    -------
    SandboxOutcome
    """
    rfd, wfd = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(rfd)
        _child(fn, wfd, memory_mb * 2**20)
    os.close(wfd)
    deadline = time.monotonic() + timeout_s
    buf = b""
    final: dict[str, Any] | None = None
    outcome: SandboxOutcome | None = None
    last_check = 0.0
    try:
        while final is None:
            now = time.monotonic()
            if now > deadline:
                outcome = SandboxOutcome(status="timeout")
                break
            if should_stop is not None and now - last_check > 0.25:
                last_check = now
                if should_stop():
                    outcome = SandboxOutcome(status="stopped")
                    break
            ready, _, _ = select.select([rfd], [], [], min(_POLL_S, max(deadline - now, 0)))
            if not ready:
                continue
            chunk = os.read(rfd, 1 << 20)
            if not chunk:
                break
            buf += chunk
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                msg = json.loads(line)
                if "progress" in msg:
                    if on_progress is not None and msg["progress"] is not None:
                        on_progress(msg["progress"])
                    if on_report is not None:
                        on_report(msg)
                else:
                    final = msg
    finally:
        os.close(rfd)
        if outcome is not None:
            _kill(pid)
        status = _reap(pid)
    if outcome is not None:
        return outcome
    if final is None:
        return SandboxOutcome(
            status="error", error={"code": "job_crashed", "message": f"the job process died ({status})"}
        )
    if "ok" in final:
        return SandboxOutcome(status="ok", result=final["ok"])
    return SandboxOutcome(status="error", error=final["error"])


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _reap(pid: int) -> str:
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return f"killed by signal {os.WTERMSIG(status)}"
    return f"exit status {os.WEXITSTATUS(status)}"
