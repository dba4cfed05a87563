"""The job-kind registry: how a solver family plugs into the job API.

Every job has a ``kind`` (``cage2d``, ``grasps2d``, later ``cage3d``,
``robust3``). ``POST /v1/jobs`` accepts the discriminated union of the request
models of all registered kinds, and a worker runs a job by looking its kind up
here. Nothing else in the service needs to know a kind by name.

How to add a kind (the 3D and robust3 families do exactly this)
---------------------------------------------------------------
1. Write the request model in ``schemas/<family>.py``: a subclass of
   :class:`schemas.jobs.JobRequestBase` with ``kind: Literal["<name>"] =
   "<name>"`` (this is the discriminator) and the result model the runner's
   output validates against.
2. Write ``service/kinds_<family>.py`` with a runner
   ``run(ctx: RunContext, geometry: dict, request: dict) -> dict`` that calls
   the solver and returns a JSON-able result, and at import time call::

       register(JobKind(name="cage3d", request_model=Cage3DJobRequest,
                        result_model=Cage3DResult, object_kind="mesh",
                        run=run_cage3d, summary="Two-finger cage of a mesh"))

   ``geometry`` is the canonical object (``{"vertices": ..., "faces": ...}``),
   ``request`` the canonical request dict (``request_model.model_dump``).
   The runner executes on a Dask worker inside a sandbox child process with
   the job's wall-clock and memory limits; use ``ctx.cache`` for anything
   derived from the object alone (keyed by ``ctx.object_id``) and
   ``ctx.progress(fraction)`` to report progress (a search reports its
   nodes by itself through :mod:`solver.progress`, and ``ctx.miss(what)``
   sets the phase to ``building <what>``). Raise
   :class:`solver.errors.CagingError` for bad input: it becomes the job's
   problem with the error's ``code``.
3. Add the module path to :data:`KIND_MODULES` below. The API process and
   every worker import these modules, so the kind is known everywhere.

The published job resource follows from the registration: :func:`job_model`
makes ``<Result name minus "Result">Job`` (``Robust3Result`` -> ``Robust3Job``)
with ``kind: Literal[name]`` and ``result: <result_model> | None``, and
:func:`job_union` is the union of all of them that ``/v1/jobs`` publishes.

Optional: ``check(geometry, request) -> None`` runs in the API process when a
job is submitted and raises :class:`solver.errors.CagingError` for what the
object makes refusable at once (indices out of range, size limits): the
client gets a 422 instead of a job that fails later. Keep it cheap.
``render(geometry, request, result) -> str`` returns an SVG for
``GET /v1/jobs/{id}/render.svg``. Helper for runners: :func:`grasp_spec` turns
a dumped two-finger grasp request into the solvers' grasp dict.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import BaseModel, Field, create_model

from schemas.jobs import JobBase, JobListBase
from solver.progress import report

if TYPE_CHECKING:
    from .cache import Cache

__all__ = [
    "RunContext",
    "JobKind",
    "KIND_MODULES",
    "register",
    "get_kind",
    "kinds",
    "request_union",
    "job_model",
    "job_union",
    "job_list_model",
    "load_kinds",
    "grasp_spec",
    "check_feature_indices",
]

KIND_MODULES: tuple[str, ...] = (
    "service.kinds_planar",
    "service.kinds_robust3",
    "service.kinds_spatial",
    "service.kinds_fingers",
    "service.kinds_plan",
    "service.kinds_stretch",
    "service.kinds_ring",
)
"""Modules that register job kinds when imported. Add yours here."""


@dataclass
class RunContext:
    """What a runner gets besides the geometry and the request.

    Attributes
    ----------
    object_id : str
        Content hash of the object; the cache key prefix of derived data.
    cache : Cache
        The shared cache (local directory or Redis), same keys everywhere.
    progress : callable
        ``progress(fraction)`` with ``0 <= fraction <= 1``.
    events : dict
        Runner-reported counters (``{"cache_hit": [...], "cache_miss": [...]}``)
        that the API turns into metrics.
    """

    object_id: str
    cache: Cache
    progress: Callable[[float], None]
    events: dict[str, list[str]]

    def hit(self, what: str) -> None:
        """Record a cache hit of ``what`` (e.g. ``"merge_tree"``)."""
        self.events.setdefault("cache_hit", []).append(what)

    def miss(self, what: str) -> None:
        """Record a cache miss of ``what``; the runner builds it next, and the job's phase says so."""
        self.events.setdefault("cache_miss", []).append(what)
        report(phase=f"building {what}")


