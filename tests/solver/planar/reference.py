"""Brute-force escape openings, written from the definitions, not from the graph.

Two references live here, both independent of ``solver.planar``:

* :func:`free_space_escape` -- the escape opening sigma_esc of a grasp, from
  its definition (thesis Section 2.3): the smallest c such that a path in the
  free configuration space F (both point fingers outside the polygon's
  interior) joins the grasp to a placement with coincident fingers, with the
  finger distance never above c. F is sampled by a 4D occupancy grid over
  (p1, p2); for a trial c the sub-level set {|p1 - p2| <= c} of that grid is
  labelled with ``scipy.ndimage.label`` (face connectivity: one finger makes
  one axis step at a time) and c is bisected over the finitely many distances
  the grid can realise. See docs/design.md#checking.

* :func:`contact_space_escape` -- the same bottleneck restricted to contact
  space U (both fingers on the boundary, no tunnel curves), on a fine grid of
  the torus U. It is *not* the escape opening when the polygon has
  handle-like features; it exists to show, independently of the solver, that
  paths through free space off the boundary (the tunnel curves) matter.

Error bounds
------------
Let ``h`` be the grid step and sigma* the exact escape opening.

Every grid step is a segment between two free grid points that is checked
not to cross the polygon's interior (grid points with a crossing step are
dropped), and along a segment of one finger the distance to the other finger
is convex, so it never exceeds its end values. The grid path is therefore a
real path in F and ``sigma* <= reference`` holds for every polygon, as long as
the grasp points are joined to their grid points by free segments (checked).

For a polygon whose vertices lie on the grid and whose edges run at multiples
of 45 degrees ("octilinear on the grid", :func:`is_grid_aligned`), every grid
cell is free, blocked, or cut along its diagonal, so any free point lies in a
cell whose free corners are joined by free grid steps; a continuous escape
path can be tracked by grid points at most ``sqrt(2) h`` from each finger,
hence ``reference <= sigma* + 2 sqrt(2) h``. For other polygons the tracking
radius is larger near reflex vertices that do not sit on the grid; for free
wedges of at least 90 degrees and walls and gaps at least 4 h wide it is
below ``(1 + 1/sqrt 2) h + h``, giving ``reference <= sigma* + 2 (2 + 1/sqrt 2) h``
(about 5.4 h). The general bound is an estimate under those assumptions, and
is checked empirically on rotated closed-form cases in ``test_reference.py``.

Examples
--------
Fingers on opposite sides of a square escape at opening 4; one finger moves one grid step
at a time, so the reference reads sqrt(4^2 + h^2), inside its window:

>>> square = [(0, 0), (4, 0), (4, 4), (0, 4)]
>>> r = free_space_escape(square, (2, 0), (2, 4), h=0.5)
>>> round(r.value, 6), r.aligned
(4.031129, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
import shapely
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = [
    "FreeSpaceResult",
    "free_space_escape",
    "free_space_placement",
    "disc_free_space",
    "DiscReference",
    "PlacementReference",
    "free_space_punctures",
    "contact_space_escape",
    "immobilizing_by_definition",
    "is_grid_aligned",
    "memoised",
    "ALIGNED_BOUND",
    "GENERAL_BOUND",
]

ALIGNED_BOUND = 2.0 * np.sqrt(2.0)
"""Over-estimate bound, in grid steps, for octilinear polygons on the grid."""

GENERAL_BOUND = 2.0 * (2.0 + 1.0 / np.sqrt(2.0))
"""Over-estimate bound, in grid steps, for other thick-walled polygons (estimate)."""

_EXACT = 1e-9
"""Relative slack for "this coordinate is an integer number of grid steps"."""

_NOISE = 1e-7
"""Grid units by which a point may be inside the polygon and still count as on its boundary."""


@dataclass(frozen=True)
class FreeSpaceResult:
    """The grid bottleneck of one grasp.

    Attributes
    ----------
    value : float
        Reference escape opening (object units); an upper bound of sigma*.
    h : float
        Grid step.
    aligned : bool
        The polygon is octilinear with vertices on the grid.
    bound : float
        ``value - sigma*`` lies in ``[0, bound]`` (see the module notes).
    grid_shape : tuple of int
        ``(nx, ny)`` grid points per finger; the labelled array is
        ``(nx, ny, nx, ny)``.
    dropped : int
        Free grid points dropped because one of their steps crossed the
        interior.
    """

    value: float
    h: float
    aligned: bool
    bound: float
    grid_shape: tuple[int, int]
    dropped: int


def _ring(vertices: Sequence[Sequence[float]]) -> np.ndarray:
    v = np.asarray(vertices, dtype=np.float64)
    if np.allclose(v[0], v[-1]):
        v = v[:-1]
    return v


def is_grid_aligned(vertices: Sequence[Sequence[float]], h: float) -> bool:
    """Whether all vertices are grid points and all edges run at k * 45 degrees.

    Parameters
    ----------
    vertices : (n, 2) float
    h : float
        Grid step (the grid contains the origin).
    """
    v = _ring(vertices)
    q = v / h
    if not np.allclose(q, np.round(q), rtol=0, atol=_EXACT * max(1.0, np.abs(q).max())):
        return False
    e = np.roll(q, -1, axis=0) - q
    ax, ay = np.abs(np.round(e[:, 0])), np.abs(np.round(e[:, 1]))
    return bool(np.all((ax == 0) | (ay == 0) | (ax == ay)))


def _core(poly: shapely.Polygon) -> shapely.Polygon:
    """The polygon's interior shrunk by a rounding-noise margin (grid units).

    A point or segment meets the interior iff it meets this core; points and
    segments on the boundary, up to float noise, do not.
    """
    return shapely.buffer(poly, -_NOISE, join_style="mitre")


def _segments_cross_interior(core: shapely.Polygon, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(m,) bool: does segment a[k]-b[k] meet the polygon's interior."""
    return shapely.intersects(shapely.linestrings(np.stack([a, b], axis=1)), core)


