"""JSON-ready descriptions of grasps and polygons (shapes of ``schemas.cage2d``).

The solver's results are plain dicts of Python floats and ints so that the
CLI, the service and the tests share one shape without importing pydantic.
"""

from __future__ import annotations

from typing import Any

from ..polygon import NormalizationReport, Polygon
from .contact import EV, KIND_NAMES, VE, ContactSpace
from .grasp import Placement

__all__ = ["holes_ignored_notes", "node_grasp", "placement_grasp", "polygon_report"]


def _contact(point: tuple[float, float], s: float, feature: tuple[str, int]) -> dict[str, Any]:
    return {
        "point": (float(point[0]), float(point[1])),
        "s": float(s),
        "feature": {"kind": feature[0], "index": int(feature[1])},
    }


def node_grasp(space: ContactSpace, node: int) -> dict[str, Any]:
    """A graph node as a ``Grasp2D`` dict.

    Built from one :meth:`ContactSpace.describe` (answers list thousands of grasps: a caging set
    names every grasp it holds), with the values ``points``, ``params`` and ``finger_features``
    give.
    """
    kind, i, j, x1, y1, x2, y2, s1, s2 = space.describe(node)
    return {
        "finger1": {
            "point": (float(x1), float(y1)),
            "s": float(s1),
            "feature": {"kind": "edge" if kind == EV else "vertex", "index": i},
        },
        "finger2": {
            "point": (float(x2), float(y2)),
            "s": float(s2),
            "feature": {"kind": "edge" if kind == VE else "vertex", "index": j},
        },
        "opening": float(space.value(node)),
        "node_type": KIND_NAMES[kind],
    }


def placement_grasp(space: ContactSpace, placement: Placement) -> dict[str, Any]:
    """A placement (possibly not a node) as a ``Grasp2D`` dict."""
    if placement.node is not None:
        return node_grasp(space, placement.node)
    poly = space.polygon
    p1, p2 = poly.point_at([placement.s1, placement.s2])
    return {
        "finger1": _contact(tuple(p1), placement.s1, placement.features[0]),
        "finger2": _contact(tuple(p2), placement.s2, placement.features[1]),
        "opening": float(((p1 - p2) ** 2).sum() ** 0.5),
        "node_type": None,
    }


def polygon_report(poly: Polygon, report: NormalizationReport | None) -> dict[str, Any]:
    """The normalised polygon as a ``PolygonReport`` dict."""
    out: dict[str, Any] = {
        "vertices": [(float(x), float(y)) for x, y in poly.vertices],
        "perimeter": float(poly.perimeter),
    }
    if report is not None:
        out.update(report.to_dict())
    return out


def holes_ignored_notes(report: NormalizationReport | None) -> list[str]:
    """The note an answer for fingers outside the object starts with when its outline has holes."""
    if report is None or not report.holes_ignored:
        return []
    return [f"{report.holes_ignored} hole(s) ignored: the fingers are outside the object"]
