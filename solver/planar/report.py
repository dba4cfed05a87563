"""JSON-ready descriptions of grasps and polygons (shapes of ``schemas.cage2d``).

The solver's results are plain dicts of Python floats and ints so that the
CLI, the service and the tests share one shape without importing pydantic.
"""

from __future__ import annotations

from typing import Any

from ..polygon import NormalizationReport, Polygon
from .contact import KIND_NAMES, ContactSpace
from .grasp import Placement

__all__ = ["node_grasp", "placement_grasp", "polygon_report"]


def _contact(point: tuple[float, float], s: float, feature: tuple[str, int]) -> dict[str, Any]:
    return {
        "point": (float(point[0]), float(point[1])),
        "s": float(s),
        "feature": {"kind": feature[0], "index": int(feature[1])},
    }


def node_grasp(space: ContactSpace, node: int) -> dict[str, Any]:
    """A graph node as a ``Grasp2D`` dict."""
    x1, y1, x2, y2 = space.points(node)
    s1, s2 = space.params(node)
    f1, f2 = space.finger_features(node)
    return {
        "finger1": _contact((x1, y1), s1, f1),
        "finger2": _contact((x2, y2), s2, f2),
        "opening": float(space.value(node)),
        "node_type": KIND_NAMES[space.decode(node)[0]],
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