_STEPS = ((1, 0), (0, 1))
"""Grid steps of one finger (and their opposites): axis steps only.

Diagonal steps would follow 45-degree edges more closely, but a diagonal step
beside a convex corner cuts through it, and dropping the end points of such
steps costs more accuracy than the staircase along a 45-degree edge does.
"""

_ONE_FINGER = ndimage.generate_binary_structure(4, 1)
"""4D connectivity: one finger makes one axis step."""


def _free_grid(core: shapely.Polygon, nx: int, ny: int) -> tuple[np.ndarray, int]:
    """Grid points outside the interior, minus those with a step crossing it.

    Every step between two kept points is then a segment in free space.
    """
    gx, gy = np.meshgrid(np.arange(nx, dtype=np.float64), np.arange(ny, dtype=np.float64), indexing="ij")
    free = ~shapely.contains_xy(core, gx, gy)
    dropped = 0
    for di, dj in _STEPS:
        a = np.argwhere(free)
        b = a + (di, dj)
        inside = (b[:, 0] >= 0) & (b[:, 0] < nx) & (b[:, 1] >= 0) & (b[:, 1] < ny)
        a, b = a[inside], b[inside]
        both = free[b[:, 0], b[:, 1]]
        a, b = a[both], b[both]
        if len(a) == 0:
            continue
        bad = _segments_cross_interior(core, a.astype(np.float64), b.astype(np.float64))
        for p in np.concatenate([a[bad], b[bad]]):
            if free[p[0], p[1]]:
                free[p[0], p[1]] = False
                dropped += 1
    return free, dropped


def _grid_point(core: shapely.Polygon, free: np.ndarray, p: np.ndarray) -> tuple[int, int]:
    """The grid point a boundary point starts from: itself, or the nearest free
    grid point joined to it by a free segment."""
    r = np.round(p)
    nx, ny = free.shape
    if np.allclose(r, p, atol=_EXACT * max(1.0, float(np.abs(p).max()))):
        i, j = int(r[0]), int(r[1])
        if 0 <= i < nx and 0 <= j < ny and free[i, j]:
            return i, j
    cand = np.argwhere(free)
    order = np.argsort(np.hypot(cand[:, 0] - p[0], cand[:, 1] - p[1]))[:64]
    cand = cand[order]
    ok = ~_segments_cross_interior(core, np.repeat(p[None, :], len(cand), axis=0), cand.astype(np.float64))
    if not ok.any():
        raise ValueError(f"no free grid point is visible from the grasp point {p.tolist()}; refine the grid")
    i, j = cand[int(np.argmax(ok))]
    return int(i), int(j)


