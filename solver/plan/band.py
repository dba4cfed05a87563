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

What the band proves is "caged": the fingers cannot be separated from B' without opening to
B_erode(P) or wider. It does not say which grasp squeezing closes onto (a perturbed object has
its own grasps), and nothing for objects outside the model (a different topology).

Monotonicity in eps (why ``largest_eps_survived`` may bisect). Let eps1 < eps2 with placements
P1 = push_out(eps1), P2 = push_out(eps2) and E_k = erode(B, eps_k), so E2 <= E1 and the free
spaces satisfy F(E1) <= F(E2): every escape path against the larger object E1 is one against E2.
Suppose (i) moving each finger straight from P2 to P1 stays outside B (so in F(E2)), and (ii)
|P1| <= |P2|. If P2 is guaranteed (B_E2(P2) > |P2|) so is P1: otherwise for every d > 0 some path
from P1 in F(E1) reaches coincident fingers with openings <= |P1| + d; preceded by the straight
motion from P2 (its opening is the norm of an affine function of the motion parameter, so convex,
at most max(|P1|, |P2|) = |P2|) it is a path from P2 in F(E2) with openings <= |P2| + d, so
B_E2(P2) <= |P2|, a contradiction. :func:`monotone_for` checks (i) and (ii) for every pair in
(0, hi] at once; then "guaranteed" is a down-set of eps and bisection finds its end.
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
    "monotone_for",
    "monotone_up_to",
    "cone_factor",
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


def cone_factor(poly: Polygon, finger: dict[str, Any], d: np.ndarray) -> float:
    """s in (0, 1]: near the finger's contact p, ``dist(p + t d, own edges) = t s`` (1 on an edge).

    At a vertex, an incident edge whose direction from p makes an acute angle with d is at
    line distance ``t |n . d|`` (its normal n) while the foot stays on it, and farther after;
    an edge pointing away is at distance t.
    """
    feature = finger["feature"]
    if feature["kind"] != "vertex":
        return 1.0
    k = int(feature["index"])
    out = 1.0
    for e, u in ((k, poly.tangents[k]), (k - 1, -poly.tangents[k - 1])):
        if float(u @ d) > 0:
            out = min(out, abs(float(poly.outward_normals[e] @ d)))
    return max(out, 1e-6)


def push_out(poly: Polygon, grasp: dict[str, Any], eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Move each finger of a grasp outward until it is eps clear of the object.

    The first try is ``t = clearance / s`` along the finger's outward direction (s:
    :func:`cone_factor`), exact where only the finger's own edges are near; otherwise t grows by
    1.25 until clear.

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
        t = clearance / cone_factor(poly, grasp[name], d)
        for _ in range(60):  # outside a vertex's normal cone the distance grows at least like t sin(angle)
            q = p + t * d
            # The relative slack makes the first try succeed whenever the exact distance is the
            # clearance, so the push is t = clearance / s for every eps alike.
            if shapely.distance(shape, shapely.Point(q)) >= clearance * (1 - 1e-9):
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


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances ``(k,)`` of points ``(k, 2)`` to segments ``a[j] b[j]`` ``(k, 2)``, pairwise."""
    ab = b - a
    length2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
    t = np.clip(((points - a) * ab).sum(axis=1) / length2, 0.0, 1.0)
    return np.hypot(*(points - a - t[:, None] * ab).T)


def _cone_clear(poly: Polygon, finger: dict[str, Any], d: np.ndarray, s: float, top: float) -> bool:
    """Whether ``dist(p + t d, B) >= t s`` for every t in (0, top] (up to rounding).

    For each edge, ``g(t) = dist(p + t d, edge) - t s`` is convex (the distance from a point moving
    on a line to a convex set is convex), so a golden-section search finds its minimum on
    [0, top]; the finger's own edges are ``t s`` or more by :func:`cone_factor`.
    """
    p = np.asarray(finger["point"], dtype=np.float64)
    a, b = poly.vertices, np.roll(poly.vertices, -1, axis=0)
    lo, hi = np.zeros(poly.n), np.full(poly.n, float(top))
    ratio = (np.sqrt(5) - 1) / 2
    for _ in range(60):
        m1, m2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        g1 = _segment_distance(p + m1[:, None] * d, a, b) - m1 * s
        g2 = _segment_distance(p + m2[:, None] * d, a, b) - m2 * s
        left = g1 < g2
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    t = 0.5 * (lo + hi)
    g = _segment_distance(p + t[:, None] * d, a, b) - t * s
    return bool((g >= -1e-9 * max(top, poly.eps) - poly.eps).all())


def monotone_for(poly: Polygon, grasp: dict[str, Any], hi: float) -> bool:
    """Whether the monotonicity lemma (module docstring) holds for this grasp on ``(0, hi]``.

    Checks (i) along each finger's ray the cone ``dist(p + t d, B) >= t s`` holds up to the push at
    ``hi`` (:func:`_cone_clear`): then for every eps <= hi the push is the first try
    ``t = clearance(eps) / s``, increasing with eps, on a ray segment outside the object; (ii) the
    opening ``|w + c (d1 / s1 - d2 / s2)|`` (``w = p1 - p2``, c the clearance) does not decrease with
    c: it is convex in c, so ``w . (d1 / s1 - d2 / s2) >= 0`` suffices.
    """
    clearance = hi * _CHORD * (1 + 1e-6) + poly.eps
    steps = []
    for name in ("finger1", "finger2"):
        d = outward_direction(poly, grasp[name])
        s = cone_factor(poly, grasp[name], d)
        if not _cone_clear(poly, grasp[name], d, s, clearance / s):
            return False
        steps.append(d / s)
    w = np.asarray(grasp["finger1"]["point"], dtype=np.float64) - np.asarray(
        grasp["finger2"]["point"], dtype=np.float64
    )
    return bool(w @ (steps[0] - steps[1]) >= 0)


def monotone_up_to(poly: Polygon, grasp: dict[str, Any], hi: float, halvings: int = 6) -> float:
    """The largest of ``hi, hi / 2, ..., hi / 2**halvings`` on which :func:`monotone_for` holds; 0 if none."""
    top = float(hi)
    for _ in range(halvings + 1):
        if monotone_for(poly, grasp, top):
            return top
        top /= 2
    return 0.0


def largest_eps_survived(poly: Polygon, grasp: dict[str, Any], hi: float, steps: int = 6) -> tuple[float, bool]:
    """The largest eps (to ``hi / 2**steps``) for which :func:`band_for_grasp` is guaranteed; 0 if none.

    Returns
    -------
    eps : float
        One at which the band was computed and held.
    monotone : bool
        Whether the lemma's conditions (:func:`monotone_for`) hold on ``(0, min(hi, eps + step)]``:
        then every eps below the answer is guaranteed too and ``eps + step`` is not, so the
        answer is the end of the guaranteed eps to within one step there. When False the answer
        is still an eps where the band held, but a larger one may exist.
    """
    lo_ok, hi_bad = 0.0, float(hi)
    for _ in range(steps):
        mid = 0.5 * (lo_ok + hi_bad)
        if band_for_grasp(poly, grasp, mid, upper=False).guaranteed:
            lo_ok = mid
        else:
            hi_bad = mid
    needed = min(float(hi), lo_ok + float(hi) / 2**steps)
    return lo_ok, monotone_for(poly, grasp, needed)
