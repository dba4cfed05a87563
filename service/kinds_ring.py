"""Job kinds of one finger in a hole and the other outside (thesis Fig. 2.19b): ``ring2d``, ``ringgrasps2d``,
``ringplacement2d`` (the fingers anywhere, finger 1 in the hole).

Separate kinds, as for stretching: the answer has a rotation opening where ``cage2d`` has an
escape opening (the fingers can never meet), so it has its own result models and a client
cannot read one as the other. The request's ``hole`` is part of the job id. The ring tree is
built per job (no object cache yet: docs/holes.md).
"""

from __future__ import annotations

import time
from typing import Any

import solver.planar  # noqa: F401  (loaded with the kind so that worker forks inherit it)
from schemas.ring2d import (
    Ring2DJobRequest,
    Ring2DResult,
    RingGrasps2DJobRequest,
    RingGrasps2DResult,
    RingPlacement2DJobRequest,
    RingPlacement2DResult,
)
from solver.progress import report

from .kinds import JobKind, RunContext, register
from .numbering import check_hole
from .objects import object_holes

__all__ = ["run_ring2d", "run_ringgrasps2d", "run_ringplacement2d", "check_ring", "check_ringplacement2d"]


def _tree(geometry: dict[str, Any], hole: int) -> Any:
    from solver.planar.ring import build_ring_tree

    holes = object_holes(geometry)
    check_hole(hole, len(holes))
    # Not cached (docs/holes.md), so no cache miss to count: only the job's phase says so.
    report(phase="building ring_tree")
    return build_ring_tree(geometry["vertices"], holes, hole)


def check_ring(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: the hole exists (``bad_hole``, located at the field)."""
    check_hole(request["hole"], len(object_holes(geometry)))


def check_ringplacement2d(geometry: dict[str, Any], request: dict[str, Any]) -> None:
    """At submit: the hole exists, finger 1 is inside it and finger 2 outside the object."""
    from solver.planar.holes import boundary_polygon
    from solver.planar.ring_placement import check_ring_fingers

    holes = object_holes(geometry)
    k = request["hole"]
    check_hole(k, len(holes))
    outer = boundary_polygon(geometry["vertices"], holes)[0]
    hole = boundary_polygon(geometry["vertices"], holes, k)[0]
    fingers = request["fingers"]
    check_ring_fingers(outer, hole, k, fingers["finger1"], fingers["finger2"])


def run_ringplacement2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Fingers anywhere, finger 1 in the hole (see :class:`schemas.ring2d.RingPlacement2DJobRequest`)."""
    from solver.planar.ring_placement import cage_ring_placement

    tree = _tree(geometry, request["hole"])
    fingers = request["fingers"]
    return cage_ring_placement(tree, fingers["finger1"], fingers["finger2"])


def _spec(grasp: dict[str, Any]) -> dict[str, Any]:
    return {f: {k: v for k, v in grasp[f].items() if v is not None} for f in ("finger1", "finger2")}


def run_ring2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Caging sets until the object can turn round (see :class:`schemas.ring2d.Ring2DJobRequest`)."""
    from solver.planar.ring import ring_cage

    tree = _tree(geometry, request["hole"])
    grasp = request["grasp"]
    return ring_cage(tree, _spec(grasp), snap_tolerance=grasp.get("snap_tolerance")).to_dict()


def run_ringgrasps2d(ctx: RunContext, geometry: dict[str, Any], request: dict[str, Any]) -> dict[str, Any]:
    """Every immobilizing grasp with finger 1 in the hole, with its rotation opening."""
    t0 = time.perf_counter()
    tree = _tree(geometry, request["hole"])
    grasps = tree.immobilizing_grasps()
    return {
        "grasps": grasps,
        "stats": {
            "nodes_total": int((tree.value < float("inf")).sum()),
            "edges_total": tree.edges_total,
            "tunnel_edges": int(tree.tunnel_src.size),
            "elapsed_s": time.perf_counter() - t0,
        },
    }


def _render_ring2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.ring2d import render_ring

    holes = object_holes(geometry)
    check_hole(request["hole"], len(holes))
    return render_ring(geometry["vertices"], holes[request["hole"]], result)


register(
    JobKind(
        name="ring2d",
        request_model=Ring2DJobRequest,
        result_model=Ring2DResult,
        object_kind="polygon",
        run=run_ring2d,
        summary="Finger 1 inside a hole, finger 2 outside: caging sets until the object can turn round.",
        check=check_ring,
        render=_render_ring2d,
    )
)
register(
    JobKind(
        name="ringgrasps2d",
        request_model=RingGrasps2DJobRequest,
        result_model=RingGrasps2DResult,
        object_kind="polygon",
        run=run_ringgrasps2d,
        summary="Every immobilizing grasp with finger 1 inside a hole and finger 2 outside, with its rotation opening.",
        check=check_ring,
    )
)
register(
    JobKind(
        name="ringplacement2d",
        request_model=RingPlacement2DJobRequest,
        result_model=RingPlacement2DResult,
        object_kind="polygon",
        run=run_ringplacement2d,
        summary="Finger 1 anywhere inside a hole, finger 2 anywhere outside: whether the object can turn round.",
        check=check_ringplacement2d,
    )
)
