"""Job kind ``robust3``: robust three-finger caging of a convex polygon (thesis chapter 4).

The runner hands the object's canonical vertices and the request's options to
:func:`solve_json`, which validates them as a :class:`schemas.robust3.Robust3Request`,
runs :func:`solver.robust3.api.solve` and checks the answer against
:class:`schemas.robust3.Robust3Result` (the solver itself knows no pydantic; the
``caging robust3`` command goes through :func:`solve_json` too). Region and vertex
indices in the request and the result refer to the object's normalised vertices
(the object record's geometry and ``result["polygon"]["vertices"]``), not to the
order a client first sent, unless the request says ``numbering: input`` (then its
triads are mapped at submit, :mod:`service.numbering`).
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from schemas.robust3 import Robust3JobRequest, Robust3Options, Robust3Request, Robust3Result
from solver.errors import CagingError

from .kinds import JobKind, RunContext, register

__all__ = ["run_robust3", "check_robust3", "solve_json", "check_json"]


def _request(request: dict[str, Any]) -> Robust3Request:
    try:
        return Robust3Request.model_validate(request)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        raise CagingError(
            "bad_request", f"invalid robust3 request at {where or 'top level'}: {first['msg']}", {"field": where}
        ) from None


def check_json(request: dict[str, Any]) -> None:
    """Validate a JSON request and refuse what its polygon makes refusable, before any solving.

    Raises
    ------
    CagingError
        ``bad_request`` (not a valid :class:`schemas.robust3.Robust3Request`), or an
        error of :func:`solver.robust3.api.check_request`.
    """
    from solver.robust3.api import check_request

    check_request(_request(request))


def solve_json(request: dict[str, Any]) -> dict[str, Any]:
    """JSON in, JSON out: validate, solve, and dump the answer through the result model.

    Parameters
    ----------
    request : dict
        A :class:`schemas.robust3.Robust3Request` as JSON (the polygon inline).

    Returns
    -------
    dict
        ``Robust3Result.model_validate(...).model_dump(mode="json")``.

    Raises
    ------
    CagingError
        ``bad_request``, or an error of :func:`solver.robust3.api.solve`.
    """
    from solver.robust3.api import solve

    return Robust3Result.model_validate(solve(_request(request))).model_dump(mode="json")


def _options(request: dict[str, Any]) -> dict[str, Any]:
    return {k: request[k] for k in Robust3Options.model_fields if k in request}


def check_robust3(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: triads within the polygon's regions, placement shape in range, ranking size."""
    check_json({"polygon": geometry["vertices"], **_options(request)})


def run_robust3(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Classify shapes, sample H and so on (see :class:`schemas.robust3.Robust3Options`)."""
    options = _options(request)
    ctx.progress(0.05)
    result = solve_json({"polygon": geometry["vertices"], **options})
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
