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

__all__ = ["QUAD_SEGS", "offset_polygon", "push_out", "Band", "band_for_placement", "largest_eps_survived"]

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


def push_out(shape: Any, p1: np.ndarray, p2: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Move each finger away from the other, along their line, until it is eps clear of the object.

    Parameters
    ----------
    shape : shapely.Polygon
    p1, p2 : (2,) float
        A grasp's finger points (on the boundary).

    Returns
    -------
    (2,) float, (2,) float
        Points at distance more than ``eps`` from ``shape`` (grown by the chord factor).
    """
    d = (p1 - p2) / max(float(np.hypot(*(p1 - p2))), 1e-300)
    out = []
    clearance = eps * _CHORD * (1 + 1e-6) + 1e-12 * max(shape.length, 1.0)
    for p, sign in ((p1, 1.0), (p2, -1.0)):
        t = clearance
        for _ in range(60):  # the distance grows with t once the finger has left the object's side
            q = p + sign * t * d
            if shapely.distance(shape, shapely.Point(q)) >= clearance:
                break
            t *= 1.5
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
        return {"eps": self.eps, "placement": self.placement, "escape_lower": self.lower,
                "escape_upper": self.upper, "guaranteed": self.guaranteed,
                "model": "hausdorff: erode(B, eps) inside the true object inside grow(B, eps)", "kind": "proven"}


def _escape(poly: Polygon, p1: np.ndarray, p2: np.ndarray) -> float:
    from ..planar.placement import cage_placement

    return float(cage_placement(poly, p1, p2).escape_opening)


def band_for_placement(shape: Any, p1: np.ndarray, p2: np.ndarray, eps: float) -> Band:
    """Band of the placement ``(p1, p2)`` pushed eps clear of ``shape`` (module docstring)."""
    a, b = push_out(shape, np.asarray(p1, float), np.asarray(p2, float), eps)
    opening = float(np.hypot(*(a - b)))
    inner = offset_polygon(shape, -eps)
    outer = offset_polygon(shape, eps)
    lower = _escape(inner, a, b) if inner is not None else None
    upper = _escape(outer, a, b) if outer is not None else None
    guaranteed = lower is not None and lower > opening * (1 + 1e-9)
    return Band(eps, {"finger1": a.tolist(), "finger2": b.tolist(), "opening": opening}, lower, upper, guaranteed)


def largest_eps_survived(shape: Any, p1: np.ndarray, p2: np.ndarray, hi: float, steps: int = 8) -> float:
    """The largest eps (to ``hi / 2**steps``) for which :func:`band_for_placement` is guaranteed; 0 if none.

    Bisection assumes the guarantee is lost once and for all as eps grows, which the
    model makes plausible but does not prove; the returned value is itself checked.
    """
    lo_ok, hi_bad = 0.0, float(hi)
    for _ in range(steps):
        mid = 0.5 * (lo_ok + hi_bad)
        if band_for_placement(shape, p1, p2, mid).guaranteed:
            lo_ok = mid
        else:
            hi_bad = mid
    return lo_ok
