"""Job kind ``robust3``: robust three-finger caging of a convex polygon (thesis chapter 4).

The runner hands the object's canonical vertices and the request's options to
:func:`solver.robust3.api.solve`. Region and vertex indices in the request
and the result refer to the object's normalised vertices (the object record's
geometry and ``result["polygon"]["vertices"]``), not to the order a client
first sent, unless the request says ``numbering: input`` (then its triads are mapped
at submit, :mod:`service.numbering`).
"""

from __future__ import annotations

from typing import Any

from schemas.robust3 import Robust3JobRequest, Robust3Options, Robust3Result

from .kinds import JobKind, RunContext, register

__all__ = ["run_robust3", "check_robust3"]


def _options(request: dict[str, Any]) -> dict[str, Any]:
    return {k: request[k] for k in Robust3Options.model_fields if k in request}


def check_robust3(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: triads within the polygon's regions, placement shape in range, ranking size."""
    from solver.robust3.api import check_request

    check_request({"polygon": geometry["vertices"], **_options(request)})


def run_robust3(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Classify shapes, sample H and so on (see :class:`schemas.robust3.Robust3Options`)."""
    from solver.robust3.api import solve

    options = _options(request)
    ctx.progress(0.05)
    result = solve({"polygon": geometry["vertices"], **options})
    ctx.progress(1.0)
    return result


register(
    JobKind(
        name="robust3",
        request_model=Robust3JobRequest,
        result_model=Robust3Result,
        object_kind="polygon",
        run=run_robust3,
        check=check_robust3,
        summary="Robust three-finger caging of a convex polygon: hand-shape caging region H of a union of triads",
    )
)
