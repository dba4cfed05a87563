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
   ``ctx.progress(fraction)`` to report progress. Raise
   :class:`solver.errors.CagingError` for bad input: it becomes the job's
   problem with the error's ``code``.
3. Add the module path to :data:`KIND_MODULES` below. The API process and
   every worker import these modules, so the kind is known everywhere.

Optional: ``render(geometry, request, result) -> str`` returns an SVG for
``GET /v1/jobs/{id}/render.svg``. Helper for runners: :func:`grasp_spec` turns
a dumped two-finger grasp request into the solvers' grasp dict.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, Callable, Literal, Union

from pydantic import BaseModel, Field

if TYPE_CHECKING:
    from .cache import Cache

__all__ = ["RunContext", "JobKind", "KIND_MODULES", "register", "get_kind", "kinds", "request_union", "load_kinds", "grasp_spec"]

KIND_MODULES: tuple[str, ...] = (
    "service.kinds_planar", "service.kinds_robust3", "service.kinds_spatial", "service.kinds_fingers",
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
    cache: "Cache"
    progress: Callable[[float], None]
    events: dict[str, list[str]]

    def hit(self, what: str) -> None:
        """Record a cache hit of ``what`` (e.g. ``"merge_tree"``)."""
        self.events.setdefault("cache_hit", []).append(what)

    def miss(self, what: str) -> None:
        """Record a cache miss of ``what``."""
        self.events.setdefault("cache_miss", []).append(what)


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
    """

    name: str
    request_model: type[BaseModel]
    result_model: type[BaseModel]
    object_kind: Literal["polygon", "mesh"]
    run: Callable[[RunContext, dict[str, Any], dict[str, Any]], dict[str, Any]]
    summary: str
    render: Callable[[dict[str, Any], dict[str, Any], dict[str, Any]], str] | None = None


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
    return Annotated[Union[models], Field(discriminator="kind")]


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
