"""Finding the caging region ``H`` before it is gridded: seeds and refinement (Sections 4.3, 4.7).

A regular grid over the whole search range misses the thin parts of ``H``: on
a polygon with many short edges the regions are narrow, and ``H`` of a triad
is a sheet a few thousandths of the polygon's size thick (a regular 40-gon
with triad ``(0, 13, 26)``: about 0.01 thick, 0.25 wide, while a 24-sample
coarse grid over the search range steps 0.47). So the sampler also

* **seeds** the search with shapes likely to cage, each decided by the exact
  test: the request's own shapes, and per triad the *contact triangles* (the
  fingers on the three edges of the triad, at a quarter, half and three
  quarters of each edge) enlarged by small factors -- a hand just larger
  than one touching the three edges is where thin caging regions live;
* **refines around caging samples**: from known caging shapes it steps along
  random directions at doubling distances and keeps the caging shapes, round
  after round, until the box they span stops growing.

The fine grid then spans every caging shape found. All of it is sampling: a
part of ``H`` that no seed, step or grid sample lands in stays unseen, which is
why :func:`grid_coverage` checks the grid against independent caging shapes
and the result says when the grid missed some.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .union import CAGING, RobustUnion

__all__ = ["CONTACT_POINTS", "GROWTH", "contact_seeds", "refine", "grid_coverage", "Coverage"]

CONTACT_POINTS = (0.25, 0.5, 0.75)
"""Where on each edge of a triad a seed's finger touches (fractions of the edge)."""
GROWTH = (1e-4, 1e-3, 1e-2, 3e-2, 0.1)
"""Relative enlargements of a contact triangle tried as seeds."""
SEED_TRIADS = 64
"""Contact seeds come from at most this many triads of a union (evenly spread)."""


def contact_seeds(union: RobustUnion) -> np.ndarray:
    """Shapes of slightly enlarged contact triangles of the union's triads.

    Returns
    -------
    (m, 3) float
        ``(sigma1, sigma2, sigma3)``; not yet classified.
    """
    triads = [t for t in union.triads if t not in union.pruned]
    if not triads:
        return np.zeros((0, 3))
    pick = np.unique(np.linspace(0, len(triads) - 1, min(len(triads), SEED_TRIADS)).astype(int))
    v = union.geom.vertices
    n = union.geom.n
    t = np.asarray(CONTACT_POINTS)
    out = []
    for k in pick:
        # pts[c] : (len(t), 2), finger c's contact points along its edge.
        pts = [v[r] + t[:, None] * (v[(r + 1) % n] - v[r]) for r in triads[k]]
        i1, i2, i3 = (g.ravel() for g in np.meshgrid(*[np.arange(t.size)] * 3, indexing="ij"))
        a, b, c = pts[0][i1], pts[1][i2], pts[2][i3]
        sigma = np.column_stack(
            [np.linalg.norm(b - c, axis=1), np.linalg.norm(c - a, axis=1), np.linalg.norm(a - b, axis=1)]
        )
        out.append((sigma[None, :, :] * (1.0 + np.asarray(GROWTH))[:, None, None]).reshape(-1, 3))
    return np.vstack(out)


