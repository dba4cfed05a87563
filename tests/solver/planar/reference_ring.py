"""Brute-force rotation openings for one finger in a hole and one outside, from the definitions.

Independent of ``solver.planar``: finger 1 moves on the free grid points of hole ``K``,
finger 2 on the free grid points outside the outer ring (the grid of :mod:`.reference`:
axis steps of one finger at a time, every step a segment in free space). The object can
turn round and round between the fingers at opening ``c`` when the component of the grasp
in ``{|p1 - p2| <= c}`` holds a loop along which the direction of ``p2 - p1`` winds, that
is, when a breadth-first search that carries the *lifted* angle of ``p2 - p1`` (summing the
angle each step turns) reaches some placement a second time with a lift that differs by a
multiple of 2 pi. ``c`` is bisected over the finitely many distances the grid realises.

The same search also reports the least level at which the lifted angle spans 2 pi over the
component (:attr:`RingReference.sweep`): the object can be turned through a full turn from
some placement to another, though maybe not brought back round; it is the weaker reading
of "turn a full 360 degrees" and is here to show where the two readings part.

Error bounds
------------
Let ``h`` be the grid step and sigma* the exact rotation opening. The fingers never meet,
and along a step one finger moves on a segment, so ``p2 - p1`` moves on a segment that
misses 0 and the angle it turns is the principal angle between its end directions: the
lifted angle of a grid path is the true one. A grid loop that winds is a real loop that
winds, with the opening never above its end values (convexity along a segment), so
``sigma* <= value`` whenever the grasp is joined to its grid placement by free segments
(checked; ``value`` also counts the openings on that joining path). Conversely, for an
octilinear polygon with vertices on the grid every continuous path is tracked by grid
points within ``sqrt 2 h`` of each finger; when the thinnest wall between the hole and the
outside is wider than ``2 sqrt 2 h`` the tracked ``p2 - p1`` never passes through 0 on the
segment to the true one, so a winding loop is tracked by a winding grid loop:
``value <= sigma* + 2 sqrt 2 h``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage
from scipy.sparse import coo_matrix

from .reference import (
    _NOISE,
    ALIGNED_BOUND,
    GENERAL_BOUND,
    _core,
    _free_grid,
    _grid_point,
    _ring,
    is_grid_aligned,
)

__all__ = ["RingReference", "free_space_rotation"]


@dataclass(frozen=True)
class RingReference:
    """The grid's rotation opening of one grasp.

    Attributes
    ----------
    value : float
        Least opening at which a winding loop joins the grasp (an upper bound of sigma*).
    sweep : float
        Least opening at which the lifted angle spans 2 pi over the grasp's component.
    h : float
    aligned : bool
        Every ring octilinear with vertices on the grid, and no grid point dropped.
    bound : float
        ``value - sigma*`` lies in ``[0, bound]``.
    sizes : tuple of int
        Grid points available to finger 1 (in the hole) and finger 2 (outside).
    pieces : tuple of int
        Connected pieces of finger 1's and of finger 2's grid points. More than one means
        the grid cannot resolve a narrow part of the hole or of the outside (a finger that
        starts there is stuck), which the error bound excludes.
    """

    value: float
    sweep: float
    h: float
    aligned: bool
    bound: float
    sizes: tuple[int, int]
    pieces: tuple[int, int]


def _principal(w0: np.ndarray, w1: np.ndarray) -> np.ndarray:
    return np.arctan2(w0[:, 0] * w1[:, 1] - w0[:, 1] * w1[:, 0], np.einsum("ij,ij->i", w0, w1))


class _RingGrid:
    def __init__(self, outer, holes, k: int, h: float, margin: int):
        v = _ring(outer)
        rings = [v] + [_ring(x) for x in holes]
        self.lo = np.floor(v.min(axis=0) / h) * h - margin * h
        hi = np.ceil(v.max(axis=0) / h) * h + margin * h
        nx, ny = (np.round((hi - self.lo) / h).astype(int) + 1).tolist()
        aligned = all(is_grid_aligned(r, h) for r in rings)
        local = [(r - self.lo) / h for r in rings]
        if aligned:
            local = [np.round(r) for r in local]
        self.core = _core(shapely.Polygon(local[0], local[1:]))
        free, dropped = _free_grid(self.core, nx, ny)
        self.free = free
        gx, gy = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
        in_hole = shapely.contains_xy(shapely.buffer(shapely.Polygon(local[1 + k]), _NOISE), gx, gy)
        inside_outer = shapely.contains_xy(shapely.buffer(shapely.Polygon(local[0]), -_NOISE), gx, gy)
        self.A = np.argwhere(free & in_hole)  # finger 1's points
        self.B = np.argwhere(free & ~inside_outer)  # finger 2's points
        self.h = h
        self.pieces = tuple(int(ndimage.label(mask)[1]) for mask in (free & in_hole, free & ~inside_outer))
        self.aligned = aligned and dropped == 0
        self.bound = (ALIGNED_BOUND if self.aligned else GENERAL_BOUND) * h
        self._index = {}
        for name, pts in (("A", self.A), ("B", self.B)):
            idx = -np.ones((nx, ny), dtype=np.int64)
            idx[pts[:, 0], pts[:, 1]] = np.arange(len(pts))
            self._index[name] = idx
        n1, n2 = len(self.A), len(self.B)
        self.n1, self.n2 = n1, n2
        diff = self.B[None, :, :] - self.A[:, None, :]
        self.d2 = (diff**2).sum(axis=2).ravel()  # node a * n2 + b
        src, dst = [], []
        for name, pts, idx in (("A", self.A, self._index["A"]), ("B", self.B, self._index["B"])):
            for step in ((1, 0), (0, 1)):
                nb = pts + step
                ok = (nb[:, 0] < nx) & (nb[:, 1] < ny)
                tgt = -np.ones(len(pts), dtype=np.int64)
                tgt[ok] = idx[nb[ok, 0], nb[ok, 1]]
                x = np.flatnonzero(tgt >= 0)
                y = tgt[x]
                if name == "A":
                    # finger 1 steps x -> y, finger 2 anywhere
                    s = (x[:, None] * n2 + np.arange(n2)[None, :]).ravel()
                    t = (y[:, None] * n2 + np.arange(n2)[None, :]).ravel()
                else:
                    s = (np.arange(n1)[:, None] * n2 + x[None, :]).ravel()
                    t = (np.arange(n1)[:, None] * n2 + y[None, :]).ravel()
                src.append(s)
                dst.append(t)
        self.src = np.concatenate(src)
        self.dst = np.concatenate(dst)
        w0 = self._w(self.src)
        w1 = self._w(self.dst)
        self.turn = _principal(w0.astype(float), w1.astype(float))

    def _w(self, nodes: np.ndarray) -> np.ndarray:
        a, b = np.divmod(nodes, self.n2)
        return self.B[b] - self.A[a]

    def search(self, start: int, k2: int) -> tuple[bool, float]:
        """Breadth-first search in the lifted space at level ``k2``: (a winding loop, lifted-angle span)."""
        ok = (self.d2[self.src] <= k2) & (self.d2[self.dst] <= k2)
        s, t, turn = self.src[ok], self.dst[ok], self.turn[ok]
        # Both directions of every step.
        s, t, turn = np.concatenate([s, t]), np.concatenate([t, s]), np.concatenate([turn, -turn])
        n = self.n1 * self.n2
        graph = coo_matrix((np.arange(s.size) + 1, (s, t)), shape=(n, n)).tocsr()
        edge_of = graph.data - 1
        lift = np.full(n, np.nan)
        lift[start] = 0.0
        frontier = np.array([start])
        while frontier.size:
            starts, stops = graph.indptr[frontier], graph.indptr[frontier + 1]
            counts = stops - starts
            pos = np.repeat(starts - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
            e = edge_of[pos]
            origin = np.repeat(frontier, counts)
            target = t[e]
            new_lift = lift[origin] + turn[e]
            seen = ~np.isnan(lift[target])
            if np.any(np.abs(new_lift[seen] - lift[target[seen]]) > math.pi):
                return True, math.inf
            fresh = ~seen
            target, new_lift = target[fresh], new_lift[fresh]
            order = np.unique(target, return_index=True)[1]
            target, new_lift = target[order], new_lift[order]
            lift[target] = new_lift
            frontier = target
        # A new placement reached twice in one round from different origins: check every edge.
        both = ~np.isnan(lift[s]) & ~np.isnan(lift[t])
        if np.any(np.abs(lift[s[both]] + turn[both] - lift[t[both]]) > math.pi):
            return True, math.inf
        span = float(np.nanmax(lift) - np.nanmin(lift))
        return False, span


def _lowest(levels: np.ndarray, holds) -> int:
    lo, hi = 0, len(levels) - 1
    if not holds(levels[hi]):
        raise RuntimeError("the grid never turns: the frame is too small")
    while lo < hi:
        mid = (lo + hi) // 2
        if holds(levels[mid]):
            hi = mid
        else:
            lo = mid + 1
    return int(levels[lo])


def free_space_rotation(
    outer: Sequence[Sequence[float]],
    holes: Sequence[Sequence[Sequence[float]]],
    k: int,
    p1: Sequence[float],
    p2: Sequence[float],
    h: float,
    margin: int = 2,
    sweep: bool = False,
) -> RingReference:
    """Rotation opening of the grasp (p1 on hole ``k``'s boundary, p2 on the outer ring) by the grid.

    Parameters
    ----------
    outer : (n, 2) float
    holes : sequence of (m, 2) float
    k : int
        The hole holding finger 1.
    p1, p2 : (2,) float
    h : float
        Grid step in object units.
    margin : int, optional
        Grid steps of frame around the outer ring (finger 2 needs room to go round).
    sweep : bool, optional
        Also bisect the level at which the lifted angle spans 2 pi (``nan`` otherwise).

    Returns
    -------
    RingReference
    """
    grid = _RingGrid(outer, holes, k, h, margin)
    q1 = (np.asarray(p1, float) - grid.lo) / h
    q2 = (np.asarray(p2, float) - grid.lo) / h
    g1 = _grid_point(grid.core, grid.free, q1)
    g2 = _grid_point(grid.core, grid.free, q2)
    a, b = grid._index["A"][g1], grid._index["B"][g2]
    if a < 0 or b < 0:
        raise ValueError("the grasp's grid points are not in the hole and outside the outer ring")
    start = int(a * grid.n2 + b)
    start2 = int(grid.d2[start])
    levels = np.unique(grid.d2[grid.d2 >= start2])
    winds = _lowest(levels, lambda k2: grid.search(start, int(k2))[0])
    sweeps = _lowest(levels, lambda k2: grid.search(start, int(k2))[1] >= 2 * math.pi - 1e-9) if sweep else math.nan
    # The path from the grasp to its grid placement: finger 1 first, then finger 2.
    joining = max(
        float(np.hypot(*(q1 - q2))),
        float(np.hypot(*(np.asarray(g1) - q2))),
    )
    return RingReference(
        value=max(math.sqrt(winds), joining) * h,
        sweep=max(math.sqrt(sweeps), joining) * h if sweep else math.nan,
        h=h,
        aligned=grid.aligned,
        bound=grid.bound,
        sizes=(grid.n1, grid.n2),
        pieces=(grid.pieces[0], grid.pieces[1]),
    )
