"""One job through a running service: register, submit, poll, read (used by container_smoke.sh).

Registers an I-beam outline, submits a ``cage2d`` job around a grasp squeezing its waist,
long-polls it to the end and checks the answer is a real cage: caged, an escape opening
within the bounds its geometry gives, caging sets ordered. Exit 0 on success, 1 with a message.

Usage: python scripts/smoke_job.py --base-url http://127.0.0.1:8000 --api-key KEY
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.servers import IBEAM, IBEAM_ESCAPE_BOUNDS, IBEAM_GRASP  # noqa: E402


def run(base_url: str, api_key: str, timeout_s: float = 120.0) -> str:
    """Do the cycle; return a one-line summary or raise ``AssertionError``."""
    with httpx.Client(base_url=base_url, headers={"Authorization": f"Bearer {api_key}"}, timeout=30.0) as client:
        resp = client.post("/v1/objects", json={"type": "polygon", "vertices": IBEAM})
        assert resp.status_code in (200, 201), f"register: HTTP {resp.status_code} {resp.text[:300]}"
        object_id = resp.json()["id"]
        resp = client.post("/v1/jobs", json={"kind": "cage2d", "object_id": object_id, "grasp": IBEAM_GRASP})
        assert resp.status_code in (200, 202), f"submit: HTTP {resp.status_code} {resp.text[:300]}"
        location = resp.headers["location"]
        deadline = time.monotonic() + timeout_s
        while True:
            resp = client.get(location, params={"wait": 10})
            assert resp.status_code == 200, f"poll: HTTP {resp.status_code} {resp.text[:300]}"
            job = resp.json()
            if job["status"] not in ("queued", "running"):
                break
            assert time.monotonic() < deadline, f"job {job['id']} still {job['status']} after {timeout_s:.0f} s"
        assert job["status"] == "succeeded", f"job {job['id']} {job['status']}: {job.get('problem')}"
        result = job["result"]
        assert result["caged"], "the grasp squeezing the waist is reported as not caged"
        sigma = result["escape_opening"]
        lo, hi = IBEAM_ESCAPE_BOUNDS
        within = sigma is not None and lo < sigma and (sigma <= hi or math.isclose(sigma, hi))
        assert within, f"escape opening {sigma!r} outside ({lo}, {hi}]"
        sets = result["caging_sets"]
        assert sets, "no caging set around the waist grasp"
        limits = [s["max_opening"] for s in sets]
        assert limits == sorted(limits), f"punctures not ordered: {limits}"
        return f"job {job['id']} succeeded: escape opening {sigma:.4g}, {len(sets)} caging set(s)"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base-url", required=True)
    parser.add_argument("--api-key", required=True)
    args = parser.parse_args()
    try:
        print(run(args.base_url, args.api_key))
    except (AssertionError, httpx.HTTPError, KeyError) as exc:
        print(f"smoke job failed: {exc!r}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
