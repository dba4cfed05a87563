"""``/v1/jobs``: submit, poll (long poll with ``wait``), list, cancel, render.

No ``from __future__ import annotations`` here: the request body type is
built at run time from the kind registry and must be a real object.
"""

from typing import Annotated, Any

from fastapi import APIRouter, Body, Query, Request, Response
from pydantic import TypeAdapter

from schemas.jobs import JobStatusField

from ..deps import ServicesDep, Tenant
from ..jobs import to_job
from ..kinds import job_list_model, job_union, request_union
from ..problems import JOB_NOT_FOUND, NO_RESULT_YET, OBJECT_NOT_FOUND, PROBLEM_RESPONSES
from ..render import GLB_VIEWS, svg_views
from .responses import accepted, json_response
from .strict import strict_body

__all__ = ["make_router"]


def make_router() -> APIRouter:
    """The jobs router; its request body is the union of the registered job kinds."""
    router = APIRouter(prefix="/v1/jobs", tags=["jobs"], responses=PROBLEM_RESPONSES)
    JobRequest = request_union()
    Job = job_union()
    JobList = job_list_model()
    adapter: TypeAdapter[Any] = TypeAdapter(JobRequest)

    @router.post(
        "",
        name="create",
        summary="Submit a job",
        description=(
            "The job id derives from the tenant, the canonical request and the solver version, so submitting the "
            "same request again returns the same job: 202 when it was queued now, 200 when it already existed."
        ),
        response_model=Job,
        status_code=202,
        responses={200: {"model": Job, "description": "The same request was submitted before."}, 404: OBJECT_NOT_FOUND},
    )
    async def create_job(
        request: Request,
        body: Annotated[JobRequest, Body()],  # type: ignore[valid-type]  # a union built at run time
        services: ServicesDep,
        tenant: Tenant,
    ) -> Response:
        body = await strict_body(request, adapter)
        row, created = await services.jobs.create(tenant, body)
        return accepted(to_job(row), 202 if created else 200)

    @router.get("", name="list", summary="List the tenant's jobs, newest first", response_model=JobList)
    async def list_jobs(
        services: ServicesDep,
        tenant: Tenant,
        limit: Annotated[int, Query(ge=1, le=100, description="Page size.")] = 20,
        cursor: Annotated[str | None, Query(max_length=512, description="next_cursor of the previous page.")] = None,
        status: Annotated[JobStatusField | None, Query(description="Only jobs in this status.")] = None,
    ) -> Response:
        page = await services.jobs.list(tenant, limit, cursor, status)
        return json_response(page.model_dump(mode="json"))

    @router.get(
        "/{job_id}",
        name="get",
        summary="Read a job (optionally waiting for it to finish)",
        response_model=Job,
        responses={404: JOB_NOT_FOUND},
    )
    async def get_job(
        job_id: str,
        services: ServicesDep,
        tenant: Tenant,
        wait: Annotated[
            float,
            Query(ge=0, le=600, description="Seconds to wait for the job to finish (capped by CAGING_MAX_WAIT_S)."),
        ] = 0,
    ) -> Response:
        row = await services.jobs.wait(tenant, job_id, min(wait, services.settings.max_wait_s))
        return json_response(to_job(row).model_dump(mode="json"))

    @router.delete(
        "/{job_id}",
        name="cancel",
        summary="Cancel an unfinished job, or delete a finished one",
        description=(
            "A queued or running job is cancelled: 200 with the job, now `cancelled` (it stays readable; submitting "
            "the same request again queues it anew). A finished job (succeeded, failed or cancelled) is deleted: "
            "204, and the id is 404 afterwards."
        ),
        response_model=Job,
        responses={204: {"description": "The finished job was deleted."}, 404: JOB_NOT_FOUND},
    )
    async def cancel_job(job_id: str, services: ServicesDep, tenant: Tenant) -> Response:
        if await services.lifecycle.delete_job(tenant, job_id):
            return Response(status_code=204)
        row = await services.jobs.cancel(tenant, job_id)
        return json_response(to_job(row).model_dump(mode="json"))

    @router.get(
        "/{job_id}/render.svg",
        name="render",
        summary="Draw a job's answer (SVG)",
        description=(
            "Views by kind (the first is the default): cage2d and grasps2d `plane` (the polygon and the grasps) and "
            "`contact_space` (the torus (s1, s2): contours of d, caging sets, closed list, tunnel edges); "
            "cage3d `projection` (the mesh from two sides with fingers, punctures and escape point); "
            "robust3 `regions` (bounding lines, regions, placement regions of the most robust shape, slices of H)."
        ),
        response_class=Response,
        responses={
            200: {"content": {"image/svg+xml": {}}, "description": "The drawing."},
            404: JOB_NOT_FOUND,
            409: NO_RESULT_YET,
        },
    )
    async def render_job(
        job_id: str,
        services: ServicesDep,
        tenant: Tenant,
        view: Annotated[
            str | None, Query(max_length=32, description="Which drawing (default: the kind's first view).")
        ] = None,
    ) -> Response:
        svg = await services.jobs.drawing(tenant, job_id, svg_views, view, "SVG")
        return Response(svg, media_type="image/svg+xml")

    @router.get(
        "/{job_id}/render.glb",
        name="render_glb",
        summary="A job's answer as a 3D scene (binary glTF)",
        description="cage3d: the mesh (node `object`) with the fingers of the grasp, punctures, start and escape point.",
        response_class=Response,
        responses={
            200: {"content": {"model/gltf-binary": {}}, "description": "The scene."},
            404: JOB_NOT_FOUND,
            409: NO_RESULT_YET,
        },
    )
    async def render_job_glb(job_id: str, services: ServicesDep, tenant: Tenant) -> Response:
        glb = await services.jobs.drawing(
            tenant, job_id, lambda kind: {"scene": GLB_VIEWS[kind]} if kind in GLB_VIEWS else {}, None, "glTF"
        )
        return Response(glb, media_type="model/gltf-binary")

    return router
