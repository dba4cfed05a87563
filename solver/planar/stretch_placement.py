"""Fingers anywhere, stretching: two point fingers outside the polygon that push apart (docs/stretch.md).

The fingers-anywhere reduction of :mod:`.placement` turned round. Each finger moves straight
away from the other, along the line through both, until it first meets the polygon's interior;
the opening only rises on the way, and Q = (a, b) lies in contact space with ``|Q| >= |P|``. If
either finger never meets the polygon it is carried off with the opening rising: the object
escapes at the placement's own opening. Otherwise, with S the stretching escape opening (the
largest opening kept along some path to infinity), the path P -> Q keeps the opening at least
|P| and its reverse joins Q to P at least |P|, so

    S(P) = min(|P|, S(Q)) = min(|P|, S(G))

for the grasp G that opening from Q reaches (:func:`.stretch.cage2d_stretch`). The placement
is caged at its own opening exactly when ``S(G) < |P|``: the fingers cannot escape without
closing below it.

Examples
--------
A cup whose inner walls lean in (``tests/solver/planar/reference_stretch.py``): fingers pushed
apart inside it open onto its bottom corners (opening 3), which escape at 6 / sqrt 5 = 2.683.
Started 2.9 apart the fingers are caged; started 2.0 apart they can leave the cup without
closing below 2.0.

>>> from solver.polygon import normalize_polygon
>>> cup, _ = normalize_polygon([(0, 0), (5, 0), (5, 3), (3, 3), (4, 1), (1, 1), (2, 3), (0, 3)])
>>> res = cage_stretch_placement(cup, (1.05, 1.05), (3.95, 1.05))
>>> res["caged"], round(res["escape_opening"], 6), res["immobilizing_grasp"]["opening"]
(True, 2.683282, 3.0)
>>> res = cage_stretch_placement(cup, (1.5, 1.2), (3.5, 1.2))
>>> res["caged"], res["opening"], res["escape_opening"]
(False, 2.0, 2.0)
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import GraspError
from ..polygon import NormalizationReport, Polygon
from .placement import first_touch, free_point, segment_entry
from .report import polygon_report

if TYPE_CHECKING:
    from .stretch import StretchTable

__all__ = ["cage_stretch_placement"]


def _first_hit(poly: Polygon, start: np.ndarray, direction: np.ndarray) -> float | None:
    """Distance along the unit ``direction`` from ``start`` to where the ray first enters the interior."""
    reach = 2.0 * (poly.scale + float(np.abs(start - poly.vertices[0]).sum()))
    entry = segment_entry(poly, start, start + reach * direction)
    return None if entry is None else entry[0] * reach


def cage_stretch_placement(
    poly: Polygon,
    p1: ArrayLike,
    p2: ArrayLike,
    *,
    report: NormalizationReport | None = None,
    extent: bool = False,
    table: StretchTable | None = None,
) -> dict[str, Any]:
    """Is a placement of two point fingers pushing apart anywhere outside the polygon caged?

    Parameters
    ----------
    poly : Polygon
        A normalised polygon.
    p1, p2 : (2,) float
        Finger points outside the interior (on the boundary is allowed), not coincident.
    report : NormalizationReport, optional
        Echoed in ``polygon``.
    extent : bool, optional
        Compute the caging sets' extents.
    table : StretchTable, optional
        The polygon's stretch table (its local maxima and tunnel edges), if already built.

    Returns
    -------
    dict
        ``caged``; ``opening`` = |P|; ``escape_opening`` = S(P) (caged at every opening above
        it); ``start``; ``first_contact`` (the finger that touches first moving away, where and
        after how far; None when one never touches); ``contact`` (both first contacts, the
        contact-space placement Q); ``immobilizing_grasp`` (the stretching grasp opening from Q
        ends at), ``grasp_escape_opening`` = S(G), ``caging_sets`` (those of G that hold P),
        ``stats``, ``polygon``, ``notes``.

    Raises
    ------
    GraspError
        ``bad_grasp`` (not two finite, distinct points), ``finger_inside_object``.
    """
    from .stretch import cage2d_stretch

    t0 = time.perf_counter()
    a, b = free_point(poly, p1, 1), free_point(poly, p2, 2)
    opening = float(np.hypot(*(a - b)))
    if opening <= poly.eps:
        raise GraspError("bad_grasp", "the fingers coincide: pushing apart needs two distinct points", {})
    u = (a - b) / opening
    start = {"finger1": a.tolist(), "finger2": b.tolist()}
    stats: dict[str, Any] = {"nodes_explored": 0, "method": "search"}
    out: dict[str, Any] = {
        "caged": False,
        "opening": opening,
        "escape_opening": opening,
        "start": start,
        "first_contact": None,
        "contact": None,
        "immobilizing_grasp": None,
        "grasp_escape_opening": None,
        "caging_sets": [],
        "stats": stats,
        "polygon": polygon_report(poly, report),
        "notes": [],
    }
    travel1, travel2 = _first_hit(poly, a, u), _first_hit(poly, b, -u)
    if travel1 is None or travel2 is None:
        free = 1 if travel1 is None else 2
        out["notes"].append(f"finger {free} moves away from the other without touching the object: it escapes")
        stats["elapsed_s"] = time.perf_counter() - t0
        return out
    q1, q2 = a + travel1 * u, b - travel2 * u
    res = cage2d_stretch(
        poly,
        {"finger1": {"point": q1.tolist()}, "finger2": {"point": q2.tolist()}},
        trace=False,
        extent=extent,
        table=table,
    ).to_dict()
    grasp_esc = res["escape_opening"] if res["immobilizing_grasp"] is not None else None
    caged = grasp_esc is not None and grasp_esc < opening - poly.eps
    if res["immobilizing_grasp"] is None:
        out["notes"].append("pushing apart from the first contacts reaches no stretching grasp: it escapes")
    elif not caged:
        out["notes"].append("the grasp the fingers open onto escapes at or above this placement's opening")
    stats.update(nodes_explored=res["stats"].get("nodes_explored", 0), elapsed_s=time.perf_counter() - t0)
    out.update(
        caged=bool(caged),
        escape_opening=float(min(opening, grasp_esc)) if grasp_esc is not None else opening,
        first_contact=first_touch(res["start"], travel1, travel2),
        contact=res["start"],
        immobilizing_grasp=res["immobilizing_grasp"],
        grasp_escape_opening=grasp_esc,
        caging_sets=[c for c in res["caging_sets"] if c["min_opening"] < opening - poly.eps] if caged else [],
    )
    return out