def _lowest_escaping(levels: np.ndarray, escapes: Callable[[Any], bool]) -> Any:
    """Smallest of the sorted ``levels`` at which ``escapes`` holds (it is monotone)."""
    lo_i, hi_i = 0, len(levels) - 1
    if not escapes(levels[hi_i]):
        raise RuntimeError("the grid never reaches an escape: the grid box is too small")
    while lo_i < hi_i:
        mid = (lo_i + hi_i) // 2
        if escapes(levels[mid]):
            hi_i = mid
        else:
            lo_i = mid + 1
    return levels[lo_i]


class _FreeGrid:
    """The 4D occupancy grid of one polygon and its sub-level labelling."""

    def __init__(
        self,
        vertices: Sequence[Sequence[float]],
        h: float,
        margin: int = 2,
        holes: Sequence[Sequence[Sequence[float]]] = (),
    ):
        v = _ring(vertices)
        self.h = h
        self.lo = np.floor(v.min(axis=0) / h) * h - margin * h
        hi = np.ceil(v.max(axis=0) / h) * h + margin * h
        nx, ny = (np.round((hi - self.lo) / h).astype(int) + 1).tolist()
        rings = [v] + [_ring(hole) for hole in holes]
        aligned = all(is_grid_aligned(r, h) for r in rings)
        local = [(r - self.lo) / h for r in rings]
        if aligned:
            # The vertices are grid points; remove the rounding noise of the division.
            local = [np.round(r) for r in local]
        # Holes are free space: a finger in a hole stays there, and fingers meeting in it escape.
        self.core = _core(shapely.Polygon(local[0], local[1:]))
        self.free, self.dropped = _free_grid(self.core, nx, ny)
        self.shape = (nx, ny)
        self.aligned = aligned and self.dropped == 0
        self.bound = (ALIGNED_BOUND if self.aligned else GENERAL_BOUND) * h
        di = np.arange(nx)[:, None] - np.arange(nx)[None, :]
        dj = np.arange(ny)[:, None] - np.arange(ny)[None, :]
        dtype = np.int16 if 2 * max(nx, ny) ** 2 < np.iinfo(np.int16).max else np.int32
        self.dist2 = (di[:, None, :, None] ** 2 + dj[None, :, None, :] ** 2).astype(dtype)
        self.free4 = self.free[:, :, None, None] & self.free[None, None, :, :]
        self.diag = np.argwhere(self.free)
        sq = np.unique(np.arange(nx)[:, None] ** 2 + np.arange(ny)[None, :] ** 2)
        self.levels = sq

    def config(self, p1: Sequence[float], p2: Sequence[float]) -> tuple[int, int, int, int]:
        """Grid configuration a grasp starts from (or is recognised at)."""
        a = _grid_point(self.core, self.free, (np.asarray(p1, float) - self.lo) / self.h)
        b = _grid_point(self.core, self.free, (np.asarray(p2, float) - self.lo) / self.h)
        return (a[0], a[1], b[0], b[1])

    def labels(self, k2: int) -> np.ndarray:
        """Components of the grid sub-level set {|p1 - p2|^2 <= k2 h^2}."""
        labels, _ = ndimage.label(self.free4 & (self.dist2 <= k2), structure=_ONE_FINGER)
        return labels

    def diagonal_labels(self, labels: np.ndarray) -> np.ndarray:
        d = self.diag
        return labels[d[:, 0], d[:, 1], d[:, 0], d[:, 1]]

    def bottleneck(self, start: tuple, targets: Sequence[tuple]) -> tuple[int, np.ndarray]:
        """Smallest squared level joining start to the diagonal or a target, and its labels."""
        start2 = (start[0] - start[2]) ** 2 + (start[1] - start[3]) ** 2
        found: dict[int, np.ndarray] = {}

        def joins(k2) -> bool:
            lab = self.labels(int(k2))
            found[int(k2)] = lab
            s = lab[start]
            hit = np.any(self.diagonal_labels(lab) == s) or any(lab[t] == s for t in targets)
            return bool(s) and bool(hit)

        k2 = int(_lowest_escaping(self.levels[self.levels >= start2], joins))
        return k2, found[k2]


