"""Job kind ``plan2d``: a polygon's caging grasps ranked by robustness (`solver.plan`).

It reuses the object's cached merge tree (the same as ``cage2d``); meshes are planned with
the existing ``grasps3d`` kind.
"""

from __future__ import annotations

from typing import Any

import solver.planar  # noqa: F401  (loaded with the kind so that worker forks inherit it)
from schemas.plan2d import Plan2DJobRequest, Plan2DResult

from .kinds import JobKind, RunContext, register
from .kinds_planar import refuse_hole, tree_for
from .objects import object_holes

__all__ = ["run_plan2d"]


def run_plan2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """The ranked plan (see :class:`schemas.plan2d.Plan2DJobRequest`)."""
    from solver.plan.ranking import plan2d
    from solver.polygon import normalize_polygon

    poly, _ = normalize_polygon(geometry["vertices"])
    return plan2d(
        poly,
        eps=float(request.get("eps", 0.0)),
        top=int(request.get("top", 5)),
        samples=int(request.get("samples", 0)),
        tree=tree_for(ctx, poly),
    )


def check_plan2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: plans are of fingers outside the object (no hole)."""
    refuse_hole(request, "plan2d")


def _render_plan2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.plan2d import render_plan2d

    return render_plan2d(geometry["vertices"], result, holes=object_holes(geometry))


register(
    JobKind(
        name="plan2d",
        request_model=Plan2DJobRequest,
        result_model=Plan2DResult,
        object_kind="polygon",
        run=run_plan2d,
        check=check_plan2d,
        summary="Caging grasps of a polygon ranked by robustness, with capture regions and the eps band.",
        render=_render_plan2d,
    )
)
