"""Mutated real files uploaded to a real ``caging serve``: 2xx or a 4xx problem, never a 500.

The same seeded mutations as ``test_readers``, sent as ``POST /v1/objects`` uploads (a third
of them under a name without a known extension, so the content decides the format). Every
answer must be a 2xx object or a 4xx ``application/problem+json`` body with a stable code;
no 5xx, no request over the client's time limit, and the service healthy afterwards with
no unhandled error in its log.
"""

from __future__ import annotations

import collections
import re
from pathlib import Path
from typing import Iterator

import httpx
import pytest

from bench.servers import LiveService, embedded_service

from .conftest import CASE_LIMIT_S, HTTP_PER_FILE, SLOW_HTTP_PER_FILE, seed
from .mutations import cases, real_files

CODE = re.compile(r"^[a-z][a-z0-9_]*$")


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveService]:
    # A fuzzer sends faster than a fleet: the rate limit is not what is tested here.
    env = {"CAGING_RATE_LIMIT_PER_S": "100000", "CAGING_RATE_BURST": "100000", "CAGING_WORKERS": "1"}
    with embedded_service(tmp_path_factory.mktemp("hostile-upload"), extra_env=env, tenant="fuzz") as live:
        yield live


def _upload_all(live: LiveService, per_file: int) -> tuple[collections.Counter, list[str]]:
    tally: collections.Counter = collections.Counter()
    failures: list[str] = []
    with httpx.Client(base_url=live.base_url, headers=live.headers, timeout=CASE_LIMIT_S * 3) as client:
        for i, case in enumerate(cases(per_file, seed())):
            name = case.path.name if i % 3 else "upload.bin"
            form = {"part": "0"} if case.planar else None
            try:
                r = client.post("/v1/objects", files={"file": (name, case.data)}, data=form)
            except httpx.HTTPError as exc:
                failures.append(f"{case.id}: no answer ({type(exc).__name__}: {exc})")
                continue
            if r.status_code < 400:
                tally[str(r.status_code)] += 1
                continue
            ok = 400 <= r.status_code < 500 and r.headers.get("content-type", "").startswith("application/problem+json")
            code = r.json().get("code", "") if ok else ""
            tally[f"{r.status_code} {code}"] += 1
            if not (ok and CODE.match(code)):
                failures.append(f"{case.id} as {name}: HTTP {r.status_code} {r.text[:300]}")
    # A new connection: the service may close a connection after refusing a body unread.
    health = httpx.get(f"{live.base_url}/healthz", timeout=CASE_LIMIT_S)
    if health.status_code != 200:
        failures.append(f"/healthz after the run: HTTP {health.status_code}")
    log = Path(live.log_path).read_text(errors="replace")
    if "unhandled error" in log or "internal_error" in log:
        failures.append("the service logged an unhandled error")
    return tally, failures


def test_mutated_uploads_get_a_result_or_a_4xx_problem(server: LiveService, record_property) -> None:
    tally, failures = _upload_all(server, HTTP_PER_FILE)
    record_property("outcomes", dict(tally))
    print("upload outcomes:", dict(sorted(tally.items())))
    assert not failures, "\n".join(failures)
    assert sum(tally.values()) == HTTP_PER_FILE * len(real_files())


@pytest.mark.slow
@pytest.mark.timeout(3600)
def test_many_mutated_uploads(server: LiveService, record_property) -> None:
    tally, failures = _upload_all(server, SLOW_HTTP_PER_FILE)
    record_property("outcomes", dict(tally))
    print("upload outcomes:", dict(sorted(tally.items())))
    assert not failures, "\n".join(failures)
