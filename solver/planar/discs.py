"""Disc fingers of radius r: a certified escape-opening interval (thesis 2.11, docs/design.md#disc-fingers).

The disc centres move outside CB, the polygon B grown by r (its boundary has
circular arcs of radius r around vertices). The solver brackets CB between two
polygons and runs the exact point-finger machinery on both:

* ``P_in`` = B, every edge swept by r on both sides (rectangles), and, at every
  vertex, a polygon *inscribed* in the circle of radius r (chords): P_in is
  inside CB, so its free space is larger;
* ``P_out`` = the same with polygons *circumscribed* about those circles
  (tangents): P_out contains CB, so its free space is smaller.

For a placement P of the two centres that is free for all three, every path
in F(CB) is one in F(P_in) and every path in F(P_out) is one in F(CB), so

    B_in(P) <= B_CB(P) <= B_out(P).

Each circle's angles always include the normals of the edges at its vertex
(so the rectangles' sides and the tangents there agree, and the straight parts
of CB are parts of both polygons' boundaries) and the direction of any centre
closer than the tangent polygon's corners (so the centre stays on or outside
the tangent polygon). Chord error r (1 - cos(t / 2)), tangent error
r (1 / cos(t / 2) - 1) for an angle step t. The interval is narrowed by
halving t only on the circles that carry a finger of the limiting puncture
(the escape saddle) in either approximation; if no such finger is on an arc,
or if a round did not halve the width, every circle is refined.

Escape. Two touching discs are one connected obstacle, which cannot hold a
simply connected object, so the escape set is the band ``|c1 - c2| <= 2 r``:
the search stops at the first node whose opening is at most 2 r, and a squeeze
that reaches the band escapes. (The point-finger reduction on CB alone would
use the diagonal ``c1 = c2``; the two differ when the centres cannot close
monotonically from the band, for instance around a spike of B narrower than
the discs.)

Every call refines from scratch; :mod:`solver.planar.disc_trees` keeps a placement-independent
refinement state per (polygon, radius) with the merge trees of both approximations, so that a
repeated query is two casts and two tree walks (it shares :func:`reduce_to_grasp`,
:func:`hot_circles` and :func:`disc_result` with this module).

Only the outer boundary of CB is used: a centre in a hole of CB (inside a
closed-off cavity, for instance a C whose mouth is narrower than 2 r) is
refused with ``finger_in_hole`` (holes are not supported yet).

Examples
--------
>>> from solver.polygon import normalize_polygon
>>> u = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
>>> poly, _ = normalize_polygon(u)
>>> res = cage_discs(poly, 0.1, (1.5, 1.15), (1.5, -0.1))
>>> res.caged, res.exact, round(res.escape_opening, 4), round(res.escape_gap, 4)
(True, False, 1.6556, 1.4556)

The closed form: disc 1 sits in the slot's corner at (1.1, 1.1), disc 2 must
round the corner (0, 0), so sigma = 1.1 sqrt 2 + 0.1 = 1.65563.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.ops import unary_union

from ..errors import GeometryError, GraspError
from ..polygon import Polygon, normalize_polygon
from ..search import Interpretation, best_first, interpret
from .contact import ContactSpace
from .graph import CagingGraph2D
from .grasp import place_grasp, squeeze
from .minima import table_for
from .placement import segment_entry

__all__ = ["DiscResult", "cage_discs", "grown_pair", "centre_from_contact"]

DEFAULT_STEPS = 32
"""Chords (and tangents) per full circle before refinement."""

MAX_STEPS = 1 << 16
"""Finest angle step per circle: 2 pi / MAX_STEPS (below it the chord error is ~1e-9 r)."""


@dataclass
class DiscResult:
    """Answer of a disc-finger query; :meth:`to_dict` is JSON-ready.

    Openings are centre distances; ``*_gap`` fields are the gaps between the
    discs (centre distance minus 2 r).

    Attributes
    ----------
    caged : bool or None
        True when certainly caged (``escape_opening > opening``), False when
        certainly not (``escape_opening_upper <= opening``), None when the
        opening lies inside the final interval.
    exact : bool
        The interval has zero width (no arc carries the answer).
    escape_opening, escape_opening_upper : float
        Certified bounds of B(P): the placement is caged for every opening
        limit below ``escape_opening``.
    interval_width : float
    tolerance : float
        The width the refinement aimed at (object units).
    converged : bool
        Width at most the tolerance.
    start : dict
        The disc centres ``{"finger1": [x, y], "finger2": [x, y]}``.
    immobilizing_grasp : dict or None
        The grasp the squeeze ends at (by the outer approximation): per
        finger its ``centre`` and ``contacts`` (the points of B it touches;
        two in a concave corner of CB), the opening and the gap.
    first_contact : dict or None
        The first disc to touch B when both close along the line between
        the centres (outer approximation), with its centre and contacts.
    """

    caged: bool | None
    exact: bool
    finger_radius: float
    opening: float
    gap: float
    escape_opening: float
    escape_opening_upper: float
    escape_gap: float
    escape_gap_upper: float
    interval_width: float
    tolerance: float
    converged: bool
    start: dict[str, Any]
    immobilizing_grasp: dict[str, Any] | None
    first_contact: dict[str, Any] | None
    stats: dict[str, Any]
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready result (a deep copy)."""
        return asdict(self)