@dataclass(frozen=True)
class JobKind:
    """One job kind.

    Attributes
    ----------
    name : str
        The ``kind`` discriminator value.
    request_model : type of BaseModel
        Request model; its ``kind`` field is ``Literal[name]``.
    result_model : type of BaseModel
        Model the runner's output validates against.
    object_kind : {"polygon", "mesh"}
        Which objects the kind accepts (others get 422 ``wrong_object_kind``).
    run : callable
        ``run(ctx, geometry, request) -> dict``, executed on a worker.
    summary : str
        One line for the API documentation.
    render : callable, optional
        ``render(geometry, request, result) -> str`` (an SVG document).
    check : callable, optional
        ``check(geometry, request) -> None``, run at submit (in the API
        process, before the job is stored): refuses with a
        :class:`solver.errors.CagingError` what the object alone already
        rules out (feature indices out of range), so that it costs a 422, not
        a job.
    other_object_kinds : tuple of str
        Further object kinds the kind accepts besides ``object_kind`` (``plan2d`` plans on a
        mesh's section or silhouette).
    derive : callable, optional
        ``derive(request) -> request``, run at submit (in a thread of the API process) before the
        object is resolved: makes the object from data the request carries instead of one (a point
        cloud's outline, registered as a polygon), returning the request with ``object`` set and
        that data reduced to what the stored request keeps (a digest, not the points).
    """

    name: str
    request_model: type[BaseModel]
    result_model: type[BaseModel]
    object_kind: Literal["polygon", "mesh"]
    run: Callable[[RunContext, dict[str, Any], dict[str, Any]], dict[str, Any]]
    summary: str
    render: Callable[[dict[str, Any], dict[str, Any], dict[str, Any]], str] | None = None
    check: Callable[[dict[str, Any], dict[str, Any]], None] | None = None
    other_object_kinds: tuple[str, ...] = ()
    derive: Callable[[Any], Any] | None = None

    def accepts(self, object_kind: str) -> bool:
        """Whether objects of ``object_kind`` (``polygon``, ``mesh``) can be given to this kind."""
        return object_kind == self.object_kind or object_kind in self.other_object_kinds


_REGISTRY: dict[str, JobKind] = {}


def register(kind: JobKind) -> JobKind:
    """Add a kind; registering the same name twice with another runner is an error."""
    known = _REGISTRY.get(kind.name)
    if known is not None and known != kind:
        raise ValueError(f"job kind {kind.name!r} is already registered")
    field = kind.request_model.model_fields.get("kind")
    if field is None or field.default != kind.name:
        raise ValueError(f"{kind.request_model.__name__}.kind must default to {kind.name!r}")
    _REGISTRY[kind.name] = kind
    return kind


def load_kinds() -> dict[str, JobKind]:
    """Import every module of :data:`KIND_MODULES` and return the registry."""
    for module in KIND_MODULES:
        importlib.import_module(module)
    return dict(_REGISTRY)


def get_kind(name: str) -> JobKind:
    """The registered kind called ``name`` (KeyError if unknown)."""
    if name not in _REGISTRY:
        load_kinds()
    return _REGISTRY[name]


def kinds() -> list[JobKind]:
    """Every kind of :data:`KIND_MODULES` (and any registered besides), sorted by name.

    Sorted, not in registration order: which module happens to be imported
    first must not change the published schema.
    """
    load_kinds()
    return [_REGISTRY[name] for name in sorted(_REGISTRY)]


