"""Run compose.yaml's api, scheduler and worker services from the built image, without an engine.

No container engine runs here, so this does what ``docker compose up`` would do for the
services built from our image: each one runs with ``buildah run`` (chroot isolation, host
network) with the entrypoint, command, environment and replica count that compose.yaml gives
it. PostgreSQL and Redis are the ones on this machine (a fresh database per run). Host names
become 127.0.0.1 and the fixed ports become free ones, since the host network is shared.
Then one job goes through the API and must run on the compose workers.

Usage: python scripts/compose_smoke.py IMAGE  (called by container_smoke.sh --compose)
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import secrets
import subprocess
import sys
from pathlib import Path
from typing import Any, Iterator

import httpx
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.servers import empty_redis, free_port, postgres_database, running_process, wait_http  # noqa: E402
from scripts.smoke_job import run as run_one_job  # noqa: E402

_VAR = re.compile(r"\$\{(\w+)(?::([-?])([^}]*))?\}")


def interpolate(value: str, env: dict[str, str]) -> str:
    """Compose variable interpolation: ``${X}``, ``${X:-default}``, ``${X:?message}``."""

    def sub(m: re.Match) -> str:
        name, op, arg = m.group(1), m.group(2), m.group(3)
        if env.get(name):
            return env[name]
        if op == "?":
            raise SystemExit(f"compose.yaml needs {name}: {arg}")
        return arg if op == "-" else ""

    return _VAR.sub(sub, value)


def image_argv(image: str) -> tuple[list[str], list[str]]:
    """The image's ENTRYPOINT and CMD."""
    out = subprocess.run(["buildah", "inspect", "--type", "image", image], check=True, capture_output=True, text=True)
    config = json.loads(out.stdout)["Docker"]["config"]
    return list(config.get("Entrypoint") or []), list(config.get("Cmd") or [])


class Localizer:
    """Maps compose's service names and fixed ports onto this host's loopback."""

    def __init__(self, db_url: str, redis_url: str):
        self.db_url = db_url
        self.redis_url = redis_url
        self.ports = {p: free_port() for p in (8000, 8786, 8787, 8789)}

    def text(self, value: str) -> str:
        for fixed, port in self.ports.items():
            value = re.sub(rf"(?<![\d.]):{fixed}\b", f":{port}", value)
            value = re.sub(rf"^{fixed}$", str(port), value)
        value = re.sub(r"^:(\d+)$", r"127.0.0.1:\1", value)
        value = value.replace("tcp://scheduler:", "tcp://127.0.0.1:")
        return "127.0.0.1" if value == "0.0.0.0" else value

    def env(self, env: dict[str, str]) -> dict[str, str]:
        out = {k: self.text(v) for k, v in env.items()}
        if "CAGING_DATABASE_URL" in out:
            out["CAGING_DATABASE_URL"] = self.db_url
        if "CAGING_CACHE_URL" in out:
            out["CAGING_CACHE_URL"] = self.redis_url
        return out


def service_spec(name: str, svc: dict[str, Any], image: str, shell_env: dict[str, str]) -> tuple[list[str], dict[str, str]]:
    """argv and environment of one compose service, interpolated (compose semantics)."""
    entrypoint, cmd = image_argv(image)
    if "entrypoint" in svc:
        entrypoint, cmd = list(svc["entrypoint"]), []
    if "command" in svc:
        cmd = list(svc["command"])
    env = {k: interpolate(str(v), shell_env) for k, v in (svc.get("environment") or {}).items()}
    return [interpolate(str(a), shell_env) for a in entrypoint + cmd], env


def scheduler_counts(metrics_url: str) -> tuple[int, float]:
    """(connected workers, task compute seconds) from the Dask scheduler's Prometheus metrics."""
    from prometheus_client.parser import text_string_to_metric_families

    workers, compute_s = 0, 0.0
    for family in text_string_to_metric_families(httpx.get(metrics_url, timeout=10).text):
        for sample in family.samples:
            if sample.name == "dask_scheduler_workers":
                workers += int(sample.value)
            elif sample.name == "dask_scheduler_tasks_compute_seconds_total":
                compute_s += sample.value
    return workers, compute_s


@contextlib.contextmanager
def container_process(image: str, name: str, argv: list[str], env: dict[str, str], logdir: Path) -> Iterator[subprocess.Popen]:
    """``buildah run`` of ``argv`` in a fresh working container of ``image``."""
    ctr = subprocess.run(["buildah", "from", "--pull=false", image], check=True, capture_output=True, text=True).stdout.strip()
    env_args = [a for k, v in env.items() for a in ("--env", f"{k}={v}")]
    try:
        with running_process(["buildah", "run", "--isolation", "chroot", *env_args, ctr, "--", *argv],
                             logdir / f"{name}.log") as proc:
            yield proc
    finally:
        subprocess.run(["buildah", "rm", ctr], capture_output=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("image")
    parser.add_argument("--logdir", type=Path, default=Path("/tmp/caging-compose-smoke"))
    args = parser.parse_args()
    args.logdir.mkdir(parents=True, exist_ok=True)
    compose = yaml.safe_load((ROOT / "compose.yaml").read_text())["services"]
    api_key = secrets.token_urlsafe(16)
    shell_env = {**os.environ, "CAGING_API_KEYS": f"{api_key}:compose"}
    with postgres_database() as db_url, contextlib.ExitStack() as stack:
        loc = Localizer(db_url, empty_redis())
        procs = {}
        health = {"scheduler": 8787, "worker": 8789}
        for name in ("scheduler", "worker", "api"):
            replicas = int((compose[name].get("deploy") or {}).get("replicas", 1))
            for i in range(replicas):
                label = f"{name}-{i}" if replicas > 1 else name
                # Replicas share the host network here: each needs its own dashboard port.
                loc.ports[8789] = free_port()
                argv, env = service_spec(name, compose[name], args.image, shell_env)
                argv, env = [loc.text(a) for a in argv], loc.env(env)
                print(f"[compose] {label}: {' '.join(argv)}", flush=True)
                procs[label] = stack.enter_context(container_process(args.image, label, argv, env, args.logdir))
                if name in health:
                    wait_http(f"http://127.0.0.1:{loc.ports[health[name]]}/health", procs[label],
                              args.logdir / f"{label}.log")
        api_url = f"http://127.0.0.1:{loc.ports[8000]}"
        wait_http(f"{api_url}/readyz", procs["api"], args.logdir / "api.log")
        print(f"[compose] /readyz: {httpx.get(api_url + '/readyz').text}", flush=True)
        print(f"[compose] {run_one_job(api_url, api_key)}", flush=True)
        n_workers, compute_s = scheduler_counts(f"http://127.0.0.1:{loc.ports[8787]}/metrics")
        print(f"[compose] scheduler: {n_workers} workers, {compute_s:.3f} s of task compute", flush=True)
        if n_workers != sum(label.startswith("worker") for label in procs) or compute_s <= 0:
            raise SystemExit("the job did not run on the compose workers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
