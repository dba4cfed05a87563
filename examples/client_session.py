"""A client session against a running service: register a part, list its grasps, cage one.

Start the service first (``caging serve``, the embedded default), then::

    python examples/client_session.py                      # http://127.0.0.1:8000
    python examples/client_session.py http://host:8000 KEY  # another service, with an API key

Only ``httpx`` is needed on the client's side; nothing here imports the solver.
"""

from __future__ import annotations

import sys
from pathlib import Path

import httpx

PART = Path(__file__).resolve().parent / "wrench.dxf"


def main(base_url: str = "http://127.0.0.1:8000", api_key: str | None = None) -> None:
    headers = {"X-API-Key": api_key} if api_key else {}
    with httpx.Client(base_url=base_url, headers=headers, timeout=60) as api:
        # Register the outline. The id is the hash of the canonical geometry, so registering
        # the same part again (another file format, start vertex or orientation) gives the same id.
        with PART.open("rb") as fh:
            obj = api.post("/v1/objects", files={"file": (PART.name, fh)})
        obj.raise_for_status()
        object_id = obj.json()["id"]
        print(f"object {object_id}: {obj.json()['n_vertices']} vertices")

        # Every immobilizing grasp, from the object's merge tree. A large part may still be
        # building it: then the answer is 202 with the job to wait for.
        r = api.get(f"/v1/objects/{object_id}/grasps")
        if r.status_code == 202:
            api.get(r.headers["location"], params={"wait": 60})
            r = api.get(f"/v1/objects/{object_id}/grasps")
        r.raise_for_status()
        grasps = r.json()["grasps"]
        print(f"{len(grasps)} immobilizing grasps")

        # Cage the grasp with the widest margin between its opening and its escape opening.
        best = max(grasps, key=lambda g: g["escape_opening"] - g["opening"])
        job = api.post(
            "/v1/jobs",
            json={
                "kind": "cage2d",
                "object_id": object_id,
                "grasp": {
                    "finger1": {"point": best["finger1"]["point"]},
                    "finger2": {"point": best["finger2"]["point"]},
                },
            },
        )
        job.raise_for_status()
        # The job id derives from tenant, request and solver version: resubmitting returns the
        # same job (200) instead of a new one (202). Long-poll until it is done.
        done = api.get(job.headers["location"], params={"wait": 60}).json()
        if done["status"] != "succeeded":
            raise SystemExit(f"job {done['id']} ended {done['status']}: {done['problem']}")
        result = done["result"]
        print(f"caged: {result['caged']}, opening {best['opening']:.6g}, escape opening {result['escape_opening']:.6g}")
        for cage in result["caging_sets"]:
            print(f"  {cage['kind']} caging set below {cage['max_opening']:.6g}")

        # Errors are RFC 9457 problems with a stable code, never a bare 500.
        bad = api.post("/v1/objects", json={"type": "polygon", "vertices": [[0, 0], [2, 2], [2, 0], [0, 2]]})
        print(f"a bow tie: {bad.status_code} {bad.json()['code']}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
