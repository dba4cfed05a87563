"""Fingers anywhere: a placement of two point fingers in free space (docs/design.md#free-space-placements).

Notation: F is the plane minus the polygon's interior, P = (p1, p2) in F x F,
|P| its opening and B(P) the bottleneck: the smallest, over paths in F x F
from P to coincident fingers, of the largest opening on the path.

Reduction to contact space. Cast the segment p1 -> p2 against the interior:
finger 1 slides along it to the first point where the segment enters the
interior (``a``), finger 2 slides back along it to the last such point
(``b``). Both moves keep the fingers on the line p1 p2 and bring them closer,
so the opening never rises and Q = (a, b) lies in contact space with
|Q| <= |P|. If the segment never enters the interior the fingers meet and P
is not caged. Otherwise the path P -> Q and its reverse give

    B(P) = max(|P|, B(Q)),

(every path from P starts at |P|; the reverse path joins Q to P below |P|),
and squeezing from Q down to its immobilizing grasp G gives B(Q) = max(|Q|,
B(G)) in the same way, so B(P) = max(|P|, sigma_esc(G)). The placement is
caged at its own opening exactly when sigma_esc(G) > |P| (strictly: at
equality the fingers slip out at opening |P|), and it closes onto G.

Fingers in a hole. Run on a hole's boundary (:func:`.holes.hole_polygon`, clockwise) the same
reduction answers for two fingers inside that hole: the object is then what lies outside the
ring, so "entering the interior" means leaving the hole (:func:`object_inside_ring`), and the
squeeze from Q is the hole's (its escape is the fingers meeting inside the hole).

Examples
--------
>>> from solver.polygon import normalize_polygon
>>> u = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
>>> poly, _ = normalize_polygon(u)
>>> res = cage_placement(poly, (1.5, 1.2), (1.5, -0.1))
>>> res.caged, round(res.escape_opening, 6), res.first_contact["finger"]
(True, 1.414214, 2)
>>> res.immobilizing_grasp["opening"]
1.0
>>> cage_placement(poly, (1.5, 2.0), (1.5, -0.5)).caged  # opening 2.5 is above sqrt 2
False
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from numpy.typing import ArrayLike

from ..errors import GraspError
from ..polygon import NormalizationReport, Polygon
from .cage import cage2d
from .contact import ContactSpace
from .minima import MinimaTable
from .report import polygon_report

if TYPE_CHECKING:
    from .mergetree import MergeTree

__all__ = [
    "PlacementResult",
    "cage_placement",
    "finger_point",
    "first_touch",
    "free_point",
    "object_inside_ring",
    "segment_entry",
]


@dataclass
class PlacementResult:
    """Answer of a fingers-anywhere query; :meth:`to_dict` is JSON-ready.

    Attributes
    ----------
    caged : bool
        The placement is caged at its own opening: B(P) > |P|.
    opening : float
        |P|, the distance between the two finger points.
    escape_opening : float
        B(P): the placement stays caged for every opening limit below it
        (equals ``opening`` when it is not caged).
    start : dict
        ``{"finger1": [x, y], "finger2": [x, y]}`` as given.
    first_contact : dict or None
        The first finger to touch the object when both close along the line
        between them at equal speed: ``finger`` (1 or 2), ``point``, ``s``,
        ``feature`` and ``travel`` (distance moved). None when they meet.
    contact : dict or None
        Q, the contact-space placement both fingers reach (``Grasp2D``).
    immobilizing_grasp : dict or None
        G, the grasp squeezing from Q ends at (None when the fingers meet).
    grasp_escape_opening : float or None
        sigma_esc(G), the escape opening of that grasp.
    caging_sets : list of dict
        The caging sets of G that contain P (``max_opening`` above |P|).
    """

    caged: bool
    opening: float
    escape_opening: float
    start: dict[str, Any]
    first_contact: dict[str, Any] | None
    contact: dict[str, Any] | None
    immobilizing_grasp: dict[str, Any] | None
    grasp_escape_opening: float | None
    caging_sets: list[dict[str, Any]]
    stats: dict[str, Any]
    polygon: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready result (a deep copy)."""
        return asdict(self)