def request_union() -> Any:
    """The discriminated union of all registered request models (a type for FastAPI)."""
    models = tuple(k.request_model for k in kinds())
    if len(models) == 1:
        return models[0]
    return Annotated[Union[models], Field(discriminator="kind")]  # noqa: UP007  # a run-time tuple has no X | Y spelling


_JOB_MODELS: dict[str, type[BaseModel]] = {}


def job_model(kind: JobKind) -> type[BaseModel]:
    """The published job resource of one kind: :class:`schemas.jobs.JobBase` plus a required
    ``kind: Literal[name]``, ``request`` typed by the kind's request model and ``result``
    by its result model.

    Named after the result model (``Cage2DResult`` -> ``Cage2DJob``), so generated
    clients get stable names; built once per kind.
    """
    if kind.name not in _JOB_MODELS:
        base = kind.result_model.__name__
        name = (base[: -len("Result")] if base.endswith("Result") else base) + "Job"
        _JOB_MODELS[kind.name] = create_model(
            name,
            __base__=JobBase,
            __doc__=f"A {kind.name} job: {kind.summary.rstrip('.')}.",
            # The model is built at run time from the registry: a Literal of a variable and a union of classes are
            # real types to pydantic, not to a static checker.
            kind=(Literal[kind.name], Field(description="The job kind (the discriminator).")),  # type: ignore[arg-type]
            request=(kind.request_model, Field(description="The canonical request (geometry replaced by object_id).")),
            result=(
                kind.result_model | None,
                Field(default=None, description=f"On success: a {kind.result_model.__name__}."),
            ),  # type: ignore[arg-type]
        )
    return _JOB_MODELS[kind.name]


def job_union() -> Any:
    """The discriminated union (on ``kind``) of every registered kind's job model (a type for FastAPI)."""
    models = tuple(job_model(k) for k in kinds())
    if len(models) == 1:
        return models[0]
    return Annotated[Union[models], Field(discriminator="kind")]  # noqa: UP007  # a run-time tuple has no X | Y spelling


_JOB_LIST: list[type[BaseModel]] = []


def job_list_model() -> type[BaseModel]:
    """The published page of jobs: ``items`` of :func:`job_union`."""
    if not _JOB_LIST:
        _JOB_LIST.append(
            create_model(
                "JobList",
                __base__=JobListBase,
                __doc__="One page of the tenant's jobs, newest first.",
                items=(list[job_union()], ...),  # type: ignore[misc,arg-type]  # a run-time union, see job_model
            )
        )
    return _JOB_LIST[0]


def grasp_spec(grasp: dict[str, Any]) -> dict[str, Any]:
    """The solvers' grasp dict from a dumped two-finger grasp request (unset fields dropped).

    Parameters
    ----------
    grasp : dict
        ``{"finger1": {...}, "finger2": {...}, "snap_tolerance": float | None}`` with
        ``None`` for the fields a finger does not use.
    """
    out: dict[str, Any] = {}
    for finger in ("finger1", "finger2"):
        out[finger] = {k: v for k, v in grasp[finger].items() if v is not None}
    if grasp.get("snap_tolerance") is not None:
        out["snap_tolerance"] = grasp["snap_tolerance"]
    return out


def check_feature_indices(grasp: dict[str, Any], counts: dict[str, int], field: str = "grasp") -> None:
    """Refuse finger feature references outside the object (``bad_feature_index``, with the field).

    Parameters
    ----------
    grasp : dict
        A dumped two-finger grasp request.
    counts : dict
        Number of each feature kind of the canonical object, e.g.
        ``{"vertex": n, "edge": n}`` for a polygon.
    """
    from solver.errors import GraspError

    for k, finger in enumerate(("finger1", "finger2"), start=1):
        spec = grasp.get(finger) or {}
        for kind, n in counts.items():
            index = spec.get(kind)
            if index is not None and not 0 <= int(index) < n:
                raise GraspError(
                    "bad_feature_index",
                    f"{field}.{finger}.{kind}: {kind} {index} does not exist (the object has {n}, "
                    f"numbered 0 to {n - 1} in its canonical geometry)",
                    {"field": f"{field}.{finger}.{kind}", "finger": k, kind: int(index), "count": n},
                )
