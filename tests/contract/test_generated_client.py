"""A client generated from the served ``/openapi.json`` drives the whole job cycle.

``openapi-python-client`` generates a typed client from the running service's schema (with
``--fail-on-warning``: every operation must be generatable); the test then registers a
polygon, submits a cage2d job, polls it, reads the result and the drawing through that
client only, and checks that the generated models lose nothing: ``Model.from_dict(raw)
.to_dict() == raw`` for every response body.
"""

from __future__ import annotations

import importlib
import json
import math
import subprocess
import sys
import time
from types import ModuleType
from typing import Any, Iterator

import httpx
import pytest

from bench.servers import IBEAM, IBEAM_ESCAPE_BOUNDS, IBEAM_GRASP, LiveService
from tests.tooling import installed_tool

PACKAGE = "caging_client"
GENERATOR_CONFIG = f"""\
package_name_override: {PACKAGE}
project_name_override: caging-client
content_type_overrides:
  image/svg+xml: text/plain
  model/gltf-binary: application/octet-stream
"""


def _work_around_generator_bugs(spec: dict[str, Any]) -> dict[str, Any]:
    """The served schema, minus what openapi-python-client 0.29 turns into broken code.

    A *required* request body with several content types (``POST /v1/objects``: JSON or a
    multipart mesh upload) generates ``body: ... | Unset = UNSET`` without importing
    ``Unset`` (upstream issue openapi-python-client#1451), so the module does not import.
    Only the multipart alternative of such bodies is dropped; the JSON bodies this test
    sends are generated from the served schema unchanged.
    """
    for item in spec["paths"].values():
        for op in item.values():
            body = op.get("requestBody") if isinstance(op, dict) else None
            if body and body.get("required") and len(body.get("content", {})) > 1:
                body["content"].pop("multipart/form-data", None)
    return spec