def _angles(base: np.ndarray, steps: int, extra: Sequence[float]) -> np.ndarray:
    """Sorted angles in [0, 2 pi): a uniform grid of ``steps`` plus the given directions."""
    a = np.concatenate(
        [
            np.arange(steps) * (2.0 * math.pi / steps),
            np.mod(base, 2.0 * math.pi),
            np.mod(np.asarray(extra, float), 2.0 * math.pi),
        ]
    )
    a = np.unique(a)
    # Directions closer than float noise would give a degenerate tangent corner.
    keep = np.concatenate([[True], np.diff(a) > 1e-12])
    a = a[keep]
    if a.size > 1 and a[-1] - a[0] > 2.0 * math.pi - 1e-12:
        a = a[:-1]
    return a


def _circle_polygons(centre: np.ndarray, r: float, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inscribed (vertices at ``angles``) and circumscribed (tangent at ``angles``) rings, (k, 2) each."""
    inner = centre + r * np.column_stack([np.cos(angles), np.sin(angles)])
    nxt = np.roll(angles, -1)
    gap = np.mod(nxt - angles, 2.0 * math.pi)
    mid = angles + 0.5 * gap
    radius = r / np.cos(0.5 * gap)
    outer = centre + radius[:, None] * np.column_stack([np.cos(mid), np.sin(mid)])
    return inner, outer


def grown_pair(
    poly: Polygon, r: float, steps: np.ndarray, extra: Sequence[Sequence[float]]
) -> tuple[shapely.Polygon, shapely.Polygon]:
    """The inner and outer polygonal approximations of B grown by r.

    Parameters
    ----------
    poly : Polygon
        B (normalised).
    r : float
        Finger radius, > 0.
    steps : (n,) int
        Chords per full circle at each vertex.
    extra : list of list of float
        Extra directions (radians) per vertex.

    Returns
    -------
    inner, outer : shapely.Polygon
        ``inner`` inside CB, ``outer`` containing it.
    """
    v = poly.vertices
    n = poly.n
    nrm = poly.outward_normals
    a, b = v, np.roll(v, -1, axis=0)
    rects = shapely.polygons(np.stack([a - r * nrm, b - r * nrm, b + r * nrm, a + r * nrm], axis=1))
    normal_angle = np.arctan2(nrm[:, 1], nrm[:, 0])
    inner_parts, outer_parts = [poly.shape, *rects], [poly.shape, *rects]
    for i in range(n):
        ang = _angles(np.array([normal_angle[i - 1], normal_angle[i]]), int(steps[i]), extra[i])
        ring_in, ring_out = _circle_polygons(v[i], r, ang)
        inner_parts.append(shapely.Polygon(ring_in))
        outer_parts.append(shapely.Polygon(ring_out))
    return unary_union(inner_parts), unary_union(outer_parts)


def centre_from_contact(poly: Polygon, contact: Sequence[float], r: float) -> np.ndarray:
    """Centre of a disc of radius r touching B at a boundary point in an edge's interior.

    Raises
    ------
    GraspError
        ``grasp_off_boundary`` (farther than the snapping tolerance),
        ``ambiguous_contact`` (at a vertex, where the centre is any point of an arc).
    """
    p = np.asarray(contact, float).reshape(2)
    s, dist, edge = poly.project(p[None, :])
    tol = poly.tol.snap_length(poly.scale)
    if dist[0] > tol:
        raise GraspError(
            "grasp_off_boundary",
            f"contact {p.tolist()} is {dist[0]:.6g} from the boundary",
            {"point": p.tolist(), "distance": float(dist[0])},
        )
    e = int(edge[0])
    t = float(s[0] - poly.arc[e]) % poly.perimeter
    if t <= poly.eps or poly.edge_lengths[e] - t <= poly.eps:
        raise GraspError(
            "ambiguous_contact",
            f"contact {p.tolist()} is at a vertex: give the disc centre instead",
            {"point": p.tolist()},
        )
    return poly.point_at(s[0]) + r * poly.outward_normals[e]


class _BandGraph:
    """The caging graph of an approximation with the escape set ``d <= 2 r``."""

    def __init__(self, graph: CagingGraph2D, band: float):
        self.graph = graph
        self.value = graph.value
        self.neighbours = graph.neighbours
        self.is_immobilizing = graph.is_immobilizing
        self.band = band

    def is_escape(self, node: int) -> bool:
        return self.graph.value(node) <= self.band


@dataclass
class Side:
    """One approximation's answer for the placement."""

    bottleneck: float
    poly: Polygon | None = None
    space: ContactSpace | None = None
    grasp: int | None = None
    saddle: int | None = None
    contact: tuple[np.ndarray, np.ndarray] | None = None
    first: int | None = None


def reduce_to_grasp(
    poly: Polygon, c1: np.ndarray, c2: np.ndarray, band: float, graph_of: Callable[[], CagingGraph2D]
) -> tuple[Side, int | None, CagingGraph2D | None]:
    """Cast and squeeze for point fingers outside one approximation (the fingers-anywhere reduction).

    Parameters
    ----------
    poly : Polygon
        The approximation (normalised).
    c1, c2 : (2,) float
        Disc centres, free for ``poly``.
    band : float
        2 r.
    graph_of : callable
        The approximation's caging graph (built by the search, read from a merge tree's table by
        the cached path); called only when the fingers reach contact space apart.

    Returns
    -------
    side : Side
        Bottleneck the opening so far, with the contacts and the grasp reached.
    node : int or None
        The immobilizing grasp to find the escape from; None when the answer is the opening (the
        fingers close to the band, or onto no immobilizing grasp).
    graph : CagingGraph2D or None
        The graph ``graph_of`` gave, if it was called.
    """
    opening = float(np.hypot(*(c1 - c2)))
    entry = segment_entry(poly, c1, c2)
    if entry is None:
        return Side(opening), None, None
    t_in, t_out = entry
    q1, q2 = c1 + t_in * (c2 - c1), c1 + t_out * (c2 - c1)
    first = 1 if t_in <= 1.0 - t_out else 2
    side = Side(opening, poly, contact=(q1, q2), first=first)
    if float(np.hypot(*(q1 - q2))) <= band + poly.eps:
        return side, None, None
    graph = graph_of()
    space = graph.space
    placement = place_grasp(space, {"finger1": {"point": q1.tolist()}, "finger2": {"point": q2.tolist()}})
    node, _ = squeeze(graph, placement)
    side.space = space
    if space.value(node) <= band + poly.eps or space.is_escape(node) or not graph.is_immobilizing(node):
        return side, None, graph
    side.grasp = node
    return side, node, graph


def _answer(ring: np.ndarray, c1: np.ndarray, c2: np.ndarray, band: float) -> Side:
    """B(P) with band escape for point fingers outside one approximation's outer ring (lazy search)."""
    poly, _ = normalize_polygon(ring)
    return search_side(poly, c1, c2, band)


def search_side(poly: Polygon, c1: np.ndarray, c2: np.ndarray, band: float) -> Side:
    """B(P) with band escape for point fingers outside a (normalised) approximation, by the lazy search."""

    def graph_of() -> CagingGraph2D:
        space = ContactSpace(poly)
        return CagingGraph2D(space, table_for(space))

    side, node, graph = reduce_to_grasp(poly, c1, c2, band, graph_of)
    if node is None or graph is None:
        return side
    band_graph = _BandGraph(graph, band + poly.eps)
    closed = best_first(band_graph, node)
    interp: Interpretation = interpret(closed, band_graph, graph.space.eps)
    if interp.escape_opening is None:
        raise GeometryError("no_escape", "the search found no escape around the grown object")
    side.bottleneck = max(side.bottleneck, float(interp.escape_opening))
    if interp.punctures:
        side.saddle = closed.nodes[interp.punctures[-1].saddle]
    return side


def _arc_vertices(poly: Polygon, r: float, points: Sequence[np.ndarray]) -> set[int]:
    """Vertices of B whose circle holds a point: its nearest point on B is that vertex."""
    out: set[int] = set()
    for p in points:
        s, dist, edge = poly.project(np.asarray(p, float)[None, :])
        e = int(edge[0])
        t = float(s[0] - poly.arc[e]) % poly.perimeter
        if dist[0] < 0.5 * r:
            continue
        if t <= poly.eps:
            out.add(e)
        elif poly.edge_lengths[e] - t <= poly.eps:
            out.add((e + 1) % poly.n)
    return out


def _contacts_on_b(poly: Polygon, centre: np.ndarray, r: float) -> list[list[float]]:
    """Points of B touched by a disc of radius r at ``centre``: the nearest point of each edge
    within r (a disc in a concave corner of CB touches two edges), duplicates at shared vertices merged."""
    rel = centre[None, :] - poly.vertices
    t = np.clip(np.einsum("nk,nk->n", rel, poly.tangents), 0.0, poly.edge_lengths)
    foot = poly.vertices + t[:, None] * poly.tangents
    dist = np.hypot(*(centre[None, :] - foot).T)
    touch = foot[dist <= r + poly.tol.snap_length(r)]
    out: list[list[float]] = []
    for p in touch:
        if all(np.hypot(*(p - np.asarray(q))) > poly.eps for q in out):
            out.append(p.tolist())
    return out


def _check_centre(poly: Polygon, c: np.ndarray, r: float, k: int) -> None:
    if not np.isfinite(c).all():
        raise GraspError("bad_grasp", f"finger{k}: centre is not finite", {"finger": k})
    _, dist, _ = poly.project(c[None, :])
    inside = bool(shapely.contains_xy(poly.shape, c[0], c[1]))
    if inside or dist[0] < r - poly.eps:
        depth = r + dist[0] if inside else r - dist[0]
        raise GraspError(
            "finger_inside_object",
            f"disc {k} at {c.tolist()} overlaps the object by {depth:.6g}",
            {"finger": k, "point": c.tolist(), "overlap": float(depth)},
        )


def check_placement(
    poly: Polygon, radius: float, c1: Sequence[float], c2: Sequence[float]
) -> tuple[float, np.ndarray, np.ndarray]:
    """The radius and both centres of a disc placement, checked.

    Returns
    -------
    r : float
    a, b : (2,) float

    Raises
    ------
    GraspError
        ``bad_radius``, ``finger_inside_object``, ``discs_overlap``.
    """
    r = float(radius)
    if not math.isfinite(r) or r <= 0.0:
        raise GraspError(
            "bad_radius", f"the finger radius must be a positive number, got {radius!r}", {"radius": radius}
        )
    a, b = np.asarray(c1, float).reshape(2), np.asarray(c2, float).reshape(2)
    _check_centre(poly, a, r, 1)
    _check_centre(poly, b, r, 2)
    opening = float(np.hypot(*(a - b)))
    if opening < 2.0 * r - poly.eps:
        raise GraspError(
            "discs_overlap",
            f"the discs overlap: centre distance {opening:.6g} < 2 r = {2.0 * r:.6g}",
            {"opening": opening, "radius": r},
        )
    return r, a, b


def refuse_in_hole(outer: shapely.Polygon, centres: Iterable[np.ndarray]) -> None:
    """``finger_in_hole`` for a centre in a hole of the outer approximation (a cavity the growing closed off)."""
    filled = shapely.Polygon(outer.exterior)
    for j, c in enumerate(centres, start=1):
        if filled.contains(shapely.Point(c)) and not outer.contains(shapely.Point(c)):
            raise GraspError(
                "finger_in_hole",
                f"disc {j} is inside a cavity closed off by the grown object "
                "(a disc there cages the object by itself); fingers in holes are not supported yet",
                {"finger": j},
            )


def hot_circles(poly: Polygon, r: float, sides: Iterable[Side], width: float, previous: float) -> set[int]:
    """The circles to refine next: those carrying a finger of either side's escape saddle.

    Refining the saddle's arcs normally halves the width or better; when it does not
    (``width > previous / 2``), or when no saddle finger is on an arc, the limit sits elsewhere
    (another arc, or an arc end) and every circle is refined.
    """
    hot: set[int] = set()
    for side in sides:
        if side.saddle is not None and side.space is not None:
            x1, y1, x2, y2 = side.space.points(side.saddle)
            hot |= _arc_vertices(poly, r, [np.array([x1, y1]), np.array([x2, y2])])
    if not hot or width > 0.5 * previous:
        hot = set(range(poly.n))
    return hot


def bracket(poly: Polygon, lo_side: Side, hi_side: Side) -> tuple[float, float]:
    """The certified interval from the two sides' bottlenecks (``interval_inverted`` if they cross)."""
    lo, hi = lo_side.bottleneck, hi_side.bottleneck
    if hi < lo - poly.eps:
        raise GeometryError("interval_inverted", f"the outer bound {hi!r} is below the inner bound {lo!r}")
    return lo, max(hi, lo)


def disc_result(
    poly: Polygon,
    r: float,
    a: np.ndarray,
    b: np.ndarray,
    lo: float,
    hi: float,
    hi_side: Side,
    tol: float,
    notes: list[str],
    stats: dict[str, Any],
) -> DiscResult:
    """The :class:`DiscResult` of a final interval ``[lo, hi]``; the grasp and first contact are the outer side's.

    ``stats`` needs ``rounds`` (for the note on a width above the tolerance); ``notes`` are kept first.
    """
    opening = float(np.hypot(*(a - b)))
    band = 2.0 * r
    caged: bool | None
    if lo > opening + poly.eps:
        caged = True
    elif hi <= opening + poly.eps:
        caged = False
    else:
        caged = None
        notes.append("the opening lies inside the certified interval: caged is undecided at this tolerance")
    if hi - lo > tol:
        notes.append(f"interval width {hi - lo:.3g} is above the tolerance {tol:.3g} after {stats['rounds']} rounds")
    grasp = None
    if hi_side.grasp is not None and hi_side.space is not None:
        x1, y1, x2, y2 = hi_side.space.points(hi_side.grasp)
        g1, g2 = np.array([x1, y1]), np.array([x2, y2])
        d = float(np.hypot(*(g1 - g2)))
        grasp = {
            "finger1": {"centre": g1.tolist(), "contacts": _contacts_on_b(poly, g1, r)},
            "finger2": {"centre": g2.tolist(), "contacts": _contacts_on_b(poly, g2, r)},
            "opening": d,
            "gap": d - band,
        }
    first = None
    if hi_side.contact is not None and hi_side.first is not None:
        j = hi_side.first
        c = hi_side.contact[j - 1]
        start_c = a if j == 1 else b
        first = {
            "finger": j,
            "centre": c.tolist(),
            "contacts": _contacts_on_b(poly, c, r),
            "travel": float(np.hypot(*(c - start_c))),
        }
    if caged is False and hi_side.contact is None:
        notes.append("the discs close along the line between them without touching the object")
    return DiscResult(
        caged=caged,
        exact=bool(hi - lo <= poly.eps),
        finger_radius=r,
        opening=opening,
        gap=opening - band,
        escape_opening=float(lo),
        escape_opening_upper=float(hi),
        escape_gap=float(lo - band),
        escape_gap_upper=float(hi - band),
        interval_width=float(hi - lo),
        tolerance=tol,
        converged=bool(hi - lo <= tol),
        start={"finger1": a.tolist(), "finger2": b.tolist()},
        immobilizing_grasp=grasp,
        first_contact=first,
        stats=stats,
        notes=notes,
    )


def cage_discs(
    poly: Polygon,
    radius: float,
    c1: Sequence[float],
    c2: Sequence[float],
    *,
    tolerance: float | None = None,
    steps: int = DEFAULT_STEPS,
    max_rounds: int = 12,
) -> DiscResult:
    """Is a placement of two disc fingers caged, and up to which opening?

    Every call refines from scratch with the lazy search; :func:`solver.planar.disc_trees.cage_discs_cached`
    answers from a cached per-(object, radius) state instead.

    Parameters
    ----------
    poly : Polygon
        The object B (normalised).
    radius : float
        Disc radius r > 0.
    c1, c2 : (2,) float
        Disc centres, at distance at least r from B and at least 2 r apart.
    tolerance : float, optional
        Target interval width (object units); default 1e-6 of B's diameter.
    steps : int
        Chords per circle to start with.
    max_rounds : int
        Refinement rounds at most (the result says whether it converged).

    Returns
    -------
    DiscResult

    Raises
    ------
    GraspError
        ``bad_radius``, ``finger_inside_object``, ``discs_overlap``, ``finger_in_hole``.
    """
    t0 = time.perf_counter()
    r, a, b = check_placement(poly, radius, c1, c2)
    band = 2.0 * r
    tol = float(tolerance) if tolerance is not None else 1e-6 * poly.scale
    n = poly.n
    k = np.full(n, int(steps), dtype=np.int64)
    extra: list[list[float]] = [[] for _ in range(n)]
    reach = r / math.cos(math.pi / max(int(steps), 8))
    for c in (a, b):
        d = np.hypot(*(poly.vertices - c).T)
        for i in np.flatnonzero(d < reach + poly.eps):
            extra[i].append(math.atan2(c[1] - poly.vertices[i, 1], c[0] - poly.vertices[i, 0]))
    notes: list[str] = []
    rounds = 0
    previous = math.inf
    while True:
        rounds += 1
        inner, outer = grown_pair(poly, r, k, extra)
        refuse_in_hole(outer, (a, b))
        lo_side = _answer(np.asarray(inner.exterior.coords), a, b, band)
        hi_side = _answer(np.asarray(outer.exterior.coords), a, b, band)
        lo, hi = bracket(poly, lo_side, hi_side)
        if hi - lo <= tol or rounds >= max_rounds:
            break
        hot = hot_circles(poly, r, (lo_side, hi_side), hi - lo, previous)
        previous = hi - lo
        grow = [i for i in hot if k[i] < MAX_STEPS]
        if not grow:
            notes.append("the finest angle step is reached on the limiting arcs")
            break
        k[grow] *= 2
    stats = {
        "rounds": rounds,
        "vertices_inner": int(len(inner.exterior.coords) - 1),
        "vertices_outer": int(len(outer.exterior.coords) - 1),
        "max_steps_per_circle": int(k.max()),
        "elapsed_s": time.perf_counter() - t0,
        "method": "search",
        "tree_build_s": 0.0,
    }
    return disc_result(poly, r, a, b, lo, hi, hi_side, tol, notes, stats)
