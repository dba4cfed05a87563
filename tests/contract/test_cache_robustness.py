"""A cache entry the service cannot read is a miss, never a 500.

Cache entries outlive the process that wrote them (a cache directory, or Redis shared by
every replica across deploys), so an entry written by an older build, or damaged, must be
rebuilt rather than crash the request. Found running the load benchmark in the distributed
mode: a merge tree cached in Redis by an earlier build of the same solver version lacked an
array the current loader reads (``KeyError: 'table_nodes_total'``), and every
``GET /v1/objects/{id}/grasps`` of that object answered 500.

The test writes entries like that itself: it builds a merge tree, stops the service,
replaces every cache file by a well-formed npz without the expected arrays (or, in the slow
run, by bytes that are no npz at all), starts the service again on the same directories and
asks again.
"""

from __future__ import annotations

import io
import time
from pathlib import Path

import httpx
import numpy as np
import pytest

from bench.servers import IBEAM, LiveService, embedded_service


def _grasps(live: LiveService, object_id: str) -> httpx.Response:
    """The grasp listing, following a 202 to the end of its job."""
    url = f"{live.base_url}/v1/objects/{object_id}/grasps"
    resp = httpx.get(url, headers=live.headers, timeout=60)
    deadline = time.monotonic() + 120
    while resp.status_code == 202 and time.monotonic() < deadline:
        httpx.get(f"{live.base_url}{resp.headers['location']}", params={"wait": 10}, headers=live.headers, timeout=60)
        resp = httpx.get(url, headers=live.headers, timeout=60)
    return resp


def _stale_npz() -> bytes:
    buf = io.BytesIO()
    np.savez(buf, written_by_an_older_build=np.arange(3))
    return buf.getvalue()


ONE_WORKER = {"CAGING_WORKERS": "1"}
"""Two service starts per case: one worker process each keeps the start short."""


@pytest.mark.parametrize(
    "replacement", ["stale-npz", pytest.param("garbage", marks=pytest.mark.slow)]
)
def test_unreadable_cache_entries_are_rebuilt(tmp_path: Path, replacement: str) -> None:
    with embedded_service(tmp_path, ONE_WORKER, tenant="cache") as live:
        created = httpx.post(f"{live.base_url}/v1/objects", json={"type": "polygon", "vertices": IBEAM},
                             headers=live.headers, timeout=60)
        assert created.status_code in (200, 201), created.text
        object_id = created.json()["id"]
        first = _grasps(live, object_id)
        assert first.status_code == 200, first.text[:300]

    entries = [p for p in (tmp_path / "cache").rglob("*") if p.is_file()]
    assert entries, "the merge tree was not written to the cache directory"
    payload = _stale_npz() if replacement == "stale-npz" else b"\x00not an npz\xff" * 7
    for path in entries:
        path.write_bytes(payload)

    with embedded_service(tmp_path, ONE_WORKER, tenant="cache") as live:
        again = _grasps(live, object_id)
        assert again.status_code == 200, f"HTTP {again.status_code} {again.text[:300]}"
        assert again.json()["grasps"] == first.json()["grasps"]
