"""How far a cage can be trusted when the outline is known only to within eps (DESIGN.md section 9).

Model: the true object B' satisfies ``erode(B, eps) <= B' <= grow(B, eps)`` (inclusions; a
boundary error of at most eps in the Hausdorff sense, same topology). For a placement P of
the two point fingers outside ``grow(B, eps)`` and every such B',

    B_erode(P) <= B'(P) <= B_grow(P),

where B_X(P) is the escape level of P against the object X (the least, over paths of the
fingers in free space from P to coincident fingers, of the largest opening on the path).
Proof: free space shrinks as the object grows, F_grow <= F' <= F_erode, and P lies in all
three; a path in a smaller free space is a path in a larger one, so the minimum over the
larger set of paths is no greater. Hence P is caged for every B' whenever
``B_erode(P) > |P|``, and the opening may grow to anything below ``B_erode(P)``.

shapely buffers replace arcs by chords; buffering by ``eps / cos(pi / (4 q))`` (q segments a
quarter circle) puts every chord at least eps from the buffered boundary, so the polygons used
are a superset of the true ``grow`` and a subset of the true ``erode``: the inequalities
above still hold with them (they only widen the band).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from ..errors import CagingError
from ..polygon import Polygon, normalize_polygon

__all__ = [
    "QUAD_SEGS",
    "offset_polygon",
    "outward_direction",
    "push_out",
    "Band",
    "band_for_placement",
    "band_for_grasp",
    "largest_eps_survived",
]

QUAD_SEGS = 4
"""Segments per quarter circle in the offset polygons."""

_CHORD = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))


def offset_polygon(shape: Any, distance: float) -> Polygon | None:
    """The outer ring of ``shape`` grown (``distance > 0``) or eroded (``< 0``), normalised.

    Returns None when the erosion vanishes or splits the object (the model's "same
    topology" then fails and nothing is guaranteed).
    """
    out = shape.buffer(distance * _CHORD, quad_segs=QUAD_SEGS)
    parts = [p for p in getattr(out, "geoms", [out]) if not p.is_empty and p.area > 0]
    if len(parts) != 1:
        return None
    try:
        poly, _ = normalize_polygon(np.asarray(parts[0].exterior.coords))
    except CagingError:
        return None
    return poly


def outward_direction(poly: Polygon, finger: dict[str, Any]) -> np.ndarray:
    """Unit outward direction ``(2,)`` at a grasp finger: its edge's normal, or at a vertex the bisector of both."""
    feature = finger["feature"]
    k = int(feature["index"])
    if feature["kind"] == "edge":
        return poly.outward_normals[k]
    n = poly.outward_normals[k] + poly.outward_normals[k - 1]
    length = float(np.hypot(*n))
    return n / length if length > 0 else poly.outward_normals[k]


def push_out(poly: Polygon, grasp: dict[str, Any], eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Move each finger of a grasp outward until it is eps clear of the object.

    Parameters
    ----------
    poly : Polygon
    grasp : dict
        A ``Grasp2D`` dict (finger points on the boundary, with their features).

    Returns
    -------
    (2,) float, (2,) float
        Points farther than eps from the object (eps grown by the chord factor).
    """
    shape = poly.shape
    clearance = eps * _CHORD * (1 + 1e-6) + poly.eps
    out = []
    for name in ("finger1", "finger2"):
        p = np.asarray(grasp[name]["point"], dtype=np.float64)
        d = outward_direction(poly, grasp[name])
        t = clearance
        for _ in range(60):  # outside a vertex's normal cone the distance grows at least like t sin(angle)
            q = p + t * d
            if shapely.distance(shape, shapely.Point(q)) >= clearance:
                break
            t *= 1.25
        out.append(q)
    return out[0], out[1]


@dataclass
class Band:
    """The guaranteed window of one placement under the eps model.

    Attributes
    ----------
    eps : float
    placement : dict
        ``finger1``, ``finger2``: the pushed-out finger points; ``opening``: |P|.
    lower, upper : float or None
        B_erode(P) and B_grow(P) (None: no erosion of that size keeps one piece).
    guaranteed : bool
        ``lower > |P|``: caged for every object of the model.
    """

    eps: float
    placement: dict[str, Any]
    lower: float | None
    upper: float | None
    guaranteed: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            "eps": self.eps,
            "placement": self.placement,
            "escape_lower": self.lower,
            "escape_upper": self.upper,
            "guaranteed": self.guaranteed,
            "model": "hausdorff: erode(B, eps) inside the true object inside grow(B, eps)",
            "kind": "proven",
        }


def _escape(poly: Polygon, p1: np.ndarray, p2: np.ndarray) -> float:
    from ..planar.placement import cage_placement

    return float(cage_placement(poly, p1, p2).escape_opening)


def band_for_placement(shape: Any, a: np.ndarray, b: np.ndarray, eps: float, upper: bool = True) -> Band:
    """Band of the placement ``(a, b)`` (module docstring); not guaranteed unless both are eps clear of ``shape``.

    ``upper=False`` skips B_grow (None), which the guarantee does not need.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    opening = float(np.hypot(*(a - b)))
    inner = offset_polygon(shape, -eps)
    outer = offset_polygon(shape, eps)
    clear = outer is not None and not any(
        shapely.contains_xy(outer.shape, *p) or shapely.distance(outer.shape.exterior, shapely.Point(p)) <= outer.eps
        for p in (a, b)
    )
    lower = _escape(inner, a, b) if inner is not None and clear else None
    high = _escape(outer, a, b) if outer is not None and clear and upper else None
    guaranteed = lower is not None and lower > opening * (1 + 1e-9)
    return Band(eps, {"finger1": a.tolist(), "finger2": b.tolist(), "opening": opening}, lower, high, guaranteed)


def band_for_grasp(poly: Polygon, grasp: dict[str, Any], eps: float, upper: bool = True) -> Band:
    """Band of a grasp with its fingers pushed eps clear of the outline (:func:`push_out`)."""
    return band_for_placement(poly.shape, *push_out(poly, grasp, eps), eps, upper)


def largest_eps_survived(poly: Polygon, grasp: dict[str, Any], hi: float, steps: int = 6) -> float:
    """The largest eps (to ``hi / 2**steps``) for which :func:`band_for_grasp` is guaranteed; 0 if none.

    Bisection assumes the guarantee is lost once and for all as eps grows, which is
    plausible but not proven; the returned eps is one at which the band was computed and held.
    """
    lo_ok, hi_bad = 0.0, float(hi)
    for _ in range(steps):
        mid = 0.5 * (lo_ok + hi_bad)
        if band_for_grasp(poly, grasp, mid, upper=False).guaranteed:
            lo_ok = mid
        else:
            hi_bad = mid
    return lo_ok
