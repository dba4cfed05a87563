"""Real processes for the end-to-end tests: the API under uvicorn, Dask, a TCP proxy."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx
import psutil

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _kill_all(pids: list[psutil.Process]) -> None:
    for p in pids:
        try:
            p.kill()
        except psutil.Error:
            pass


def _descendants(pid: int) -> list[psutil.Process]:
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.Error:
        return []


def _env(extra: dict[str, str]) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


class Api:
    """``caging serve`` in a subprocess, with its logs in ``log``.

    Parameters
    ----------
    env : dict
        ``CAGING_*`` settings.
    log : Path
        Where stdout/stderr go (read it when a test fails).
    """

    def __init__(self, env: dict[str, str], log: Path):
        self.port = int(env.setdefault("CAGING_PORT", str(free_port())))
        self.env = env
        self.log = log
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen[bytes] | None = None

    def start(self, timeout: float = 90) -> "Api":
        fh = open(self.log, "ab")
        self.proc = subprocess.Popen([sys.executable, "-m", "caging_cli", "serve"], cwd=ROOT, env=_env(self.env), stdout=fh, stderr=fh)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"the API exited with {self.proc.returncode}; see {self.log}:\n{self.log.read_text()[-3000:]}")
            try:
                if httpx.get(self.url + "/readyz", timeout=2).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
        raise RuntimeError(f"the API did not become ready; see {self.log}")

    def worker_pids(self) -> list[int]:
        """Embedded Dask worker processes (children of the API spawned by the nannies)."""
        assert self.proc is not None
        out = []
        for child in psutil.Process(self.proc.pid).children():
            try:
                cmd = " ".join(child.cmdline())
            except psutil.Error:
                continue
            if "spawn_main" in cmd or "forkserver" in cmd:
                out.append(child.pid)
        return out

    def kill(self) -> None:
        """SIGKILL the API and every process it started (as a crash would leave nothing to clean up)."""
        if self.proc is None:
            return
        kids = _descendants(self.proc.pid)
        self.proc.kill()
        self.proc.wait(10)
        _kill_all(kids)
        self.proc = None

    def stop(self) -> None:
        """SIGTERM (graceful), then SIGKILL what is left."""
        if self.proc is None:
            return
        kids = _descendants(self.proc.pid)
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)
        _kill_all(kids)
        self.proc = None


class Daemon:
    """Any long-running command (a Dask scheduler or worker)."""

    def __init__(self, args: list[str], log: Path, env: dict[str, str] | None = None):
        fh = open(log, "ab")
        self.log = log
        self.proc = subprocess.Popen(args, cwd=ROOT, env=_env(env or {}), stdout=fh, stderr=fh)

    def children(self) -> list[int]:
        try:
            return [c.pid for c in psutil.Process(self.proc.pid).children()]
        except psutil.Error:
            return []

    def stop(self) -> None:
        kids = _descendants(self.proc.pid)
        self.proc.terminate()
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        _kill_all(kids)




def wait_job(client: httpx.Client, location: str, headers: dict[str, str], timeout: float = 120) -> dict[str, Any]:
    """Long-poll a job until it finishes (fails the test after ``timeout``)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        r = client.get(location, params={"wait": 10}, headers=headers, timeout=30)
        assert r.status_code == 200, r.text
        job = r.json()
        if job["status"] in ("succeeded", "failed", "cancelled"):
            return job
    raise AssertionError(f"job {location} still unfinished after {timeout} s: {job}")


def wait_status(client: httpx.Client, location: str, headers: dict[str, str], status: str, timeout: float = 60) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job = client.get(location, headers=headers).json()
        if job["status"] == status:
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {location} never reached {status}: {job}")