def _crossings(poly: Polygon, p: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Sorted parameters ``t`` in [0, 1] where ``p + t r`` meets an edge's line within the edge.

    Collinear overlaps contribute the overlap's end points, so between two
    consecutive parameters the open segment is entirely inside, outside or on
    the boundary.
    """
    q, s = poly.vertices, poly.edge_vectors
    qp = q - p
    denom = r[0] * s[:, 1] - r[1] * s[:, 0]
    rr = float(r @ r)
    length = np.sqrt(rr)
    parallel = np.abs(denom) <= poly.tol.angle * length * poly.edge_lengths
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / denom
        u = (qp[:, 0] * r[1] - qp[:, 1] * r[0]) / denom
    slack = poly.eps / poly.edge_lengths
    hit = ~parallel & (u >= -slack) & (u <= 1.0 + slack)
    # A parallel edge matters only when it lies on the segment's line.
    off_line = np.abs(qp[:, 0] * r[1] - qp[:, 1] * r[0]) / length
    on_line = parallel & (off_line <= poly.eps)
    t_ends = np.concatenate([qp[on_line] @ r / rr, (qp[on_line] + s[on_line]) @ r / rr])
    ts = np.concatenate([[0.0, 1.0], t[hit], t_ends])
    return np.unique(np.clip(ts[np.isfinite(ts)], 0.0, 1.0))


def object_inside_ring(poly: Polygon) -> bool:
    """Whether the object lies inside the polygon's ring (counter-clockwise: an outer boundary).

    A hole's boundary, clockwise (:func:`.holes.hole_polygon`), has the object outside it.
    """
    x, y = poly.vertices[:, 0], poly.vertices[:, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) > 0.0


def _in_object(poly: Polygon, pts: np.ndarray) -> np.ndarray:
    """(m,) bool: which of the (m, 2) points are in the object's interior, farther than eps from the ring."""
    _, dist, _ = poly.project(pts)
    inside = shapely.contains_xy(poly.shape, pts[:, 0], pts[:, 1])
    return (inside if object_inside_ring(poly) else ~inside) & (dist > poly.eps)


def segment_entry(poly: Polygon, p1: np.ndarray, p2: np.ndarray) -> tuple[float, float] | None:
    """First and last parameters at which the segment ``p1 -> p2`` is in the polygon's interior.

    Parameters
    ----------
    poly : Polygon
    p1, p2 : (2,) float

    Returns
    -------
    (t_in, t_out) or None
        ``p1 + t_in (p2 - p1)`` is where the segment first enters the
        interior, ``p1 + t_out (p2 - p1)`` where it last leaves it; None when
        the segment stays in free space (touching the boundary is free).
    """
    r = p2 - p1
    length = float(np.hypot(*r))
    if length <= poly.eps:
        return None
    ts = _crossings(poly, p1, r)
    keep = np.diff(ts) * length > poly.eps
    lo, hi = ts[:-1][keep], ts[1:][keep]
    if lo.size == 0:
        return None
    mid = p1[None, :] + 0.5 * (lo + hi)[:, None] * r[None, :]
    inside = _in_object(poly, mid)
    if not inside.any():
        return None
    k = np.flatnonzero(inside)
    return float(lo[k[0]]), float(hi[k[-1]])


def finger_point(value: ArrayLike, k: int) -> np.ndarray:
    """(2,) float: finger ``k``'s point, or ``bad_grasp`` when it is not two finite numbers."""
    try:
        pt = np.asarray(value, dtype=np.float64).reshape(2)
    except (TypeError, ValueError):
        raise GraspError("bad_grasp", f"finger{k}: point must be [x, y]", {"finger": k}) from None
    if not np.isfinite(pt).all():
        raise GraspError("bad_grasp", f"finger{k}: point is not finite", {"finger": k})
    return pt


def free_point(poly: Polygon, value: ArrayLike, k: int) -> np.ndarray:
    """(2,) float: finger ``k``'s point, refused with ``finger_inside_object`` in the object's interior."""
    pt = finger_point(value, k)
    if bool(_in_object(poly, pt[None, :])[0]):
        _, dist, _ = poly.project(pt[None, :])
        raise GraspError(
            "finger_inside_object",
            f"finger{k} at {pt.tolist()} is inside the object ({dist[0]:.6g} from its boundary)",
            {"finger": k, "point": pt.tolist(), "distance": float(dist[0])},
        )
    return pt


def first_touch(contact: dict[str, Any], travel1: float, travel2: float) -> dict[str, Any]:
    """The ``FirstContact`` dict of the finger that moved less to reach its contact (finger 1 on a tie).

    ``contact`` is the contact placement's ``Grasp2D`` dict; ``travel1``, ``travel2`` how far each
    finger moved to it.
    """
    first = 1 if travel1 <= travel2 else 2
    touched = contact[f"finger{first}"]
    return {
        "finger": first,
        "point": list(touched["point"]),
        "s": touched["s"],
        "feature": touched["feature"],
        "travel": float(min(travel1, travel2)),
    }


def cage_placement(
    poly: Polygon,
    p1: ArrayLike,
    p2: ArrayLike,
    *,
    tree: MergeTree | None = None,
    space: ContactSpace | None = None,
    table: MinimaTable | None = None,
    report: NormalizationReport | None = None,
    extent: bool = False,
) -> PlacementResult:
    """Is a placement of two point fingers anywhere outside the polygon caged?

    Parameters
    ----------
    poly : Polygon
        A normalised polygon.
    p1, p2 : (2,) float
        Finger points outside the interior (on the boundary is allowed).
    tree : MergeTree, optional
        The polygon's merge tree: the contact-space part becomes a lookup.
        Without it the lazy search of :func:`cage2d` runs.
    space, table : optional
        Reused by the search (see :func:`cage2d`).
    report : NormalizationReport, optional
        Echoed in ``polygon``.
    extent : bool, optional
        With ``tree``: also compute each caging set's extent (an O(n^2)
        pass over the rectangles, the dominant cost of a lookup on large
        polygons); off by default, leaving ``extent`` None. The search always
        reports extents.

    Returns
    -------
    PlacementResult

    Raises
    ------
    GraspError
        ``bad_grasp`` (not two finite points), ``finger_inside_object``.
    """
    t0 = time.perf_counter()
    a = free_point(poly, p1, 1)
    b = free_point(poly, p2, 2)
    opening = float(np.hypot(*(a - b)))
    start = {"finger1": a.tolist(), "finger2": b.tolist()}
    stats: dict[str, Any] = {"nodes_explored": 0, "method": "merge_tree" if tree is not None else "search"}
    notes: list[str] = []
    poly_out = polygon_report(poly, report)
    entry = segment_entry(poly, a, b)
    if entry is None:
        notes.append("the segment between the fingers misses the object's interior: they close without touching it")
        stats["elapsed_s"] = time.perf_counter() - t0
        return PlacementResult(False, opening, opening, start, None, None, None, None, [], stats, poly_out, notes)
    t_in, t_out = entry
    q1 = a + t_in * (b - a)
    q2 = a + t_out * (b - a)
    spec = {"finger1": {"point": q1.tolist()}, "finger2": {"point": q2.tolist()}}
    if tree is not None:
        res = tree.query(spec, extent=extent)
    else:
        res = cage2d(poly, spec, trace=False, space=space, table=table)
    contact = res.start
    first_contact = first_touch(contact, t_in * opening, (1.0 - t_out) * opening)
    grasp_esc = res.escape_opening if res.immobilizing_grasp is not None else None
    caged = grasp_esc is not None and grasp_esc > opening + poly.eps
    sets = [c for c in res.caging_sets if c["max_opening"] > opening + poly.eps] if caged else []
    if res.immobilizing_grasp is None:
        notes.append("squeezing from the first contacts lets the fingers meet along the boundary")
    elif not caged:
        notes.append("the grasp the fingers close onto escapes at or below this placement's opening")
    stats.update(nodes_explored=res.stats.get("nodes_explored", 0), elapsed_s=time.perf_counter() - t0)
    return PlacementResult(
        caged=bool(caged),
        opening=opening,
        escape_opening=float(max(opening, grasp_esc)) if grasp_esc is not None else opening,
        start=start,
        first_contact=first_contact,
        contact=contact,
        immobilizing_grasp=res.immobilizing_grasp,
        grasp_escape_opening=grasp_esc,
        caging_sets=sets,
        stats=stats,
        polygon=poly_out,
        notes=notes,
    )
