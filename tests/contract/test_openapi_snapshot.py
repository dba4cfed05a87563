"""The public OpenAPI schema is pinned: an accidental change to it fails here.

Generated clients depend on operation ids, model names and shapes, so any change to
``/openapi.json`` must be deliberate. To accept one, regenerate the snapshot and review the
diff like any other code change::

    CAGING_UPDATE_OPENAPI_SNAPSHOT=1 python -m pytest tests/contract/test_openapi_snapshot.py
    git diff tests/contract/openapi.snapshot.json

The snapshot is the schema of the app built in-process with default settings;
``test_served_schema_is_the_snapshot`` checks that a running ``caging serve`` serves the same.
"""

from __future__ import annotations

import difflib
import json
import os
import re
from pathlib import Path
from typing import Any

import httpx
import pytest

from bench.servers import LiveService
from service.app import create_app
from service.settings import Settings
from solver import SOLVER_VERSION

SNAPSHOT = Path(__file__).with_name("openapi.snapshot.json")
UPDATE_VAR = "CAGING_UPDATE_OPENAPI_SNAPSHOT"
METHODS = ("get", "post", "put", "patch", "delete")


VERSION_PLACEHOLDER = "<SOLVER_VERSION>"


def _canonical(schema: dict[str, Any]) -> str:
    """The schema as pinned: sorted keys, and ``info.version`` replaced by a placeholder.

    ``info.version`` is the solver version, raised whenever cached results change
    (``solver/__init__.py``); that is no change of the API's shape, and
    ``test_schema_version_is_the_solver_version`` checks it on its own.
    """
    pinned = {**schema, "info": {**schema.get("info", {}), "version": VERSION_PLACEHOLDER}}
    return json.dumps(pinned, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


@pytest.fixture(scope="module")
def schema(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    tmp = tmp_path_factory.mktemp("openapi")
    settings = Settings(database_url=f"sqlite:///{tmp / 'jobs.sqlite'}", cache_url=str(tmp / "cache"))
    return create_app(settings).openapi()


def _operations(schema: dict[str, Any]) -> list[tuple[str, str, dict[str, Any]]]:
    return [(m.upper(), p, op) for p, item in schema["paths"].items() for m, op in item.items() if m in METHODS]


def test_schema_matches_snapshot(schema: dict[str, Any]) -> None:
    current = _canonical(schema)
    if os.environ.get(UPDATE_VAR) == "1":
        SNAPSHOT.write_text(current)
        pytest.skip(f"snapshot rewritten: review `git diff {SNAPSHOT.name}` and commit it")
    assert SNAPSHOT.exists(), f"no snapshot yet: run with {UPDATE_VAR}=1"
    pinned = SNAPSHOT.read_text()
    if current != pinned:
        diff = "".join(difflib.unified_diff(pinned.splitlines(True), current.splitlines(True),
                                            "openapi.snapshot.json", "app.openapi()", n=2))
        pytest.fail(f"the OpenAPI schema changed; if deliberate, rerun with {UPDATE_VAR}=1 and commit.\n{diff[:6000]}")


def test_schema_version_is_the_solver_version(schema: dict[str, Any]) -> None:
    assert schema["info"]["version"] == SOLVER_VERSION


def test_operation_ids_are_stable_tag_name_pairs(schema: dict[str, Any]) -> None:
    ids = []
    for method, path, op in _operations(schema):
        op_id, tags = op.get("operationId", ""), op.get("tags") or []
        assert tags, f"{method} {path} has no tag"
        assert re.fullmatch(rf"{re.escape(tags[0])}-[a-z0-9_]+", op_id), f"{method} {path}: operationId {op_id!r}"
        assert op.get("summary"), f"{method} {path} has no summary"
        ids.append(op_id)
    assert len(ids) == len(set(ids)), "duplicate operationIds"


def test_errors_are_problem_json(schema: dict[str, Any]) -> None:
    for method, path, op in _operations(schema):
        for status, resp in op.get("responses", {}).items():
            if status.startswith(("4", "5")):
                content = resp.get("content", {})
                assert "application/problem+json" in content, f"{method} {path} {status}: {sorted(content)}"


def test_request_bodies_have_examples(schema: dict[str, Any]) -> None:
    comps = schema["components"]["schemas"]

    def has_example(node: Any, depth: int = 0) -> bool:
        if not isinstance(node, dict) or depth > 6:
            return False
        if "example" in node or "examples" in node:
            return True
        if "$ref" in node:
            return has_example(comps.get(node["$ref"].rsplit("/", 1)[-1]), depth + 1)
        subs = node.get("oneOf", []) + node.get("anyOf", []) + list(node.get("properties", {}).values())
        return any(has_example(s, depth + 1) for s in subs)

    for method, path, op in _operations(schema):
        body = op.get("requestBody", {}).get("content", {})
        for media, spec in body.items():
            if media == "application/json":
                assert has_example(spec) or has_example(spec.get("schema")), f"{method} {path}: no example"


def test_served_schema_is_the_snapshot(live: LiveService) -> None:
    served = httpx.get(f"{live.base_url}/openapi.json", timeout=30).json()
    assert SNAPSHOT.exists(), f"no snapshot yet: run with {UPDATE_VAR}=1"
    assert _canonical(served) == SNAPSHOT.read_text(), "the running service serves another schema than the snapshot"
