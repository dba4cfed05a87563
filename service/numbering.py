"""Requests in the caller's own numbering (``numbering: input``) rewritten to canonical numbering.

The job is then the canonical request's job: the same question asked in either
numbering gets the same job, and every answer is in canonical numbering (the object
report's ``index_map`` and ``face_map`` translate). The translation itself is
:mod:`solver.numbering`'s.
"""

from __future__ import annotations

import copy
from typing import Any

from schemas.objects import GeoJSONInput, MeshInput, PolygonInput
from solver.errors import GeometryError

from .hashing import CanonicalObject

__all__ = ["check_hole", "input_numbering", "to_canonical_numbering"]


def input_numbering(
    body: PolygonInput | GeoJSONInput | MeshInput, canon: CanonicalObject, hole: int | None = None
) -> Any:
    """The translation from the inline ``body`` as sent to its canonical form ``canon``.

    With ``hole`` (an input hole index), the translation of that hole's ring as sent onto
    its canonical ring, which is what the solver numbers for fingers inside it.

    Raises
    ------
    GeometryError
        ``bad_hole`` (located at the ``hole`` field) when the input has no hole ``hole``.
    """
    from solver.numbering import MeshNumbering, PolygonNumbering
    from solver.readers2d import geojson_rings

    if isinstance(body, MeshInput):
        # The registration matched the vertices already (canonical_mesh's index_map).
        return MeshNumbering(body.faces, canon.faces, canon.index_map)
    ring, holes = (body.vertices, body.holes) if isinstance(body, PolygonInput) else geojson_rings(body.geojson)
    if hole is None:
        return PolygonNumbering(ring, canon.vertices, canon.index_map)
    check_hole(hole, len(holes), "the inline object as sent")
    return PolygonNumbering(holes[hole], canon.holes[canon.hole_map[hole]], canon.hole_index_maps[hole])


def check_hole(hole: int | None, count: int, what: str = "the object") -> None:
    """Refuse a ``hole`` field naming none of the ``count`` holes (``bad_hole``, located at the field)."""
    if hole is not None and not 0 <= hole < count:
        raise GeometryError(
            "bad_hole",
            f"hole: hole {hole} does not exist; {what} has {count} hole(s)"
            + (f", numbered 0 to {count - 1}" if count else ""),
            {"field": "hole", "hole": hole, "holes": count},
        )


def to_canonical_numbering(
    request: dict[str, Any], numbering: Any, hole_map: list[int] | None = None
) -> dict[str, Any]:
    """``request`` (a dumped job request) with its feature references in canonical numbering.

    Parameters
    ----------
    request : dict
        The stored form of a ``numbering: input`` request (:func:`service.jobs.canonical_request`).
    numbering : PolygonNumbering or MeshNumbering
        From :func:`input_numbering` (of the request's hole, if it names one).
    hole_map : list of int, optional
        Input hole -> canonical hole (the registration's ``hole_map``): the request's
        ``hole`` is mapped with it.

    Raises
    ------
    GraspError
        ``bad_feature_index`` (beyond the input's features) or ``feature_removed``,
        located at the request field.
    """
    out = copy.deepcopy(request)
    if out.get("hole") is not None and hole_map is not None:
        out["hole"] = hole_map[out["hole"]]
    grasp = out.get("grasp")
    if isinstance(grasp, dict):
        for finger in ("finger1", "finger2"):
            spec = grasp[finger]
            mapped = numbering.finger(spec, f"grasp.{finger}")
            grasp[finger] = {key: None for key in spec} | mapped
    if out.get("triads") is not None:
        out["triads"] = [
            [numbering.edge(e, f"triads[{k}][{j}]", "bad_triad") for j, e in enumerate(triad)]
            for k, triad in enumerate(out["triads"])
        ]
    return out
