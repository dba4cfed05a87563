"""Brute-force stretching escape openings, from the definitions, not from the graph.

Stretching (thesis Section 2.11): two point fingers outside the polygon keep
their distance at least sigma; the object escapes when the fingers can be
carried arbitrarily far from it. The escape opening of a grasp is the largest
sigma for which a path in F x F (both fingers outside the interior) from the
grasp to infinity keeps ``|p1 - p2| >= sigma`` throughout (a max-min
bottleneck).

The grid is the 4D occupancy grid of :mod:`.reference` (its free points, its
axis steps of one finger). The superlevel set ``{|p1 - p2|^2 >= k2 h^2}`` is
labelled with ``scipy.ndimage.label`` and ``k2`` is bisected.

Where infinity is
-----------------
The grid box is the polygon's bounding box grown by ``margin`` steps. A
configuration with one finger on the box's frame escapes at its own opening:
that finger moves straight out, perpendicular to its side of the frame, so the
distance to the other finger (inside the box) never falls, and once it is far
the other finger can go anywhere. Conversely every escape path reaches such a
configuration before either finger leaves the box. So the target set is "one
finger on the frame".

Error bounds
------------
Let ``h`` be the grid step and sigma* the exact escape opening. A grid path at
level ``c`` is a real path: each step is a free segment of one finger, along
which the distance to the other finger is convex, and with both end values at
least ``c`` its minimum is at least ``sqrt(c^2 - h^2 / 4)`` (the foot of the
perpendicular lies within ``h / 2`` of an end). The fingers are joined to
their grid points by free segments whose smallest opening is computed
exactly. Hence ``lower <= sigma*`` for every polygon (``lower`` below). The
other way, a continuous escape path is tracked by grid points as in the
squeezing reference, so ``sigma* <= upper + bound`` with the same bounds
(``2 sqrt 2 h`` for octilinear polygons on the grid, the thick-wall estimate
otherwise).

Examples
--------
A cup whose inner walls lean in: fingers in its bottom corners push apart at
opening 3; finger 2 slides up the right wall past the foot of finger 1, at
``6 / sqrt 5 = 2.683``, and leaves over the lip:

>>> cup = [(0, 0), (5, 0), (5, 3), (3, 3), (4, 1), (1, 1), (2, 3), (0, 3)]
>>> r = stretch_escape(cup, (1, 1), (4, 1), h=0.25)
>>> bool(r.lower <= 6 / 5 ** 0.5 <= r.upper + r.bound)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .reference import _ONE_FINGER, _boundary_samples, _CcwRing, _FreeGrid, _ring

__all__ = [
    "StretchReference",
    "stretch_escape",
    "stretch_punctures",
    "stretching_by_definition",
    "contact_superlevel_joined",
]


@dataclass(frozen=True)
class StretchReference:
    """The grid max-min bottleneck of one stretching grasp.

    Attributes
    ----------
    lower : float
        A certified lower bound of sigma* (the grid path is a real path).
    upper : float
        The grid level itself (``sigma* <= upper + bound``).
    bound : float
        Tracking error of the grid (see the module notes).
    aligned : bool
    grid_shape : tuple of int
    """

    lower: float
    upper: float
    bound: float
    aligned: bool
    grid_shape: tuple[int, int]


def _segment_point_distance(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> float:
    """Smallest distance from point q to segment a-b."""
    ab = b - a
    den = float(ab @ ab)
    t = 0.0 if den == 0.0 else min(1.0, max(0.0, float((q - a) @ ab) / den))
    return float(np.hypot(*(a + t * ab - q)))


class _StretchGrid:
    """The occupancy grid of :class:`._FreeGrid` with superlevel labelling and the frame as infinity."""

    def __init__(self, vertices: Sequence[Sequence[float]], h: float, margin: int):
        self.grid = g = _FreeGrid(vertices, h, margin=margin)
        nx, ny = g.shape
        frame = np.zeros((nx, ny), dtype=bool)
        frame[0, :] = frame[-1, :] = frame[:, 0] = frame[:, -1] = True
        frame &= g.free
        self.target = g.free4 & (frame[:, :, None, None] | frame[None, None, :, :])

    def labels(self, k2: int) -> np.ndarray:
        """Components of the grid superlevel set {|p1 - p2|^2 >= k2 h^2}."""
        labels, _ = ndimage.label(self.grid.free4 & (self.grid.dist2 >= k2), structure=_ONE_FINGER)
        return labels

    def start(self, p1: Sequence[float], p2: Sequence[float]) -> tuple[tuple[int, int, int, int], float]:
        """Grid configuration of a grasp and the smallest opening on the free segments joining it."""
        g = self.grid
        c = g.config(p1, p2)
        a, b = np.asarray(p1, float), np.asarray(p2, float)
        g1 = g.lo + g.h * np.array(c[:2], float)
        g2 = g.lo + g.h * np.array(c[2:], float)
        join = min(_segment_point_distance(a, g1, b), _segment_point_distance(b, g2, g1))
        return c, join

    def bottleneck(self, start: tuple, targets: Sequence[tuple]) -> tuple[int, np.ndarray]:
        """Largest squared level at which start joins the frame or a target, and its labels."""
        g = self.grid
        start2 = (start[0] - start[2]) ** 2 + (start[1] - start[3]) ** 2
        levels = g.levels[g.levels <= start2]
        found: dict[int, np.ndarray] = {}

        def joins(k2: int) -> bool:
            lab = self.labels(k2)
            found[k2] = lab
            s = lab[start]
            hit = np.any(lab[self.target] == s) or any(lab[t] == s for t in targets)
            return bool(s) and bool(hit)

        lo_i, hi_i = 0, len(levels) - 1
        if not joins(int(levels[lo_i])):
            raise RuntimeError("the grid never reaches the frame: the grid box is too small")
        while lo_i < hi_i:
            mid = (lo_i + hi_i + 1) // 2
            if joins(int(levels[mid])):
                lo_i = mid
            else:
                hi_i = mid - 1
        k2 = int(levels[lo_i])
        if k2 not in found:
            joins(k2)
        return k2, found[k2]

    def result(self, k2: int, join: float) -> tuple[float, float]:
        h = self.grid.h
        upper = min(join, math.sqrt(k2) * h)
        lower = min(join, math.sqrt(max(k2 - 0.25, 0.0)) * h)
        return lower, upper


def stretch_escape(
    vertices: Sequence[Sequence[float]], p1: Sequence[float], p2: Sequence[float], h: float, margin: int = 2
) -> StretchReference:
    """Stretching escape opening of the grasp (p1, p2) by the 4D free-space grid.

    Parameters
    ----------
    vertices : (n, 2) float
        The polygon's outer ring, either orientation.
    p1, p2 : (2,) float
        Finger points on the boundary.
    h : float
        Grid step.
    margin : int
        Grid steps of free space around the bounding box (the frame is infinity).

    Returns
    -------
    StretchReference
    """
    grid = _StretchGrid(vertices, h, margin)
    start, join = grid.start(p1, p2)
    k2, _ = grid.bottleneck(start, ())
    lower, upper = grid.result(k2, join)
    g = grid.grid
    return StretchReference(lower, upper, g.bound, g.aligned, g.shape)


def stretch_punctures(
    vertices: Sequence[Sequence[float]],
    p1: Sequence[float],
    p2: Sequence[float],
    h: float,
    others: Sequence[Sequence[tuple[Sequence[float], Sequence[float]]]],
    margin: int = 2,
) -> tuple[list[tuple[float, float]], float]:
    """Puncture openings of a stretching grasp's caging sets, initial to maximal, by the 4D grid.

    From the definition: the first puncture is the largest opening at which a
    path from the grasp keeping at least that opening reaches infinity or
    another stretching immobilizing grasp; each next one the largest at which
    the grasps reached so far reach infinity or a grasp not yet reached; the
    last is the escape opening.

    Parameters
    ----------
    others : list of list of (p1, p2)
        The other stretching immobilizing grasps, each as its placements (both
        finger orders).

    Returns
    -------
    levels : list of (lower, upper)
        Each level's certified lower bound and grid level.
    bound : float
    """
    grid = _StretchGrid(vertices, h, margin)
    start, join = grid.start(p1, p2)
    pending = [[grid.grid.config(a, b) for a, b in grasp] for grasp in others]
    levels: list[tuple[float, float]] = []
    while True:
        targets = [c for grasp in pending for c in grasp]
        k2, lab = grid.bottleneck(start, targets)
        levels.append(grid.result(k2, join))
        s = lab[start]
        if np.any(lab[grid.target] == s):
            return levels, grid.grid.bound
        pending = [grasp for grasp in pending if not any(lab[c] == s for c in grasp)]


def stretching_by_definition(
    vertices: Sequence[Sequence[float]], rel: float = 1e-9
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Stretching immobilizing grasps by brute force over vertex pairs.

    A local maximum of d with a finger inside an edge is impossible (d is
    convex along an edge), so candidates are vertex pairs. A pair is kept
    when sampled nearby placements of the two fingers along their edges
    (a ladder of small distances, a fan of directions: d is convex on the
    rectangles around the pair, so first order decides) are never farther apart,
    and when each finger's straight move away from the other enters the
    polygon.

    Returns
    -------
    list of ((2,) float, (2,) float)
        Each grasp once, as an unordered pair of finger points.
    """
    ring = _CcwRing(vertices)
    v, n, shape, at, scale = ring.v, ring.n, ring.shape, ring.at, ring.scale
    starts, lengths = ring.starts, ring.lengths
    tol = rel * scale

    fan = [(math.cos(a), math.sin(a)) for a in np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)]
    found = []
    for i in range(n):
        for j in range(i + 1, n):
            p1, p2 = v[i], v[j]
            d0 = float(np.hypot(*(p1 - p2)))
            if d0 <= tol:
                continue
            r1 = float(min(lengths[i], lengths[i - 1]))
            r2 = float(min(lengths[j], lengths[j - 1]))
            ok = True
            for frac in (1e-6, 1e-5, 1e-4, 1e-3):
                for a, b in fan:
                    d = float(np.hypot(*(at(starts[i] + a * frac * r1) - at(starts[j] + b * frac * r2))))
                    if d > d0 + tol:
                        ok = False
                        break
                if not ok:
                    break
            if not ok:
                continue
            u = (p2 - p1) / d0
            step = min(1e-4 * scale, 1e-3 * d0)
            if shapely.contains_xy(shape, *(p1 - step * u)) and shapely.contains_xy(shape, *(p2 + step * u)):
                found.append((p1, p2))
    return found