def refine(
    union: RobustUnion,
    caging: np.ndarray,
    bounds: np.ndarray,
    rounds: int = 8,
    budget: int = 8192,
    directions: int = 8,
    steps: int = 12,
    seed: int = 0,
) -> tuple[np.ndarray, int]:
    """Caging shapes found by stepping out from known ones.

    Each round steps from the known caging shapes that are extreme along an
    axis and from a random spread of the others, along ``directions``
    random unit directions, at distances halving from the range's size
    ``steps`` times (thin parts of ``H`` are crossed only by short steps),
    and keeps the caging shapes inside ``bounds``. It stops after
    ``rounds`` rounds, once ``budget`` shapes are classified, or when a
    round widens the box of caging shapes by less than 1 % of its size.

    Parameters
    ----------
    caging : (k, 3) float
        Shapes the exact test calls caging.
    bounds : (3, 2) float
        Where to look.

    Returns
    -------
    found : (K, 3) float
        ``caging`` and the caging shapes the steps found.
    classified : int
        Shapes classified.
    """
    rng = np.random.default_rng(seed)
    known = np.asarray(caging, dtype=float).reshape(-1, 3)
    if known.shape[0] == 0 or rounds <= 0:
        return known, 0
    size = float((bounds[:, 1] - bounds[:, 0]).max())
    ladder = size * 2.0 ** -np.arange(steps)
    per_point = directions * steps
    points = max(budget // (rounds * per_point), 8)
    classified = 0
    box = np.stack([known.min(axis=0), known.max(axis=0)])
    for _ in range(rounds):
        if classified >= budget:
            break
        # Extremes first (they push the box), then a spread of the rest.
        ext = np.concatenate([known.argmin(axis=0), known.argmax(axis=0)])
        rest = rng.choice(known.shape[0], size=min(points, known.shape[0]), replace=False)
        start = known[np.unique(np.concatenate([ext, rest]))]
        d = rng.normal(size=(start.shape[0], directions, 3))
        d /= np.linalg.norm(d, axis=2, keepdims=True)
        cand = (start[:, None, None, :] + ladder[None, None, :, None] * d[:, :, None, :]).reshape(-1, 3)
        cand = cand[((cand >= bounds[:, 0]) & (cand <= bounds[:, 1])).all(axis=1)]
        classified += cand.shape[0]
        new = cand[union.classify(cand).verdict == CAGING]
        known = np.vstack([known, new])
        grown = np.stack([known.min(axis=0), known.max(axis=0)])
        width = float((grown[1] - grown[0]).max())
        if np.abs(grown - box).max() <= 0.01 * width:
            break
        box = grown
    return known, classified


@dataclass
class Coverage:
    """How well a grid's caging samples account for caging shapes found independently.

    Attributes
    ----------
    checked : int
        Shapes inside the grid classified for the check.
    caging : int
        Of those, the caging ones.
    missed : int
        Caging ones in a grid cell none of whose eight corners is a caging
        sample: parts of ``H`` the grid does not show.
    """

    checked: int
    caging: int
    missed: int


def grid_coverage(
    union: RobustUnion,
    axes: np.ndarray,
    inside: np.ndarray,
    extra: np.ndarray,
    lattice: int = 32,
    band_samples: int = 20000,
    seed: int = 0,
) -> Coverage:
    """Check a grid against cell centres and other caging shapes.

    Parameters
    ----------
    axes : (3, g) float
        The grid's sample values.
    inside : (g, g, g) bool
        Caging samples.
    extra : (k, 3) float
        Caging shapes found otherwise (seeds, refinement); those inside the
        grid are checked too.
    lattice : int, optional
        At most this many cell centres per axis (every cell up to this
        resolution, an even spread beyond).
    band_samples : int, optional
        Random shapes in the cells within two cells of a caging sample.
    seed : int, optional

    Returns
    -------
    Coverage
    """
    g = axes.shape[1]
    cells = np.unique(np.linspace(0, g - 2, min(g - 1, lattice)).astype(int))
    centres = [0.5 * (axes[k, cells] + axes[k, cells + 1]) for k in range(3)]
    pts = np.stack(np.meshgrid(*centres, indexing="ij"), axis=-1).reshape(-1, 3)
    # And random shapes in the band of cells around the caging samples, where
    # slivers thinner than a cell stick out of the sampled H.
    rng = np.random.default_rng(seed)
    band = np.argwhere(
        ndimage.binary_dilation(inside, structure=np.ones((3, 3, 3), dtype=bool), iterations=2)[:-1, :-1, :-1]
    )
    if band.size:
        pick = band[rng.integers(band.shape[0], size=min(band_samples, 4 * band.shape[0]))]
        step0 = axes[:, 1] - axes[:, 0]
        pts = np.vstack([pts, axes[:, 0] + (pick + rng.uniform(size=pick.shape)) * step0])
    caging = pts[union.classify(pts).verdict == CAGING]
    lo, hi = axes[:, 0], axes[:, -1]
    extra = np.asarray(extra, dtype=float).reshape(-1, 3)
    extra = extra[((extra >= lo) & (extra <= hi)).all(axis=1)]
    every = np.vstack([caging, extra])
    if every.shape[0] == 0:
        return Coverage(checked=pts.shape[0] + extra.shape[0], caging=0, missed=0)
    step = axes[:, 1] - axes[:, 0]
    idx = np.clip(np.floor((every - lo) / step).astype(int), 0, g - 2)
    # Caging samples within one cell of the shape's own cell: the 4 x 4 x 4
    # samples around it (a dilation of the samples by one cell).
    near = ndimage.binary_dilation(inside, structure=np.ones((3, 3, 3), dtype=bool))
    seen = np.zeros(every.shape[0], dtype=bool)
    for corner in np.ndindex(2, 2, 2):
        c = idx + np.array(corner)
        seen |= near[c[:, 0], c[:, 1], c[:, 2]]
    return Coverage(checked=pts.shape[0] + extra.shape[0], caging=int(every.shape[0]), missed=int((~seen).sum()))
