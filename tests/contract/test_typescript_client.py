"""A TypeScript client generated from the schema gets typed job results (issue 16, item 7).

``openapi-typescript`` (pinned, run with ``npx`` from the npm registry) turns the pinned
schema (``openapi.snapshot.json``, which ``test_openapi_snapshot`` keeps equal to the served
one) into types; ``tsc --strict`` then compiles a function that narrows a job on ``kind`` and
reads robust3 and cage3d results through their own types, and must refuse one that reads a
robust3 field from a cage2d result. Before, ``Job.result`` was ``{[key: string]: unknown}`` and
``Job.kind`` a string, so both compiled or neither did.

Needs node and npx (the npm registry reachable); outside CI the test is skipped without them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

OPENAPI_TYPESCRIPT = "openapi-typescript@7.13.0"
TYPESCRIPT = "typescript@5.6.3"
SNAPSHOT = Path(__file__).with_name("openapi.snapshot.json")

GOOD = """\
import type { components, operations } from "./schema";
type Job = operations["jobs-get"]["responses"][200]["content"]["application/json"];
type Listed = operations["jobs-list"]["responses"][200]["content"]["application/json"]["items"][number];
export function verdict(job: Job | Listed): string | undefined {
  if (job.kind === "robust3") {
    const v: "caging" | "escape" | "infeasible" | "invalid" | undefined = job.result?.queries?.[0]?.verdict;
    const incomplete: boolean | undefined = job.result?.h?.may_be_incomplete;
    return incomplete ? "incomplete" : v;
  }
  if (job.kind === "cage3d") {
    const r: components["schemas"]["Cage3DResult"] | null | undefined = job.result;
    return r ? "3d" : undefined;
  }
  if (job.kind === "cage2d") {
    const caged: boolean | undefined = job.result?.caged;
    return caged ? "caged" : undefined;
  }
  return job.kind;
}
"""

BAD = """\
import type { operations } from "./schema";
type Job = operations["jobs-get"]["responses"][200]["content"]["application/json"];
export function wrong(job: Job): unknown {
  if (job.kind === "cage2d") {
    return job.result?.queries;
  }
  return undefined;
}
"""


@pytest.fixture(scope="module")
def npx(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, Path]:
    tool = shutil.which("npx")
    if tool is None or shutil.which("node") is None:
        if os.environ.get("CI"):
            pytest.fail("node and npx are needed in CI for the TypeScript client test")
        pytest.skip("node/npx not installed: the generated TypeScript client cannot be checked here")
    work = tmp_path_factory.mktemp("ts-client")
    (work / "openapi.json").write_text(SNAPSHOT.read_text())
    proc = subprocess.run(
        [tool, "--yes", OPENAPI_TYPESCRIPT, "openapi.json", "-o", "schema.d.ts"],
        cwd=work, capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return tool, work


def _tsc(npx: tuple[str, Path], name: str, source: str) -> subprocess.CompletedProcess[str]:
    tool, work = npx
    (work / name).write_text(source)
    return subprocess.run(
        [tool, "--yes", "-p", TYPESCRIPT, "tsc", "--noEmit", "--strict", name],
        cwd=work, capture_output=True, text=True, timeout=600,
    )


def test_job_kind_narrows_to_the_kinds_result_type(npx: tuple[str, Path]) -> None:
    schema = (npx[1] / "schema.d.ts").read_text()
    for name in ("Robust3Result", "Cage3DResult", "Robust3Job", "Cage3DJob"):
        assert f"        {name}: {{" in schema, name
    proc = _tsc(npx, "good.ts", GOOD)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_reading_another_kinds_result_does_not_compile(npx: tuple[str, Path]) -> None:
    proc = _tsc(npx, "bad.ts", BAD)
    assert proc.returncode != 0
    assert "Property 'queries' does not exist" in proc.stdout, proc.stdout
