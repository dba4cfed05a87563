"""Which triads to cage with: pruning, ranking and greedy unions (Section 4.7, future work).

* :func:`spanning_triads` lists the ordered triads that survive pruning (edge
  normals positively spanning the plane; the others escape for every shape).
* :func:`rank_triads` samples ``H`` of every single surviving triad on a
  coarse grid and ranks them by the inscribed radius, then the volume.
* :func:`grow_union` starts from a triad and adds, one at a time, the
  neighbouring triad (one transition away) that improves ``H`` most, while it
  improves. ``H`` of a union is neither the union nor the intersection of its
  triads' regions (Remark 4.3.2), so every candidate union is re-sampled.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import LimitError
from ..tolerance import TOL
from .geometry import ConvexGeometry
from .shape_space import inscribed_ball, sample_h
from .triads import Triad, spans_plane, transitions
from .union import RobustUnion

__all__ = [
    "spanning_triads",
    "count_spanning_triads",
    "check_rankable",
    "UnionScore",
    "score_union",
    "rank_triads",
    "grow_union",
    "best_unions",
    "MAX_RANKED",
]

MAX_RANKED = 2000
"""Most single triads :func:`rank_triads` scores (each costs a coarse sampling of ``H``)."""


def spanning_triads(geom: ConvexGeometry) -> list[Triad]:
    """Ordered triads of distinct regions whose edge normals positively span the plane.

    Vectorised form of :func:`.triads.spans_plane` over all ``n**3`` triads:
    the three cyclic cross products of the normals share a strict sign.
    """
    n = geom.normals
    cross = n[:, None, 0] * n[None, :, 1] - n[:, None, 1] * n[None, :, 0]  # cross[i, j] = n_i x n_j
    c1 = cross[:, :, None]
    c2 = cross[None, :, :]
    c3 = cross.T[:, None, :]  # c3[i, j, k] = n_k x n_i
    tol = TOL.angle
    pos = (c1 > tol) & (c2 > tol) & (c3 > tol)
    neg = (c1 < -tol) & (c2 < -tol) & (c3 < -tol)
    return [tuple(int(x) for x in t) for t in np.argwhere(pos | neg)]  # type: ignore[misc]


def count_spanning_triads(geom: ConvexGeometry) -> int:
    """How many triads :func:`spanning_triads` lists, in O(n^2 log n) time and O(n) memory.

    ``n_i x n_j > tol`` for unit normals says that the turn from ``n_i`` to
    ``n_j`` lies in ``(a, pi - a)`` with ``a = asin(tol)``. A spanning triad is
    three normals in counter-clockwise order whose three turns all lie there;
    counted once from each of its three normals, and each such cyclic triple
    gives six ordered triads (the three rotations and their mirrors).
    """
    ang = np.sort(np.mod(np.arctan2(geom.normals[:, 1], geom.normals[:, 0]), 2 * np.pi))
    ext = np.concatenate([ang, ang + 2 * np.pi, ang + 4 * np.pi])
    a = float(np.arcsin(min(TOL.angle, 1.0)))
    total = 0
    for base in ang:
        lo_j = np.searchsorted(ext, base + a, side="right")
        hi_j = np.searchsorted(ext, base + np.pi - a, side="left")
        js = ext[lo_j:hi_j]
        lo = np.maximum(js + a, base + np.pi + a)
        hi = np.minimum(js + np.pi - a, base + 2 * np.pi - a)
        k = np.searchsorted(ext, hi, side="left") - np.searchsorted(ext, lo, side="right")
        total += int(np.clip(k, 0, None).sum())
    return 2 * total


def check_rankable(geom: ConvexGeometry) -> None:
    """Refuse ranking (``too_many_triads``) when more than :data:`MAX_RANKED` triads span.

    Cheap, so the service calls it when a job is submitted.
    """
    count = count_spanning_triads(geom)
    if count > MAX_RANKED:
        raise LimitError(
            "too_many_triads",
            f"ranking would score {count} triads (at most {MAX_RANKED}); give triads explicitly",
            {"triads": count, "limit": MAX_RANKED},
        )


@dataclass
class UnionScore:
    """How good a union's ``H`` is on a grid.

    Attributes
    ----------
    triads : list of Triad
    volume : float
    radius : float
        Inscribed-ball radius (checked, see :func:`.shape_space.inscribed_ball`).
    centre : (3,) float
    """

    triads: list[Triad]
    volume: float
    radius: float
    centre: np.ndarray

    @property
    def key(self) -> tuple[float, float]:
        return (self.radius, self.volume)

    def to_dict(self) -> dict:
        return {
            "triads": [list(t) for t in self.triads],
            "volume": self.volume,
            "ball_radius": self.radius,
            "ball_centre": None if not np.isfinite(self.centre).all() else self.centre.tolist(),
        }


def score_union(geom: ConvexGeometry, triads: list[Triad], resolution: int = 24) -> UnionScore:
    """Sample a union's ``H`` and score it.

    Scoring runs for every candidate union, so the search for ``H`` is cut to
    two refinement rounds of at most a quarter of the grid's samples, and
    the grid is not checked.
    """
    union = RobustUnion(geom, list(triads))
    grid = sample_h(union, resolution, coarse=max(resolution // 2, 8), check=False, rounds=2, budget=resolution**3 // 4)
    ball = inscribed_ball(union, grid, checks=200)
    return UnionScore(union.triads, grid.volume, ball.radius, ball.centre)


def rank_triads(geom: ConvexGeometry, resolution: int = 16, limit: int | None = None) -> list[UnionScore]:
    """Score every surviving single triad, best first.

    Parameters
    ----------
    resolution : int
        Grid samples per axis for each triad.
    limit : int, optional
        Keep only this many.
    """
    check_rankable(geom)
    triads = spanning_triads(geom)
    scores = [score_union(geom, [t], resolution) for t in triads]
    scores.sort(key=lambda sc: sc.key, reverse=True)
    return scores[:limit] if limit else scores


def grow_union(
    geom: ConvexGeometry, start: Triad, resolution: int = 24, max_triads: int = 8
) -> tuple[UnionScore, list[UnionScore]]:
    """Greedy union growth from ``start``.

    Returns
    -------
    best : UnionScore
    history : list of UnionScore
        The accepted unions, in order.
    """
    current = score_union(geom, [start], resolution)
    history = [current]
    while len(current.triads) < max_triads:
        members = set(current.triads)
        frontier = {
            t.target
            for tri in current.triads
            for t in transitions(tri, geom.n)
            if t.target not in members and spans_plane(geom, t.target)
        }
        if not frontier:
            break
        cands = [score_union(geom, [*current.triads, f], resolution) for f in sorted(frontier)]
        best = max(cands, key=lambda sc: sc.key)
        if best.key <= current.key:
            break
        current = best
        history.append(current)
    return current, history


def best_unions(
    geom: ConvexGeometry, top: int = 3, resolution: int = 16, max_triads: int = 8
) -> tuple[UnionScore, list[UnionScore]]:
    """Rank the single triads, then grow a union greedily from each of the ``top`` best.

    Returns
    -------
    best : UnionScore
        The best grown union.
    grown : list of UnionScore
        The union grown from each start, best first.
    """
    ranked = [sc for sc in rank_triads(geom, resolution) if sc.radius > 0 or sc.volume > 0][:top]
    if not ranked:
        ranked = rank_triads(geom, resolution, limit=1)
    grown = [grow_union(geom, sc.triads[0], resolution, max_triads)[0] for sc in ranked]
    grown.sort(key=lambda sc: sc.key, reverse=True)
    return grown[0], grown