def free_space_escape(
    vertices: Sequence[Sequence[float]],
    p1: Sequence[float],
    p2: Sequence[float],
    h: float,
    holes: Sequence[Sequence[Sequence[float]]] = (),
) -> FreeSpaceResult:
    """Escape opening of the grasp (p1, p2) by the 4D free-space grid.

    Parameters
    ----------
    vertices : (n, 2) float
        The polygon's outer ring, either orientation.
    p1, p2 : (2,) float
        Finger points on the boundary (of the outer ring or of a hole).
    h : float
        Grid step in object units. Cost grows as ``(extent / h) ** 4``.
    holes : sequence of (m, 2) float, optional
        The object's holes, free space like the outside. With both fingers in one hole
        the escape is their meeting inside it (thesis Fig. 2.19a); a finger in a hole
        and one outside never meet, which raises ``RuntimeError``.

    Returns
    -------
    FreeSpaceResult
    """
    grid = _FreeGrid(vertices, h, holes=holes)
    k2, _ = grid.bottleneck(grid.config(p1, p2), ())
    value = max(float(np.sqrt(k2)) * h, float(np.hypot(*(np.asarray(p1, float) - np.asarray(p2, float)))))
    return FreeSpaceResult(value, h, grid.aligned, grid.bound, grid.shape, grid.dropped)


def free_space_punctures(
    vertices: Sequence[Sequence[float]],
    p1: Sequence[float],
    p2: Sequence[float],
    h: float,
    others: Sequence[Sequence[tuple[Sequence[float], Sequence[float]]]],
) -> tuple[list[float], float]:
    """Puncture openings of a grasp's caging sets, initial to maximal, by the 4D grid.

    From the definition (thesis Section 2.3): the first puncture is the
    smallest opening at which a path from the grasp reaches an escape or
    another immobilizing grasp; each next one the smallest opening at which
    the grasps reached so far reach the escape or a grasp not yet reached;
    the last is sigma_esc.

    Parameters
    ----------
    vertices : (n, 2) float
    p1, p2 : (2,) float
        The grasp (an immobilizing grasp).
    h : float
        Grid step.
    others : list of list of (p1, p2)
        The other immobilizing grasps, each as the placements that make it
        up (both finger orders, every end of a plateau). The grasp's own
        plateau must not be among them.

    Returns
    -------
    levels : list of float
        Each within the free-space reference's bound of the exact value (the
        grid levels are upper bounds when every level is well separated).
    bound : float
    """
    grid = _FreeGrid(vertices, h)
    start = grid.config(p1, p2)
    pending = [[grid.config(a, b) for a, b in grasp] for grasp in others]
    levels: list[float] = []
    while True:
        targets = [c for grasp in pending for c in grasp]
        k2, lab = grid.bottleneck(start, targets)
        levels.append(float(np.sqrt(k2)) * h)
        s = lab[start]
        if np.any(grid.diagonal_labels(lab) == s):
            return levels, grid.bound
        pending = [grasp for grasp in pending if not any(lab[c] == s for c in grasp)]


_MEMO: dict[tuple, object] = {}


def memoised(func, vertices: Sequence[Sequence[float]], p1: Sequence[float], p2: Sequence[float], step: float):
    """``func(vertices, p1, p2, step)``, computed once per test session.

    Several tests ask the reference about the same grasp; the 4D labelling is
    the expensive part of the suite.
    """
    key = (func.__name__, np.asarray(vertices, float).tobytes(), tuple(map(float, p1)), tuple(map(float, p2)))
    key += (float(step),)
    if key not in _MEMO:
        _MEMO[key] = func(vertices, p1, p2, step)
    return _MEMO[key]


