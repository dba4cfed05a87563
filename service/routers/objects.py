"""``/v1/objects``: register polygons and meshes, read them, list their grasps."""

from __future__ import annotations

from typing import Annotated, Any

from anyio import to_thread
from fastapi import APIRouter, Query, Request, Response
from pydantic import TypeAdapter

from schemas.cage2d import MAX_INDEX, Grasps2DResult
from schemas.jobs import Grasps2DJobRequest
from schemas.objects import ObjectCreate, ObjectOut

from ..deps import ServicesDep, Tenant
from ..errors import ServiceError
from ..jobs import to_job
from ..kinds import get_kind, job_model
from ..objects import MESH_FORMATS, OUTLINE_FORMATS, to_out
from ..problems import OBJECT_NOT_FOUND, PROBLEM_RESPONSES
from .responses import accepted, json_response
from .strict import strict_body

__all__ = ["router"]

router = APIRouter(prefix="/v1/objects", tags=["objects"], responses=PROBLEM_RESPONSES)
_create_adapter: TypeAdapter[Any] = TypeAdapter(ObjectCreate)

_UPLOAD_SCHEMA = {
    "type": "object",
    "required": ["file"],
    "properties": {
        "file": {
            "type": "string",
            "format": "binary",
            "description": (
                f"A mesh ({', '.join(MESH_FORMATS)}) or an outline ({', '.join(OUTLINE_FORMATS)}) file; its format is "
                "the declared `format`, else its extension, else told from its content."
            ),
        },
        "format": {
            "type": "string",
            "enum": list(MESH_FORMATS + OUTLINE_FORMATS),
            "description": "Overrides the file extension.",
        },
        "part": {
            "type": "integer",
            "minimum": 0,
            "description": "Which outline of a drawing with several (by decreasing area).",
        },
    },
}


# The hole of the docs' example (docs/holes.md): a peninsula reaching into it holds a grasp.
_MUSHROOM_HOLE = [[0, 0], [2.5, 0], [2.5, 2], [1.5, 2], [1.5, 3], [4.5, 3]]  # the stem's left side, the cap
_MUSHROOM_HOLE += [[4.5, 2], [3.5, 2], [3.5, 0], [6, 0], [6, 6], [0, 6]]  # the stem's right side, the hole's walls


@router.post(
    "",
    name="create",
    summary="Register a polygon or mesh",
    description=(
        "JSON body: a polygon vertex list (optionally with holes), a GeoJSON polygon (its interior rings are holes), "
        "or an inline mesh. Multipart: an STL, OBJ or PLY mesh or a WKT/DXF/SVG outline as `file` (holes kept). The "
        "id is the hash of the canonical geometry: the same shape with another start vertex, orientation, order of "
        "holes or file format gets the same id. 201 when new for this tenant, 200 when known."
    ),
    response_model=ObjectOut,
    status_code=201,
    responses={
        200: {"model": ObjectOut, "description": "Already registered by this tenant."},
        415: PROBLEM_RESPONSES[422],
    },
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {
                "application/json": {
                    "schema": {"$ref": "#/components/schemas/ObjectCreate"},
                    "examples": {
                        "polygon": {
                            "value": {
                                "type": "polygon",
                                "vertices": [[0, 0], [4, 0], [4, 1], [3, 1], [3, 3], [1, 3], [1, 1], [0, 1]],
                            }
                        },
                        "geojson": {
                            "value": {
                                "type": "geojson",
                                "geojson": {
                                    "type": "Polygon",
                                    "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]],
                                },
                            }
                        },
                        "polygon_with_hole": {
                            "summary": "A frame whose hole has a peninsula (hole: 0 puts both fingers in the hole)",
                            "value": {
                                "type": "polygon",
                                "vertices": [[-1, -1], [7, -1], [7, 7], [-1, 7]],
                                "holes": [_MUSHROOM_HOLE],
                            },
                        },
                    },
                },
                "multipart/form-data": {"schema": _UPLOAD_SCHEMA},
            },
        }
    },
)
async def create_object(request: Request, services: ServicesDep, tenant: Tenant) -> Response:
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype == "multipart/form-data":
        canon = await _from_upload(request, services)
    elif ctype in ("application/json", "") or ctype.endswith("+json"):
        body = await strict_body(request, _create_adapter)
        canon = await to_thread.run_sync(services.objects.canonical_from_json, body)
    else:
        raise ServiceError(
            "unsupported_media_type",
            f"send application/json or multipart/form-data, not {ctype!r}",
            {"header": "content-type"},
            status=415,
        )
    out, created = await to_thread.run_sync(services.objects.save, tenant, canon)
    return json_response(out.model_dump(mode="json"), 201 if created else 200, {"Location": f"/v1/objects/{out.id}"})


