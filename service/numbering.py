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

from .hashing import CanonicalObject

__all__ = ["input_numbering", "to_canonical_numbering"]


def input_numbering(body: PolygonInput | GeoJSONInput | MeshInput, canon: CanonicalObject) -> Any:
    """The translation from the inline ``body`` as sent to its canonical form ``canon``."""
    from solver.numbering import MeshNumbering, PolygonNumbering

    from .objects import geojson_ring

    if isinstance(body, MeshInput):
        # The registration matched the vertices already (canonical_mesh's index_map).
        return MeshNumbering(body.faces, canon.faces, canon.index_map)
    ring = body.vertices if isinstance(body, PolygonInput) else geojson_ring(body.geojson)[0]
    return PolygonNumbering(ring, canon.vertices, canon.index_map)


def to_canonical_numbering(request: dict[str, Any], numbering: Any) -> dict[str, Any]:
    """``request`` (a dumped job request) with its feature references in canonical numbering.

    Parameters
    ----------
    request : dict
        The stored form of a ``numbering: input`` request (:func:`service.jobs.canonical_request`).
    numbering : PolygonNumbering or MeshNumbering

    Raises
    ------
    GraspError
        ``bad_feature_index`` (beyond the input's features) or ``feature_removed``,
        located at the request field.
    """
    out = copy.deepcopy(request)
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