@pytest.fixture(scope="module")
def client_pkg(live: LiveService, tmp_path_factory: pytest.TempPathFactory) -> Iterator[ModuleType]:
    """The generated package, imported from a temporary directory."""
    generator = installed_tool("openapi-python-client")
    assert generator, "openapi-python-client not on PATH: python -m pip install -e '.[test]'"
    tmp = tmp_path_factory.mktemp("generated-client")
    spec = tmp / "openapi.json"
    spec.write_text(json.dumps(_work_around_generator_bugs(httpx.get(f"{live.base_url}/openapi.json", timeout=30).json())))
    (tmp / "config.yaml").write_text(GENERATOR_CONFIG)
    proc = subprocess.run(
        [generator, "generate", "--path", str(spec), "--config", str(tmp / "config.yaml"), "--meta", "none",
         "--output-path", str(tmp / PACKAGE), "--fail-on-warning"],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    sys.path.insert(0, str(tmp))
    try:
        for name in [m for m in sys.modules if m == PACKAGE or m.startswith(PACKAGE + ".")]:
            del sys.modules[name]
        yield importlib.import_module(PACKAGE)
    finally:
        sys.path.remove(str(tmp))


def _mod(pkg: ModuleType, name: str) -> Any:
    return importlib.import_module(f"{pkg.__name__}.{name}")


def _roundtrip(model_cls: Any, raw: dict[str, Any]) -> Any:
    obj = model_cls.from_dict(raw)
    assert json.loads(json.dumps(obj.to_dict())) == raw, f"{model_cls.__name__} does not round-trip the response"
    return obj


def test_generated_client_register_submit_poll_read(client_pkg: ModuleType, live: LiveService) -> None:
    models = _mod(client_pkg, "models")
    objects_create = _mod(client_pkg, "api.objects.objects_create")
    objects_get = _mod(client_pkg, "api.objects.objects_get")
    jobs_create = _mod(client_pkg, "api.jobs.jobs_create")
    jobs_get = _mod(client_pkg, "api.jobs.jobs_get")
    jobs_list = _mod(client_pkg, "api.jobs.jobs_list")
    jobs_render = _mod(client_pkg, "api.jobs.jobs_render")
    client = client_pkg.AuthenticatedClient(base_url=live.base_url, token=live.api_key, timeout=httpx.Timeout(60.0))

    with client:
        # Register: another start vertex and the reversed orientation give the same id.
        created = objects_create.sync_detailed(client=client, body=models.PolygonInput(vertices=IBEAM))
        assert created.status_code in (200, 201), created.content
        obj = _roundtrip(models.ObjectOut, json.loads(created.content))
        again = objects_create.sync_detailed(client=client, body=models.PolygonInput(vertices=(IBEAM[5:] + IBEAM[:5])[::-1]))
        assert again.parsed.id == obj.id
        assert objects_get.sync(obj.id, client=client).id == obj.id

        # Submit: 202 with a Location naming the job.
        grasp = models.GraspSpec2D.from_dict(IBEAM_GRASP)
        submitted = jobs_create.sync_detailed(client=client, body=models.Cage2DJobRequest(grasp=grasp, object_id=obj.id))
        assert submitted.status_code in (200, 202), submitted.content
        job = _roundtrip(models.Cage2DJob, json.loads(submitted.content))
        if submitted.status_code == 202:
            assert submitted.headers["location"].endswith(f"/v1/jobs/{job.id}")

        # Poll with the long poll until the job is finished.
        deadline = time.monotonic() + 120
        while str(job.status) in ("queued", "running"):
            assert time.monotonic() < deadline, f"job {job.id} still {job.status}"
            polled = jobs_get.sync_detailed(job.id, client=client, wait=10.0)
            assert polled.status_code == 200, polled.content
            job = _roundtrip(models.Cage2DJob, json.loads(polled.content))
            # The response is the discriminated union: the generated client picks the kind's model.
            assert isinstance(polled.parsed, models.Cage2DJob)
        assert str(job.status) == "succeeded", job.to_dict().get("problem")

        # Read: the result is typed as the generated Cage2DResult.
        assert isinstance(job.result, models.Cage2DResult)
        result = _roundtrip(models.Cage2DResult, job.result.to_dict())
        assert result.caged is True
        lo, hi = IBEAM_ESCAPE_BOUNDS
        assert lo < result.escape_opening and (result.escape_opening <= hi or math.isclose(result.escape_opening, hi))
        openings = [s.max_opening for s in result.caging_sets]
        assert openings and openings == sorted(openings)
        assert openings[-1] == pytest.approx(result.escape_opening), "the maximal set ends at the escape opening"

        listed = jobs_list.sync(client=client)
        assert job.id in [j.id for j in listed.items]

        drawing = jobs_render.sync_detailed(job.id, client=client)
        assert drawing.status_code == 200
        assert drawing.headers["content-type"].startswith("image/svg+xml")
        assert b"<svg" in drawing.content

        # Errors come back as the generated Problem model.
        missing = objects_get.sync_detailed("ob_" + "0" * 40, client=client)
        assert missing.status_code == 404
        problem = _roundtrip(models.Problem, json.loads(missing.content))
        assert problem.status == 404 and problem.code


def test_generated_client_gets_typed_robust3_results(client_pkg: ModuleType, live: LiveService) -> None:
    """Job results are typed per kind (issue 16, item 7): a robust3 job's result is a Robust3Result."""
    models = _mod(client_pkg, "models")
    objects_create = _mod(client_pkg, "api.objects.objects_create")
    jobs_create = _mod(client_pkg, "api.jobs.jobs_create")
    jobs_get = _mod(client_pkg, "api.jobs.jobs_get")
    client = client_pkg.AuthenticatedClient(base_url=live.base_url, token=live.api_key, timeout=httpx.Timeout(60.0))
    for name in ("Cage2DJob", "Grasps2DJob", "Cage3DJob", "Robust3Job", "Cage3DResult", "Robust3Result"):
        assert hasattr(models, name), name
    with client:
        created = objects_create.sync_detailed(client=client, body=models.PolygonInput(vertices=[[0, 0], [4, 0], [2, 3]]))
        oid = json.loads(created.content)["id"]
        body = models.Robust3JobRequest.from_dict(
            {"kind": "robust3", "object_id": oid, "triads": [[0, 1, 2]], "shapes": [[2.5, 2.5, 2.5]], "grid": None}
        )
        submitted = jobs_create.sync_detailed(client=client, body=body)
        assert submitted.status_code in (200, 202), submitted.content
        job = submitted.parsed
        deadline = time.monotonic() + 120
        while str(job.status) in ("queued", "running"):
            assert time.monotonic() < deadline
            polled = jobs_get.sync_detailed(job.id, client=client, wait=10.0)
            job = polled.parsed
        assert isinstance(job, models.Robust3Job) and str(job.status) == "succeeded"
        assert isinstance(job.result, models.Robust3Result)
        assert str(job.result.queries[0].verdict) == "caging"
        _roundtrip(models.Robust3Job, json.loads(polled.content if "polled" in locals() else submitted.content))


def test_generated_client_without_key_gets_a_401_problem(client_pkg: ModuleType, live: LiveService) -> None:
    models = _mod(client_pkg, "models")
    objects_create = _mod(client_pkg, "api.objects.objects_create")
    with client_pkg.Client(base_url=live.base_url) as anonymous:
        resp = objects_create.sync_detailed(client=anonymous, body=models.PolygonInput(vertices=IBEAM))
    assert resp.status_code == 401
    assert isinstance(resp.parsed, models.Problem) and resp.parsed.code
