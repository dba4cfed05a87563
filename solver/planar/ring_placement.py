"""Fingers anywhere with finger 1 inside a hole and finger 2 outside the object (thesis Fig. 2.19b).

The fingers-anywhere reduction of :mod:`.placement`, with the ring's rotation opening in place of
the escape opening. Finger 1 slides along the segment toward finger 2 until it leaves the hole
(the first point of the segment in the object, seen from the hole's clockwise boundary);
finger 2 slides back along it until it reaches the outer ring (the last point of the segment
inside it). Both moves keep the fingers on their line and bring them closer, so the opening
never rises, and Q = (a, b) is a placement of :func:`.ring.ring_cage` (finger 1 on the hole's
boundary, finger 2 on the outer ring). The segment is a path that does not turn the object (the
direction of ``p2 - p1`` stays fixed along it), so any path from P that turns the object round
at most c gives one from Q at most ``max(c, |P|)`` and back:

    R(P) = max(|P|, R(Q)) = max(|P|, R(G)),

R the rotation opening and G the grasp the squeeze from Q ends at. The placement is caged (the
object cannot turn round between the fingers) exactly when ``R(G) > |P|``. The fingers can never
meet (the object's material lies between them), so there is no escape opening.

Examples
--------
>>> from solver.planar.ring import build_ring_tree
>>> frame = [(-2, -2), (4, -2), (4, 4), (-2, 4)]
>>> square = [(0, 0), (2, 0), (2, 2), (0, 2)]
>>> tree = build_ring_tree(frame, [square], 0)
>>> res = cage_ring_placement(tree, (1.0, 0.2), (1.0, -2.3))
>>> res["caged"], res["opening"], round(res["rotation_opening"], 6), res["first_contact"]["finger"]
(True, 2.5, 2.828427, 1)

A square ring with walls 2 thick turns round at 2 sqrt 2 (the fingers across a corner).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from numpy.typing import ArrayLike

from ..errors import GraspError
from ..polygon import Polygon
from .placement import finger_point, segment_entry

if TYPE_CHECKING:
    from .ring import RingTree

__all__ = ["cage_ring_placement", "check_ring_fingers"]


def check_ring_fingers(outer: Polygon, hole: Polygon, hole_index: int, p1: ArrayLike, p2: ArrayLike) -> None:
    """Refuse a placement unless finger 1 is in the hole's closed region and finger 2 outside the outer ring.

    Parameters
    ----------
    outer, hole : Polygon
        The outer ring and the hole's boundary (as in :class:`.ring.RingTree`).
    hole_index : int
        The hole's number, for the messages.
    p1, p2 : (2,) float

    Raises
    ------
    GraspError
        ``bad_grasp`` (not finite points), ``finger_outside_hole``, ``finger_inside_object``.
    """
    a, b = finger_point(p1, 1), finger_point(p2, 2)
    eps = max(outer.eps, hole.eps)
    if not shapely.Polygon(hole.vertices).dwithin(shapely.Point(a), eps):
        raise GraspError(
            "finger_outside_hole",
            f"finger1 at {a.tolist()} is not inside hole {hole_index}",
            {"finger": 1, "point": a.tolist(), "hole": hole_index},
        )
    _, dist, _ = outer.project(b[None, :])
    if dist[0] > eps and bool(shapely.contains_xy(outer.shape, b[0], b[1])):
        raise GraspError(
            "finger_inside_object",
            f"finger2 at {b.tolist()} is inside the object's outer ring ({dist[0]:.6g} from it): it must be outside",
            {"finger": 2, "point": b.tolist(), "distance": float(dist[0])},
        )


def cage_ring_placement(tree: RingTree, p1: ArrayLike, p2: ArrayLike) -> dict[str, Any]:
    """Is a placement with finger 1 in the tree's hole and finger 2 outside the object caged, and how far?

    Parameters
    ----------
    tree : RingTree
        :func:`.ring.build_ring_tree` of the object and the hole holding finger 1.
    p1 : (2,) float
        Finger 1, inside the hole (on its boundary is allowed).
    p2 : (2,) float
        Finger 2, outside the outer ring (on it is allowed).

    Returns
    -------
    dict
        ``caged``; ``opening`` = |P|; ``rotation_opening`` = R(P) (the object cannot turn round
        between the fingers below it; None when the grasp never lets it); ``start`` (the two
        points); ``contact`` (the ring placement Q, as :func:`.ring.ring_cage`'s ``start``);
        ``first_contact`` (the finger that touches first, where and after how far);
        ``immobilizing_grasp``, ``grasp_rotation_opening`` = R(G), ``rotation_grasp``,
        ``caging_sets`` (those of G that contain P), ``stats``, ``notes``.

    Raises
    ------
    GraspError
        ``bad_grasp`` (not two finite points), ``finger_outside_hole``, ``finger_inside_object``.
    """
    from .ring import ring_cage

    t0 = time.perf_counter()
    check_ring_fingers(tree.outer, tree.hole, tree.hole_index, p1, p2)
    a, b = finger_point(p1, 1), finger_point(p2, 2)
    opening = float(np.hypot(*(a - b)))
    leave = segment_entry(tree.hole, a, b)
    reach = segment_entry(tree.outer, a, b)
    if leave is None or reach is None:
        # Finger 1 in the hole and finger 2 outside: the segment always crosses the object.
        raise GraspError("bad_grasp", "the segment between the fingers does not cross the object", {})
    q1 = a + leave[0] * (b - a)
    q2 = a + reach[1] * (b - a)
    res = ring_cage(tree, {"finger1": {"point": q1.tolist()}, "finger2": {"point": q2.tolist()}}).to_dict()
    travel1, travel2 = leave[0] * opening, (1.0 - reach[1]) * opening
    first = 1 if travel1 <= travel2 else 2
    touched = res["start"][f"finger{first}"]
    grasp_rot = res["rotation_opening"]
    caged = grasp_rot is not None and grasp_rot > opening + tree.eps
    notes = list(res["notes"])
    if res["immobilizing_grasp"] is not None and not caged and grasp_rot is not None:
        notes.append("the grasp the fingers close onto can turn round at or below this placement's opening")
    stats = dict(res["stats"])
    stats["elapsed_s"] = time.perf_counter() - t0
    return {
        "caged": bool(caged),
        "opening": opening,
        "rotation_opening": None if grasp_rot is None else float(max(opening, grasp_rot)),
        "start": {"finger1": a.tolist(), "finger2": b.tolist()},
        "contact": res["start"],
        "first_contact": {
            "finger": first,
            "point": list(touched["point"]),
            "s": touched["s"],
            "ring": touched["ring"],
            "travel": float(min(travel1, travel2)),
        },
        "immobilizing_grasp": res["immobilizing_grasp"],
        "grasp_rotation_opening": grasp_rot,
        "rotation_grasp": res["rotation_grasp"],
        "caging_sets": [c for c in res["caging_sets"] if c["max_opening"] > opening + tree.eps] if caged else [],
        "stats": stats,
        "notes": notes,
    }
