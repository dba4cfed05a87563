"""Jobs: requests of each built-in kind, job status, and job listings.

A job request names its ``kind``; the union of all registered kinds is built
by :mod:`service.kinds` (so kinds from other families plug in without editing
this file). Each request refers to a registered object by ``object_id`` or
carries the geometry inline in ``object``.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any, Literal

from pydantic import ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from .base import Model
from .cage2d import MAX_INDEX, GraspSpec2D
from .objects import ObjectCreate
from .problem import Problem

__all__ = [
    "JobStatus",
    "JobStatusField",
    "JobRequestBase",
    "HOLE_DESCRIPTION",
    "hole_field",
    "Cage2DOptions",
    "Cage2DJobRequest",
    "Grasps2DJobRequest",
    "JobBase",
    "Job",
    "JobProgress",
    "JobListBase",
    "JobList",
]


class JobStatus(StrEnum):
    """Where a job is: ``queued`` and ``running`` are unfinished, the other three finished.

    Members are strings (``JobStatus.QUEUED == "queued"``), so store rows and JSON compare
    with them directly.

    Examples
    --------
    >>> JobStatus("failed").is_finished
    True
    >>> [str(s) for s in JobStatus.unfinished()]
    ['queued', 'running']
    """

    QUEUED = "queued"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"

    @classmethod
    def finished(cls) -> tuple[JobStatus, ...]:
        """The statuses a job never leaves by itself: succeeded, failed, cancelled."""
        return (cls.SUCCEEDED, cls.FAILED, cls.CANCELLED)

    @classmethod
    def unfinished(cls) -> tuple[JobStatus, ...]:
        """The statuses of a job that still runs or waits to: queued, running."""
        return (cls.QUEUED, cls.RUNNING)

    @property
    def is_finished(self) -> bool:
        """Whether this status is one of :meth:`finished`."""
        return self in JobStatus.finished()


JobStatusField = Literal[
    JobStatus.QUEUED, JobStatus.RUNNING, JobStatus.SUCCEEDED, JobStatus.FAILED, JobStatus.CANCELLED
]
"""The type of a status field or query: validates to :class:`JobStatus` members and is published
inline as a string enum, as it always was (a plain enum field would add a ``JobStatus`` schema
and change generated clients). ``tests/service/test_job_status.py`` checks it lists every member."""


class JobRequestBase(Model):
    """Fields every job request has: the object, by id or inline."""

    object_id: str | None = Field(default=None, description="Id of a registered object.")
    object: ObjectCreate | None = Field(default=None, description="Inline geometry (registered on the way in).")
    numbering: Literal["canonical", "input"] = Field(
        default="canonical",
        description="Which numbering the request's feature references (vertex, edge and face indices, arc lengths "
        "s, triads) use. canonical: the object's canonical geometry (GET /v1/objects/{id}). input: the inline "
        "object exactly as sent in this request (its vertex order, start vertex and orientation; mesh edges are "
        "the sorted unique vertex pairs of its faces); needs inline object, since an object registered twice in "
        "different orders has one id. The job's request shows the references mapped to canonical numbering "
        "(so the field is absent there), and every answer uses canonical numbering (the object report's index_map and face_map translate).",
    )

    @model_validator(mode="after")
    def _one_object(self) -> JobRequestBase:
        if (self.object_id is None) == (self.object is None):
            raise ValueError("give exactly one of object_id or object")
        if self.numbering == "input" and self.object is None:
            raise PydanticCustomError(
                "numbering_needs_object",
                "numbering=input refers to inline geometry: send the object inline, or give canonical indices "
                "(GET /v1/objects/{id}; its report.index_map maps input vertices)",
            )
        return self


HOLE_DESCRIPTION = (
    "Both fingers inside hole K of the object (thesis Fig. 2.19a; null, the default: both outside). K numbers the "
    "object's canonical holes (GET /v1/objects/{id}: geometry.holes) or, with numbering: input, the inline object's "
    "holes as sent (the report's hole_map translates). Contact space is then that hole's boundary: feature "
    "references (vertex, edge, s) and every answer count along the hole's ring, canonical: geometry.holes[K], "
    "clockwise from its vertex 0; input: the ring as sent, from its vertex 0 in its direction. Escape means the "
    "fingers meet inside the hole. A hole the object does not have: bad_hole."
)
HOLE_UNSUPPORTED = (
    "Fingers inside a hole are not supported for this kind yet: leave null (fingers outside the object); a hole is "
    "refused with finger_in_hole, as is a finger placed inside one of the object's holes."
)


def hole_field(supported: bool = True) -> Any:
    """The ``hole`` field of a planar job request (described as supported by the kind or not)."""
    return Field(default=None, ge=0, le=MAX_INDEX, description=HOLE_DESCRIPTION if supported else HOLE_UNSUPPORTED)


class Cage2DOptions(Model):
    """How to answer a planar two-finger caging query."""

    method: Literal["auto", "search", "merge_tree"] = Field(
        default="auto",
        description=(
            "merge_tree: build the object's merge tree once (cached) and look the grasp up; "
            "search: lazy best-first search with its closed-list trace; auto: merge_tree."
        ),
    )
    tunnels: bool = Field(default=True, description="Follow tunnel (retraction) edges; off only to show they matter.")


class Cage2DJobRequest(JobRequestBase):
    """Caging sets, punctures and escape opening around one two-finger grasp of a polygon."""

    kind: Literal["cage2d"] = "cage2d"
    grasp: GraspSpec2D
    hole: int | None = hole_field()
    options: Cage2DOptions = Field(default_factory=Cage2DOptions)

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "cage2d",
                    "object": {
                        "type": "polygon",
                        "vertices": [[0, 0], [4, 0], [4, 1], [3, 1], [3, 3], [1, 3], [1, 1], [0, 1]],
                    },
                    "grasp": {"finger1": {"point": [1, 2]}, "finger2": {"point": [3, 2]}},
                }
            ]
        },
    )


class Grasps2DJobRequest(JobRequestBase):
    """All immobilizing grasps of a polygon with their escape openings (from its merge tree)."""

    kind: Literal["grasps2d"] = "grasps2d"
    hole: int | None = hole_field()

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"kind": "grasps2d", "object_id": "ob_c5066b760e9b66eb181516ae483357e33b6c8055"}]
        },
    )


class JobProgress(Model):
    """What a job is doing, updated while it runs."""

    phase: str = Field(
        description=(
            "queued; running (started, nothing more said yet); building <what> (a per-object table missing "
            "from the cache, e.g. building merge_tree, building tunnels3d); search (a best-first search); finished."
        ),
        examples=["search"],
    )
    fraction: float | None = Field(default=None, ge=0, le=1, description="Share done, when known (1 when finished).")
    nodes_explored: int | None = Field(default=None, ge=0, description="Nodes the running search has closed so far.")


class JobBase(Model):
    """Fields every job has, whatever its kind.

    The published job resource is one model per kind (``Cage2DJob``,
    ``Robust3Job``, ...: this base plus ``kind: Literal[...]`` and ``result``
    typed by the kind's result model), built by :func:`service.kinds.job_union`
    from the kind registry and discriminated by ``kind``.
    """

    id: str = Field(description="Derived from the tenant, the canonical request and the solver version.")
    status: JobStatusField
    progress: JobProgress
    object_id: str
    attempts: int = Field(ge=0, description="Times the job was handed to a worker.")
    created_at: float = Field(ge=0, allow_inf_nan=False, description="Unix time.")
    updated_at: float = Field(ge=0, allow_inf_nan=False, description="Unix time.")
    request: dict[str, Any] = Field(description="The canonical request (geometry replaced by object_id).")
    problem: Problem | None = Field(default=None, description="On failure or cancellation: why.")


class Job(JobBase):
    """A job of any kind, as the service builds it internally (the result untyped).

    Responses are serialised from this model; the schema that clients see is
    the per-kind union (:func:`service.kinds.job_union`), which every response
    validates against (tests/contract).
    """

    kind: str = Field(examples=["cage2d"])
    result: dict[str, Any] | None = Field(default=None, description="On success: the kind's result.")


class JobListBase(Model):
    """A page of jobs: the published model adds ``items`` typed by :func:`service.kinds.job_union`."""

    next_cursor: str | None = Field(default=None, description="Pass as ?cursor= to get the next page.")


class JobList(JobListBase):
    """One page of the tenant's jobs, newest first (internal form, see :class:`Job`)."""

    items: list[Job]
