"""``/v1/cage2d``: the synchronous planar query for small inputs."""

from __future__ import annotations

from typing import Any

from anyio import to_thread
from fastapi import APIRouter, Request, Response
from pydantic import TypeAdapter

from schemas.cage2d import Cage2DResult
from schemas.jobs import Cage2DJobRequest

from ..deps import ServicesDep, Tenant
from ..jobs import canonical_request
from ..kinds import get_kind, job_model
from ..objects import object_holes
from ..problems import OBJECT_NOT_FOUND, PROBLEM_RESPONSES
from ..services import Services
from .objects import finished_or_accepted
from .responses import encoded_response
from .strict import strict_body

__all__ = ["router", "memory_answer", "ADAPTER"]

router = APIRouter(prefix="/v1", tags=["cage2d"], responses=PROBLEM_RESPONSES)
_adapter: TypeAdapter[Cage2DJobRequest] = TypeAdapter(Cage2DJobRequest)
ADAPTER = _adapter
"""The strict validator of the body (:mod:`service.fastpath` validates with the same one)."""


def _query(canonical: dict[str, Any]) -> dict[str, Any]:
    """What an answer depends on besides the object: the canonical request without its object id."""
    return {key: value for key, value in canonical.items() if key != "object_id"}


def memory_answer(services: Services, tenant: str, body: Cage2DJobRequest) -> bytes | None:
    """The answer's response body when this process has the tenant's object and the answer in memory, else None.

    No I/O and no side effect but the cache-hit count: the route's hot path without the route.
    """
    known = services.objects.peek(tenant, body.object_id) if body.object_id is not None else None
    if known is None or known["kind"] != "polygon":
        return None
    return services.answers.cached_cage2d(known["id"], _query(canonical_request(body, known["id"])))


@router.post(
    "/cage2d",
    name="solve",
    summary="Cage a polygon around a grasp, synchronously",
    description=(
        "Answers from the object's cached merge tree when there is one (milliseconds). Otherwise runs the `cage2d` "
        "job and answers when it finishes within CAGING_SYNC_BUDGET_S, or 202 with the job's Location when not. "
        "With `hole: K` both fingers are inside hole K of the object (its own merge tree, cached per object and hole)."
    ),
    response_model=Cage2DResult,
    responses={
        202: {
            "model": job_model(get_kind("cage2d")),
            "description": "Taking longer than the budget; poll the Location.",
        },
        404: OBJECT_NOT_FOUND,
    },
)
async def solve_cage2d(request: Request, body: Cage2DJobRequest, services: ServicesDep, tenant: Tenant) -> Response:
    body = await strict_body(request, _adapter)
    # Hot path: a known object and an answer already computed cost no I/O and no thread hop.
    known = services.objects.peek(tenant, body.object_id) if body.object_id is not None else None
    checked = known is None or known["kind"] != "polygon"
    if known is None or checked:
        obj, canonical = await services.jobs.resolve(tenant, body)
    else:
        obj, canonical = known, canonical_request(body, known["id"])
        if object_holes(known["geometry"]):
            # Which ring a point finger is on (the outer one or a hole's) is the check's to
            # say, before a cached tree of the wrong ring answers grasp_off_boundary.
            await services.jobs.check(body.kind, obj, canonical)
            checked = True
    query = _query(canonical)
    answer = services.answers.cached_cage2d(obj["id"], query)
    if answer is None:
        answer = await to_thread.run_sync(services.answers.cage2d, obj["id"], obj["geometry"], query)
    if answer is not None:
        return encoded_response(answer)
    if not checked:
        await services.jobs.check(body.kind, obj, canonical)
    row, _ = await services.jobs.create_canonical(tenant, body.kind, obj["id"], canonical)
    row = await services.jobs.wait(tenant, row["id"], services.settings.sync_budget_s)
    return finished_or_accepted(row)
