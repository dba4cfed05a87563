"""JSON-ready descriptions of 3D grasps and meshes (shapes of ``schemas.cage3d``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .contact import ContactSpace3D
from .grasp import Placement3D

__all__ = ["node_grasp", "placement_grasp", "contact"]


def contact(space: ContactSpace3D, point: np.ndarray, fid: int) -> dict[str, Any]:
    """A ``FingerContact3D`` dict."""
    kind, index = space.feat.name(fid)
    return {"point": tuple(float(x) for x in point), "feature": {"kind": kind, "index": int(index)}}


def node_grasp(space: ContactSpace3D, node: int) -> dict[str, Any]:
    """A graph node as a ``Grasp3D`` dict."""
    a, b = space.features_of(node)
    p1, p2 = space.points(node)
    return {
        "finger1": contact(space, p1, a),
        "finger2": contact(space, p2, b),
        "opening": float(space.value(node)),
        "node_type": space.node_type(node),
    }


def placement_grasp(space: ContactSpace3D, placement: Placement3D) -> dict[str, Any]:
    """A placement (possibly not a node) as a ``Grasp3D`` dict."""
    p1, p2 = placement.points
    return {
        "finger1": contact(space, p1, placement.features[0]),
        "finger2": contact(space, p2, placement.features[1]),
        "opening": float(np.linalg.norm(p1 - p2)),
        "node_type": None,
    }