def _arc(v: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    e = np.roll(v, -1, axis=0) - v
    lengths = np.hypot(e[:, 0], e[:, 1])
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    return starts, lengths, float(lengths.sum())


class _CcwRing:
    """A polygon's ring counter-clockwise, with arc lengths and the point at arc length ``s``."""

    def __init__(self, vertices: Sequence[Sequence[float]]):
        v = _ring(vertices)
        if shapely.Polygon(v).exterior.is_ccw is False:
            v = v[::-1]
        self.v, self.n = v, len(v)
        self.shape = shapely.Polygon(v)
        self.scale = float(np.ptp(v, axis=0).max())
        self.starts, self.lengths, self.perimeter = _arc(v)

    def at(self, s: float) -> np.ndarray:
        s = float(np.mod(s, self.perimeter))
        i = min(int(np.searchsorted(self.starts, s, side="right")) - 1, self.n - 1)
        return self.v[i] + (s - self.starts[i]) / self.lengths[i] * (self.v[(i + 1) % self.n] - self.v[i])


def _boundary_samples(v: np.ndarray, ds: float, extra: Sequence[np.ndarray] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Arc-length samples containing every vertex and the ``extra`` boundary
    points, spacing at most ds."""
    starts, lengths, _ = _arc(v)
    s, pts = [], []
    for i, (s0, ln) in enumerate(zip(starts, lengths)):
        k = max(1, int(np.ceil(ln / ds)))
        t = np.arange(k) / k
        a, b = v[i], v[(i + 1) % len(v)]
        for p in extra:
            # The extra point's own parameter on this edge, if it lies inside it.
            tp = float(np.dot(p - a, b - a) / ln**2)
            if 0.0 < tp < 1.0 and np.hypot(*(a + tp * (b - a) - p)) <= _EXACT * ln:
                t = np.unique(np.append(t, tp))
        s.append(s0 + t * ln)
        pts.append(a[None, :] + t[:, None] * (b - a)[None, :])
    return np.concatenate(s), np.concatenate(pts)


def contact_space_escape(
    vertices: Sequence[Sequence[float]],
    p1: Sequence[float],
    p2: Sequence[float],
    ds: float,
) -> float:
    """Bottleneck from (p1, p2) to the diagonal within contact space only.

    Both fingers stay on the boundary (no tunnel curves). The torus U is
    sampled with spacing at most ``ds`` (every vertex and both grasp points are
    samples, so each grid step stays inside one contact-space rectangle, where
    d is convex); the
    value is an upper bound of the contact-space bottleneck and exceeds it by
    at most ``2 ds`` (d is 1-Lipschitz in each finger's arc length).

    Parameters
    ----------
    vertices : (n, 2) float
    p1, p2 : (2,) float
        Finger points on the boundary.
    ds : float
        Arc-length spacing.

    Returns
    -------
    float
    """
    v = _ring(vertices)
    if shapely.Polygon(v).exterior.is_ccw is False:
        v = v[::-1]
    q1, q2 = np.asarray(p1, float), np.asarray(p2, float)
    s, pts = _boundary_samples(v, ds, (q1, q2))
    n = len(s)
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    i0 = int(np.argmin(np.hypot(*(pts - q1).T)))
    j0 = int(np.argmin(np.hypot(*(pts - q2).T)))
    scale = float(np.ptp(v, axis=0).max())
    # The sampled start must be exactly the grasp, or the bound is void.
    if max(np.hypot(*(pts[i0] - q1)), np.hypot(*(pts[j0] - q2))) > _EXACT * scale:
        raise ValueError("grasp points must lie on the boundary")
    idx = np.arange(n * n).reshape(n, n)
    seam_a = np.concatenate([idx[-1, :], idx[:, -1]])
    seam_b = np.concatenate([idx[0, :], idx[:, 0]])

    def escapes(c: float) -> bool:
        mask = d <= c
        labels, m = ndimage.label(mask)
        both = mask.ravel()[seam_a] & mask.ravel()[seam_b]
        la, lb = labels.ravel()[seam_a][both], labels.ravel()[seam_b][both]
        graph = coo_matrix((np.ones(len(la)), (la, lb)), shape=(m + 1, m + 1))
        _, comp = connected_components(graph, directed=False)
        start = labels[i0, j0]
        diag_labels = labels[np.arange(n), np.arange(n)]
        return bool(start) and bool(np.any(comp[diag_labels] == comp[start]))

    return float(_lowest_escaping(np.unique(d[d >= d[i0, j0]]), lambda c: escapes(float(c))))


_AXES = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]
_FAN = [(math.cos(a), math.sin(a)) for a in np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)]
_PROBES = [(frac, _AXES) for frac in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2)] + [(frac, _FAN) for frac in (0.1, 0.3, 0.9)]
"""Moves of the two fingers probed around a candidate, as (fraction of each finger's room, directions
in contact space): close in, a ladder of distances, since a basin can be tiny (a foot just off a
vertex); farther out, a fan of joint moves, since a descent may need both fingers to move in a
narrow ratio (d convex on a rectangle whose minimum lies far along a diagonal)."""


def immobilizing_by_definition(
    vertices: Sequence[Sequence[float]], rel: float = 1e-9
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Squeezing immobilizing grasps of a polygon without parallel edges, by brute force.

    Candidates are all pairs of vertices and all vertex / perpendicular-foot
    pairs (the only isolated critical points of d, thesis Lemma 2.4.1). A
    candidate is kept when sampled nearby placements of both fingers
    (:data:`_PROBES`: directions of contact space at distances that stay on the edges
    touching each finger, so inside the contact-space rectangles around the
    candidate, where d is convex) are never closer, and when each finger's
    straight move toward the other enters the polygon. Without parallel edges
    such a minimum is strict (d is strictly convex along an edge at a foot).
    Degenerate (parallel-edge) minima are not handled: do not use this on
    polygons with parallel edges.

    Parameters
    ----------
    vertices : (n, 2) float
    rel : float
        Tolerance relative to the polygon's size.

    Returns
    -------
    list of ((2,) float, (2,) float)
        Each grasp once, as an unordered pair of finger points.
    """
    ring = _CcwRing(vertices)
    v, n, shape, at, scale = ring.v, ring.n, ring.shape, ring.at, ring.scale
    starts, lengths = ring.starts, ring.lengths
    tol = rel * scale

    def room(s: float, vertex: int | None) -> float:
        if vertex is not None:
            return float(min(lengths[vertex], lengths[vertex - 1]))
        i = min(int(np.searchsorted(starts, s, side="right")) - 1, n - 1)
        return float(min(s - starts[i], starts[i] + lengths[i] - s))

    cands: list[tuple[float, int | None, float, int | None]] = []
    for i in range(n):
        for j in range(i + 1, n):
            cands.append((starts[i], i, starts[j], j))
        for e in range(n):
            a, b = v[e], v[(e + 1) % n]
            t = float(np.dot(v[i] - a, b - a) / lengths[e] ** 2)
            if 0.0 < t < 1.0 and min(t, 1 - t) * lengths[e] > tol:
                cands.append((starts[i], i, starts[e] + t * lengths[e], None))
    found = []
    for s1, vi, s2, vj in cands:
        p1, p2 = at(s1), at(s2)
        d0 = float(np.hypot(*(p1 - p2)))
        if d0 <= tol:
            continue
        r1, r2 = room(s1, vi), room(s2, vj)
        ok = True
        for frac, directions in _PROBES:
            for a, b in directions:
                d = float(np.hypot(*(at(s1 + a * frac * r1) - at(s2 + b * frac * r2))))
                if d < d0 - tol:
                    ok = False
        if not ok:
            continue
        u = (p2 - p1) / d0
        step = min(1e-4 * scale, 1e-3 * d0)
        if shapely.contains_xy(shape, *(p1 + step * u)) and shapely.contains_xy(shape, *(p2 - step * u)):
            found.append((p1, p2))
    return found


@dataclass(frozen=True)
class PlacementReference:
    """The grid bottleneck B(P) of a placement anywhere in free space.

    Attributes
    ----------
    value : float
        Upper bound of B(P) (the grid path and the free segments joining the
        fingers to their grid points are a real path in F x F).
    opening : float
        |P|.
    bound : float
        ``value - B(P)`` lies in ``[0, bound]`` (the estimate of the module notes).
    caged : bool or None
        True when ``value - bound > |P|`` (then B(P) > |P| for certain), False
        when ``value == |P|`` up to float noise (B(P) = |P|), None otherwise.
    joins : list of bool
        For each placement of ``grasps``: whether it lies in the grid
        component of P at the grid level ``|P| + bound`` (only asked when that
        level is below ``value``, where the component has not escaped; else
        None).
    """

    value: float
    opening: float
    bound: float
    caged: bool | None
    joins: list[bool | None]


_GRIDS: dict[tuple, _FreeGrid] = {}


def _grid_for(
    vertices: Sequence[Sequence[float]], h: float, margin: int, holes: Sequence[Sequence[Sequence[float]]] = ()
) -> _FreeGrid:
    key = (
        np.asarray(vertices, float).tobytes(),
        tuple(np.asarray(r, float).tobytes() for r in holes),
        float(h),
        int(margin),
    )
    if key not in _GRIDS:
        _GRIDS.clear()
        _GRIDS[key] = _FreeGrid(vertices, h, margin, holes=holes)
    return _GRIDS[key]


def free_space_placement(
    vertices: Sequence[Sequence[float]],
    p1: Sequence[float],
    p2: Sequence[float],
    h: float,
    grasps: Sequence[tuple[Sequence[float], Sequence[float]]] = (),
    margin: int = 4,
    holes: Sequence[Sequence[Sequence[float]]] = (),
) -> PlacementReference:
    """B(P) of two point fingers anywhere outside the polygon, by the 4D grid.

    From the definition: the smallest c such that a path in F x F from P to
    coincident fingers keeps the opening at most c. The fingers are joined to
    the grid by free segments, finger 1 first (its segment ends at grid point
    g1 while finger 2 waits at p2, then finger 2 moves to g2); the opening on
    these segments is at most ``max(|P|, |g1 - p2|, |g1 - g2|)`` (convexity),
    which is added to the grid bottleneck so that ``value`` stays an upper bound.

    Parameters
    ----------
    vertices : (n, 2) float
    p1, p2 : (2,) float
        Finger points in free space, inside the grid box (the polygon's
        bounding box grown by ``margin`` steps).
    h : float
        Grid step.
    grasps : list of (p1, p2)
        Boundary placements whose membership in P's component at the level
        ``|P| + bound`` is reported in ``joins``.
    margin : int
        Grid steps of free space around the bounding box.
    holes : sequence of (m, 2) float, optional
        The object's holes, free space (fingers in one hole escape by meeting in it).

    Returns
    -------
    PlacementReference
    """
    grid = _grid_for(vertices, h, margin, holes)
    a, b = np.asarray(p1, float), np.asarray(p2, float)
    start = grid.config(a, b)
    g1 = grid.lo + h * np.array(start[:2], float)
    g2 = grid.lo + h * np.array(start[2:], float)
    opening = float(np.hypot(*(a - b)))
    join = max(opening, float(np.hypot(*(g1 - b))), float(np.hypot(*(g1 - g2))))
    k2, _ = grid.bottleneck(start, ())
    value = max(float(np.sqrt(k2)) * h, join)
    bound = grid.bound
    if value - bound > opening + _EXACT * max(1.0, value):
        caged: bool | None = True
    elif value <= opening + _EXACT * max(1.0, value):
        caged = False
    else:
        caged = None
    joins: list[bool | None] = []
    level2 = int(np.floor(((opening + bound) / h) ** 2))
    lab = grid.labels(level2) if grasps and level2 < k2 else None
    for q1, q2 in grasps:
        if lab is None:
            joins.append(None)
            continue
        c = grid.config(q1, q2)
        joins.append(bool(lab[start]) and bool(lab[start] == lab[c]))
    return PlacementReference(value, opening, bound, caged, joins)


@dataclass(frozen=True)
class DiscReference:
    """The grid bottleneck of two disc fingers (centres at distance >= r from B).

    Attributes
    ----------
    value : float
        Upper bound of B(P): a grid path of free centres (each step a segment
        whose distance to B is at least r) to a configuration with centre
        distance at most 2 r (touching discs: the escape band).
    opening : float
    bound : float
        ``value - B(P)`` lies in ``[0, bound]`` (estimate, as for points).
    caged : bool or None
        As :class:`PlacementReference`.
    """

    value: float
    opening: float
    bound: float
    caged: bool | None


class _DiscGrid(_FreeGrid):
    """The 4D grid of disc centres: a centre is free iff its distance to B is at least r.

    Only the construction differs from :class:`_FreeGrid`; the distance to B
    is computed exactly by shapely (no polygonal approximation of the grown
    object), on the grid's local coordinates (grid units).
    """

    def __init__(self, vertices: Sequence[Sequence[float]], r: float, h: float, margin: int):
        v = _ring(vertices)
        self.h = h
        pad = int(np.ceil(r / h)) + margin
        self.lo = np.floor(v.min(axis=0) / h) * h - pad * h
        hi = np.ceil(v.max(axis=0) / h) * h + pad * h
        nx, ny = (np.round((hi - self.lo) / h).astype(int) + 1).tolist()
        self.body = shapely.Polygon((v - self.lo) / h)
        self.rr = r / h
        gx, gy = np.meshgrid(np.arange(nx, dtype=np.float64), np.arange(ny, dtype=np.float64), indexing="ij")
        free = shapely.distance(shapely.points(gx, gy), self.body) >= self.rr - _NOISE
        dropped = 0
        for di, dj in _STEPS:
            a = np.argwhere(free)
            b = a + (di, dj)
            inside = (b[:, 0] < nx) & (b[:, 1] < ny)
            a, b = a[inside], b[inside]
            both = free[b[:, 0], b[:, 1]]
            a, b = a[both], b[both]
            if len(a) == 0:
                continue
            bad = ~self._segment_free(a.astype(np.float64), b.astype(np.float64))
            for p in np.concatenate([a[bad], b[bad]]):
                if free[p[0], p[1]]:
                    free[p[0], p[1]] = False
                    dropped += 1
        self.free, self.dropped = free, dropped
        self.shape = (nx, ny)
        self.aligned = False
        self.bound = GENERAL_BOUND * h
        di = np.arange(nx)[:, None] - np.arange(nx)[None, :]
        dj = np.arange(ny)[:, None] - np.arange(ny)[None, :]
        dtype = np.int16 if 2 * max(nx, ny) ** 2 < np.iinfo(np.int16).max else np.int32
        self.dist2 = (di[:, None, :, None] ** 2 + dj[None, :, None, :] ** 2).astype(dtype)
        self.free4 = self.free[:, :, None, None] & self.free[None, None, :, :]
        band2 = (2.0 * self.rr) ** 2
        self.band = self.free4 & (self.dist2 <= band2 + _EXACT * max(1.0, band2))
        self.levels = np.unique(np.arange(nx)[:, None] ** 2 + np.arange(ny)[None, :] ** 2)

    def _segment_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(m,) bool: segment a[k]-b[k] keeps distance at least r from B (grid units)."""
        return shapely.distance(shapely.linestrings(np.stack([a, b], axis=1)), self.body) >= self.rr - _NOISE

    def centre(self, p: np.ndarray) -> tuple[int, int]:
        """The nearest free grid point joined to the centre ``p`` (grid units) by a free segment."""
        cand = np.argwhere(self.free)
        order = np.argsort(np.hypot(cand[:, 0] - p[0], cand[:, 1] - p[1]))[:64]
        cand = cand[order]
        ok = self._segment_free(np.repeat(p[None, :], len(cand), axis=0), cand.astype(np.float64))
        if not ok.any():
            raise ValueError(f"no free grid point is visible from the centre {p.tolist()}; refine the grid")
        i, j = cand[int(np.argmax(ok))]
        return int(i), int(j)

    def band_bottleneck(self, start: tuple) -> int:
        """Smallest squared level at which start's component meets the band."""
        start2 = (start[0] - start[2]) ** 2 + (start[1] - start[3]) ** 2

        def joins(k2) -> bool:
            lab = self.labels(int(k2))
            s = lab[start]
            return bool(s) and bool(np.any(lab[self.band] == s))

        return int(_lowest_escaping(self.levels[self.levels >= start2], joins))


def disc_free_space(
    vertices: Sequence[Sequence[float]],
    r: float,
    c1: Sequence[float],
    c2: Sequence[float],
    h: float,
    margin: int = 3,
) -> DiscReference:
    """B(P) of two disc fingers of radius r with centres c1, c2, by the 4D grid.

    From the definition: the smallest c such that the centres can move, each
    staying at distance at least r from B, to centre distance at most 2 r
    with the centre distance never above c. Joining the centres to the grid
    is accounted for as in :func:`free_space_placement`.

    Parameters
    ----------
    vertices : (n, 2) float
        B's outer ring.
    r : float
    c1, c2 : (2,) float
        Disc centres (distance to B at least r).
    h : float
        Grid step.
    margin : int
        Grid steps of free space around B grown by r.

    Returns
    -------
    DiscReference
    """
    key = ("disc", np.asarray(vertices, float).tobytes(), float(r), float(h), int(margin))
    if key not in _GRIDS:
        _GRIDS.clear()
        _GRIDS[key] = _DiscGrid(vertices, r, h, margin)
    grid = _GRIDS[key]
    a, b = np.asarray(c1, float), np.asarray(c2, float)
    g1 = grid.centre((a - grid.lo) / h)
    g2 = grid.centre((b - grid.lo) / h)
    start = (g1[0], g1[1], g2[0], g2[1])
    w1, w2 = grid.lo + h * np.array(g1, float), grid.lo + h * np.array(g2, float)
    opening = float(np.hypot(*(a - b)))
    join = max(opening, float(np.hypot(*(w1 - b))), float(np.hypot(*(w1 - w2))))
    k2 = grid.band_bottleneck(start)
    value = max(float(np.sqrt(k2)) * h, join)
    if value - grid.bound > opening + _EXACT * max(1.0, value):
        caged: bool | None = True
    elif value <= opening + _EXACT * max(1.0, value):
        caged = False
    else:
        caged = None
    return DiscReference(value, opening, grid.bound, caged)