def contact_superlevel_joined(
    vertices: Sequence[Sequence[float]],
    a: tuple[Sequence[float], Sequence[float]],
    b: tuple[Sequence[float], Sequence[float]],
    c: float,
    ds: float,
) -> bool:
    """Whether two contact placements lie in one component of ``{d >= c}`` on contact space, by sampling.

    Both fingers stay on the boundary (the torus U, no free-space moves). The
    boundary is sampled with spacing at most ``ds`` (every vertex and the four
    given points are samples) and the sampled superlevel set is labelled on
    the torus. ``d`` changes by at most ``ds`` per sample step of one finger,
    so a continuous path at level ``c + 2 ds`` is tracked by samples at level
    ``c``: a False answer at ``c`` proves the two are apart in U at
    ``c + 2 ds``.

    Parameters
    ----------
    a, b : ((2,) float, (2,) float)
        Finger points of the two placements (on the boundary).
    c : float
    ds : float

    Returns
    -------
    bool
    """
    v = _ring(vertices)
    if shapely.Polygon(v).exterior.is_ccw is False:
        v = v[::-1]
    pts_in = [np.asarray(p, float) for p in (*a, *b)]
    _, pts = _boundary_samples(v, ds, pts_in)
    m = len(pts)
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    idx = [int(np.argmin(np.hypot(*(pts - p).T))) for p in pts_in]
    scale = float(np.ptp(v, axis=0).max())
    if max(float(np.hypot(*(pts[k] - p))) for k, p in zip(idx, pts_in)) > 1e-9 * scale:
        raise ValueError("placements must lie on the boundary")
    mask = d >= c
    labels, count = ndimage.label(mask)
    flat = mask.ravel()
    grid = np.arange(m * m).reshape(m, m)
    seam_a = np.concatenate([grid[-1, :], grid[:, -1]])
    seam_b = np.concatenate([grid[0, :], grid[:, 0]])
    both = flat[seam_a] & flat[seam_b]
    la, lb = labels.ravel()[seam_a][both], labels.ravel()[seam_b][both]
    graph = coo_matrix((np.ones(len(la)), (la, lb)), shape=(count + 1, count + 1))
    _, comp = connected_components(graph, directed=False)
    sa, sb = labels[idx[0], idx[1]], labels[idx[2], idx[3]]
    return bool(sa) and bool(sb) and bool(comp[sa] == comp[sb])
