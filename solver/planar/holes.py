"""Both fingers inside a hole of the object (thesis Section 2.11, Fig. 2.19a).

With both fingers in a hole, contact space parametrises finger placements along the
hole's boundary, and squeezing "escapes" when the fingers can pinch together inside
the hole: the object can then no longer be held by closing the hand (it still cannot
leave the finger for good, which is why the thesis speaks of the *local* caging sets
around a grasp in the hole).

Why the planar solver applies unchanged. Every test it makes is local to the boundary
and written with the object to the left of each edge: the normals, the convex and
reflex vertices, the sides a finger's closing direction must point to for a grasp to
immobilise, the first boundary hit along a closing segment, the tunnel curves (a
squeeze through free space ends where the segment first meets the boundary, or in
the fingers meeting). A hole's boundary traversed clockwise has the object to the
left of each edge and the hole's free interior to the right, exactly as the outer
boundary traversed counter-clockwise has the object to the left and the outside to
the right. So the solver run on the hole's ring, clockwise, answers for fingers in the
hole: its immobilizing grasps are those that squeeze material of the object between
them (a peninsula reaching into the hole), its escape is the fingers meeting in the
hole. No step uses the ring's global orientation (area sign, point-in-polygon),
and the answers are checked against the free-space grid of the whole object with its
holes (``tests/solver/planar/test_holes.py``).

Fingers outside the object never reach a hole, so for them an object with holes is
its outer ring. A finger in a hole and the other outside (Fig. 2.19b, caging sets
until the object can turn a full turn) is not handled here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from shapely.validation import explain_validity

from ..errors import GeometryError
from ..polygon import NormalizationReport, Polygon, normalize_polygon
from ..tolerance import TOL, Tolerance

__all__ = ["HOLE_NOTE", "boundary_polygon", "hole_containing", "hole_polygon"]

HOLE_NOTE = (
    "fingers inside hole {k}: contact space is the hole's boundary (clockwise, the object to the left of "
    "each edge), and the escape is the fingers meeting inside the hole (thesis Fig. 2.19a)"
)


def hole_polygon(outer: Any, holes: Sequence[Any], k: int, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """The boundary of hole ``k`` as the solvers' polygon for fingers inside it.

    Parameters
    ----------
    outer : (n, 2) float
        The object's outer ring.
    holes : sequence of (m, 2) float
        Its interior rings.
    k : int
        Which hole.

    Returns
    -------
    polygon : Polygon
        The hole's normalised ring, clockwise (vertex ``i`` of it is vertex ``m - 1 - i``
        of the counter-clockwise normalisation).
    report : NormalizationReport
        The hole ring's normalisation (``index_map`` into the clockwise vertices).

    Raises
    ------
    GeometryError
        ``bad_hole`` (no such hole), ``invalid_hole`` (a hole that crosses the outer ring
        or another hole), or the ring's own defects (``self_intersection``, ``zero_area``...).
    """
    if not 0 <= k < len(holes):
        raise GeometryError(
            "bad_hole",
            f"hole {k} does not exist: the outline has {len(holes)} hole(s)",
            {"hole": k, "holes": len(holes)},
        )
    try:
        whole = shapely.Polygon(
            np.asarray(outer, dtype=float)[:, :2],
            [np.asarray(h, dtype=float)[:, :2] for h in holes],
        )
    except (TypeError, ValueError, IndexError, shapely.errors.GEOSException) as exc:
        # Ragged or non-numeric rings, or a ring of fewer than three points.
        raise GeometryError(
            "invalid_hole", f"the outline's rings are not coordinate rings: {exc}", {"hole": k}
        ) from None
    if not whole.is_valid:
        raise GeometryError(
            "invalid_hole",
            f"the outline with its holes is not a valid polygon: {explain_validity(whole)}",
            {"hole": k},
        )
    ccw, report = normalize_polygon(holes[k], tol=tol)
    m = ccw.n
    report.index_map = [None if j is None else m - 1 - j for j in report.index_map]
    report.changes.append({"kind": "hole_ring_clockwise", "hole": k})
    return Polygon(ccw.vertices[::-1].copy(), tol), report


def boundary_polygon(
    outer: Any, holes: Sequence[Any], hole: int | None = None, tol: Tolerance = TOL
) -> tuple[Polygon, NormalizationReport, Any]:
    """The polygon the planar solver runs on for fingers outside the object or inside one of its holes.

    The one choice the CLI (``--hole K``) and the service (``hole: K``) both make, so that the
    same question gets the same polygon and the same numbering in both.

    Parameters
    ----------
    outer : (n, 2) float
        The object's outer ring.
    holes : sequence of (m, 2) float
        Its interior rings.
    hole : int, optional
        None: both fingers outside (the outer ring, the holes counted in
        ``report.holes_ignored``); ``k``: both inside hole ``k`` (:func:`hole_polygon`).

    Returns
    -------
    polygon : Polygon
    report : NormalizationReport
    ring : (m, 2) float
        The ring as given that the polygon normalises: what feature references in the
        input's own numbering count (``solver.numbering.PolygonNumbering``).
    """
    from ..polygon import normalize_polygon

    if hole is None:
        poly, report = normalize_polygon(outer, holes=len(holes), tol=tol)
        return poly, report, outer
    poly, report = hole_polygon(outer, holes, hole, tol=tol)
    return poly, report, holes[hole]


def hole_containing(holes: Sequence[Any], point: Any, margin: float) -> int | None:
    """The first hole whose closed region, grown by ``margin``, holds ``point`` (a finger there is in the hole).

    Parameters
    ----------
    holes : sequence of (m, 2) float
    point : (2,) float
    margin : float
        Points this close to a hole's boundary count as in it (a finger on the boundary).
    """
    p = shapely.Point(np.asarray(point, dtype=float).reshape(2))
    for k, ring in enumerate(holes):
        if shapely.Polygon(np.asarray(ring, dtype=float)[:, :2]).dwithin(p, margin):
            return k
    return None