async def _from_upload(request: Request, services: ServicesDep) -> Any:
    form = await request.form()
    upload = form.get("file")
    if upload is None or isinstance(upload, str):
        raise ServiceError("invalid_request", "the multipart body needs a file field named 'file'", {"field": "file"})
    fmt = form.get("format")
    part_raw = form.get("part")
    part = None
    if isinstance(part_raw, str) and part_raw != "":
        if not part_raw.isdigit():
            raise ServiceError(
                "invalid_request", f"part must be a non-negative integer, got {part_raw!r}", {"field": "part"}
            )
        part = int(part_raw)
    data = await upload.read()
    return await to_thread.run_sync(
        lambda: services.objects.canonical_from_file(
            upload.filename or "", data, fmt if isinstance(fmt, str) and fmt else None, part
        )
    )


@router.get(
    "/{object_id}",
    name="get",
    summary="Read a registered object",
    response_model=ObjectOut,
    responses={404: OBJECT_NOT_FOUND},
)
async def get_object(object_id: str, services: ServicesDep, tenant: Tenant) -> Response:
    row = await to_thread.run_sync(services.objects.get, tenant, object_id)
    return json_response(to_out(row).model_dump(mode="json"))


@router.delete(
    "/{object_id}",
    name="delete",
    summary="Delete this tenant's registration of an object",
    description=(
        "Removes the object and this tenant's jobs on it (unfinished ones are cancelled). Afterwards the object is "
        "404 for this tenant on every route; other tenants that registered the same geometry keep theirs. When no "
        "tenant holds the object any more, its cached merge trees and tunnel tables are removed too."
    ),
    status_code=204,
    response_class=Response,
    responses={204: {"description": "Deleted."}, 404: OBJECT_NOT_FOUND},
)
async def delete_object(object_id: str, services: ServicesDep, tenant: Tenant) -> Response:
    await services.lifecycle.delete_object(tenant, object_id)
    return Response(status_code=204)


@router.get(
    "/{object_id}/grasps",
    name="grasps",
    summary="All immobilizing grasps of a polygon",
    description=(
        "Read from the object's cached merge tree. When the tree is not built yet, a `grasps2d` job builds it: the "
        "answer comes directly if that takes less than the synchronous budget, else 202 with the job's Location. "
        "With `hole=K`, the grasps of both fingers inside hole K (geometry.holes[K]; its own merge tree, cached "
        "per object and hole); positions, `s` and feature indices then count along that hole's ring."
    ),
    response_model=Grasps2DResult,
    responses={
        202: {"model": job_model(get_kind("grasps2d")), "description": "Still computing; poll the Location."},
        404: OBJECT_NOT_FOUND,
    },
)
async def object_grasps(
    object_id: str,
    services: ServicesDep,
    tenant: Tenant,
    hole: Annotated[
        int | None,
        Query(
            ge=0,
            le=MAX_INDEX,
            description="Both fingers inside hole K of the object (geometry.holes[K]); absent: both outside. A hole "
            "the object does not have: 422 bad_hole.",
        ),
    ] = None,
) -> Response:
    obj = await to_thread.run_sync(services.objects.get, tenant, object_id)
    if obj["kind"] != "polygon":
        raise ServiceError(
            "wrong_object_kind",
            f"object {object_id} is a {obj['kind']}; grasp listings are planar",
            {"object_id": object_id},
        )
    cached = await to_thread.run_sync(services.answers.grasps, object_id, obj["geometry"], hole)
    if cached is not None:
        return json_response(cached)
    row, _ = await services.jobs.create(tenant, Grasps2DJobRequest(object_id=object_id, hole=hole))
    row = await services.jobs.wait(tenant, row["id"], services.settings.sync_budget_s)
    return finished_or_accepted(row)


def finished_or_accepted(row: dict[str, Any]) -> Response:
    """The result of a finished job (its problem if it failed), else 202 with its Location."""
    job = to_job(row)
    if job.status == "succeeded":
        return json_response(job.result)
    if job.status == "failed" and job.problem is not None:
        body = job.problem.model_dump(mode="json", exclude_none=True)
        return json_response(
            body | {"job_id": job.id}, job.problem.status, {"Content-Type": "application/problem+json"}
        )
    return accepted(job)
