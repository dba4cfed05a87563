"""The shape-space caging region ``H`` of a union on a grid (Sections 4.2, 4.3, 4.7).

``H`` is sampled on a regular grid of ``(sigma1, sigma2, sigma3)``, each sample
decided exactly by :meth:`.union.RobustUnion.classify` (vectorised over the
whole grid). From the samples: the volume, a triangulated boundary surface
(marching cubes) and the largest inscribed ball and cube. The ball's centre is
the most robust hand shape and its radius how far the shape may drift (in the
Euclidean norm of the three distances); the cube's half-width is how far each
inter-finger distance may drift independently of the others.

The inscribed ball and cube come from distance transforms of the samples and
are then checked: shapes on concentric spheres (cube shells) about the centre
are classified exactly and the radius is shrunk until every one is caging.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..errors import GraspError
from .h_search import Coverage, contact_seeds, grid_coverage, refine
from .union import CAGING, RobustUnion

__all__ = ["ShapeGrid", "InscribedBall", "sample_h", "default_bounds", "surface", "inscribed_ball"]


@dataclass
class ShapeGrid:
    """``H`` sampled on a grid.

    Attributes
    ----------
    axes : (3, g) float
        Sample values of ``sigma1``, ``sigma2``, ``sigma3``.
    verdict : (g, g, g) int8
        Per-sample verdict (see :mod:`.union`), indexed ``[i1, i2, i3]``.
    coverage : Coverage or None
        The check of the grid against independent caging shapes.
    seeds, explored : int
        Seed shapes tried and shapes classified while refining.
    """

    axes: np.ndarray
    verdict: np.ndarray
    coverage: Coverage | None = None
    seeds: int = 0
    explored: int = 0

    @property
    def steps(self) -> np.ndarray:
        """(3,) float: grid step of each axis."""
        return self.axes[:, 1] - self.axes[:, 0]

    @property
    def inside(self) -> np.ndarray:
        """(g, g, g) bool: the samples in ``H``."""
        return self.verdict == CAGING

    @property
    def volume(self) -> float:
        """Volume of ``H``: samples times cell volume."""
        return float(self.inside.sum()) * float(np.prod(self.steps))

    @property
    def touches_bounds(self) -> bool:
        """True if ``H`` reaches a face of the grid (the grid may cut it)."""
        h = self.inside
        faces = (h[0], h[-1], h[:, 0], h[:, -1], h[:, :, 0], h[:, :, -1])
        return bool(any(f.any() for f in faces))

    def shape_at(self, index: np.ndarray) -> np.ndarray:
        """(3,) float: the shape at integer grid index ``(i1, i2, i3)``."""
        i = np.asarray(index, dtype=int)
        return np.array([self.axes[0, i[0]], self.axes[1, i[1]], self.axes[2, i[2]]])


@dataclass
class InscribedBall:
    """A ball (or a cube) of shapes inside ``H``.

    Attributes
    ----------
    centre : (3,) float
    radius : float
        Euclidean radius (ball) or half-width (cube); 0 when ``H`` is empty.
    checked : int
        Shapes classified exactly to confirm it.
    """

    centre: np.ndarray
    radius: float
    checked: int


def default_bounds(union: RobustUnion) -> np.ndarray:
    """(3, 2) float: search range of each distance, up to twice the polygon's diameter."""
    diam = float(union.geom.polygon.scale)
    return np.tile([diam / 200.0, 2.0 * diam], (3, 1))


def _classify_grid(union: RobustUnion, axes: np.ndarray) -> ShapeGrid:
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    verdict = union.classify(grid).verdict.reshape(tuple(a.size for a in axes))
    return ShapeGrid(axes=np.asarray(axes), verdict=verdict)


def sample_h(
    union: RobustUnion,
    resolution: int = 64,
    bounds: np.ndarray | None = None,
    coarse: int = 24,
    seeds: np.ndarray | None = None,
    check: bool = True,
    rounds: int = 8,
    budget: int | None = None,
) -> ShapeGrid:
    """Classify every shape of a ``resolution**3`` grid.

    Parameters
    ----------
    union : RobustUnion
    resolution : int
        Samples per axis.
    bounds : (3, 2) float, optional
        Range of each distance. By default the grid spans every caging shape
        found within :func:`default_bounds` by a ``coarse**3`` grid, by the
        seeds (``seeds`` and :func:`.h_search.contact_seeds`) and by
        :func:`.h_search.refine` around all of these, grown by two fine
        steps and widened again wherever ``H`` reaches a face.
    coarse : int, optional
    seeds : (k, 3) float, optional
        Shapes to try as seeds (those the exact test calls caging are used).
    check : bool, optional
        Check the grid against independent caging shapes
        (:func:`.h_search.grid_coverage`) and store it in
        :attr:`ShapeGrid.coverage`.
    rounds : int, optional
        Most rounds of :func:`.h_search.refine` (0: no refinement).
    budget : int, optional
        Most shapes the refinement classifies; by default
        ``max(8192, resolution**3 // 2)``.

    Returns
    -------
    ShapeGrid
    """
    extra = np.zeros((0, 3)) if seeds is None else np.asarray(seeds, dtype=float).reshape(-1, 3)
    tried = extra.shape[0]
    if bounds is None:
        wide = default_bounds(union)
        first = _classify_grid(union, np.array([np.linspace(lo, hi, coarse) for lo, hi in wide]))
        candidates = np.vstack([extra, contact_seeds(union)])
        tried = candidates.shape[0]
        inside_wide = ((candidates >= wide[:, 0]) & (candidates <= wide[:, 1])).all(axis=1)
        candidates = candidates[inside_wide]
        caging_seeds = candidates[union.classify(candidates).verdict == CAGING]
        coarse_hits = np.array([first.shape_at(i) for i in np.argwhere(first.inside)]).reshape(-1, 3)
        budget = max(8192, int(resolution) ** 3 // 2) if budget is None else int(budget)
        known, explored = refine(union, np.vstack([caging_seeds, coarse_hits]), wide, rounds=rounds, budget=budget)
        grid = _grid_around(union, known, first, wide, int(resolution))
        if known.shape[0] == 0 and grid.inside.any():
            # Only the fine grid over the whole range saw H: refine from its samples and grid again.
            hits = np.array([grid.shape_at(i) for i in np.argwhere(grid.inside)])
            known, more = refine(union, hits, wide, rounds=rounds, budget=budget)
            explored += more
            grid = _grid_around(union, known, first, wide, int(resolution))
        extra = known
    else:
        b = np.asarray(bounds, dtype=float).reshape(3, 2)
        if not (np.isfinite(b).all() and (b[:, 0] < b[:, 1]).all()):
            raise GraspError(
                "bounds_inverted",
                f"grid bounds need finite lo < hi on every axis, got {b.tolist()}",
                {"field": "grid.bounds"},
            )
        grid = _classify_grid(union, np.array([np.linspace(lo, hi, int(resolution)) for lo, hi in b]))
        explored = 0
        if extra.shape[0]:
            extra = extra[union.classify(extra).verdict == CAGING]
    grid.seeds, grid.explored = tried, explored
    if check:
        grid.coverage = grid_coverage(union, grid.axes, grid.inside, extra)
    return grid


def _grid_around(
    union: RobustUnion, known: np.ndarray, first: ShapeGrid, wide: np.ndarray, resolution: int
) -> ShapeGrid:
    """Fine grid over the box of the known caging shapes (the whole range when there are none)."""
    if known.shape[0] == 0:
        return _grow_until_inside(union, wide, wide, resolution)
    lo, hi = known.min(axis=0), known.max(axis=0)
    # Two fine steps of margin, and two coarse steps when the coarse grid saw H.
    pad = np.maximum(2.0 * (hi - lo) / max(resolution - 1, 1), 1e-3 * (wide[:, 1] - wide[:, 0]))
    if first.inside.any():
        pad = np.maximum(pad, 2.0 * first.steps)
    b = np.column_stack([np.maximum(lo - pad, wide[:, 0]), np.minimum(hi + pad, wide[:, 1])])
    return _grow_until_inside(union, b, wide, resolution)


def _grow_until_inside(
    union: RobustUnion, bounds: np.ndarray, wide: np.ndarray, resolution: int, tries: int = 4
) -> ShapeGrid:
    """Fine grid over ``bounds``, widened (within ``wide``) on every face ``H`` touches."""
    b = np.asarray(bounds, dtype=float).copy()
    for _ in range(tries):
        grid = _classify_grid(union, np.array([np.linspace(lo, hi, resolution) for lo, hi in b]))
        h = grid.inside
        grown = False
        for k in range(3):
            pad = 0.25 * (b[k, 1] - b[k, 0])
            if np.take(h, 0, axis=k).any() and b[k, 0] > wide[k, 0]:
                b[k, 0], grown = max(b[k, 0] - pad, wide[k, 0]), True
            if np.take(h, -1, axis=k).any() and b[k, 1] < wide[k, 1]:
                b[k, 1], grown = min(b[k, 1] + pad, wide[k, 1]), True
        if not grown:
            break
    return grid


def surface(grid: ShapeGrid) -> tuple[np.ndarray, np.ndarray]:
    """Triangulated boundary of ``H`` (marching cubes on the samples).

    Returns
    -------
    vertices : (v, 3) float
        In shape coordinates ``(sigma1, sigma2, sigma3)``.
    faces : (f, 3) int
        Empty arrays when ``H`` has no sample.
    """
    from skimage import measure

    h = grid.inside
    if not h.any():
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    padded = np.pad(h.astype(np.float32), 1)
    verts, faces, _, _ = measure.marching_cubes(padded, level=0.5, spacing=tuple(grid.steps))
    verts = verts + grid.axes[:, 0] - grid.steps
    return verts, faces.astype(int)


def _shell(metric: str, n: int, rng: np.random.Generator) -> np.ndarray:
    """Unit directions for a sphere (``euclidean``) or cube surface (``chessboard``)."""
    d = rng.normal(size=(n, 3))
    if metric == "euclidean":
        return d / np.linalg.norm(d, axis=1, keepdims=True)
    return d / np.abs(d).max(axis=1, keepdims=True)


def inscribed_ball(
    union: RobustUnion, grid: ShapeGrid, metric: str = "euclidean", checks: int = 2000, seed: int = 0
) -> InscribedBall:
    """Largest ball (``euclidean``) or cube (``chessboard``) of shapes in ``H``.

    The distance transform of the samples gives the centre and a radius one
    grid step short of the sampled clearance (the boundary can lie up to a
    step nearer than the samples show). ``checks`` shapes, half on shells at
    1/4, 1/2, 3/4 and all of the radius and half spread through the volume,
    are then classified by the exact test; if any is not caging, the radius
    is bisected down (to a sixteenth of a grid step) to the largest that
    passes. This is a sampled confirmation, not a proof: ``H`` need not be
    convex, and a sliver of escape thinner than the samples can remain.

    Returns
    -------
    InscribedBall
    """
    h = grid.inside
    if not h.any():
        return InscribedBall(centre=np.full(3, np.nan), radius=0.0, checked=0)
    padded = np.pad(h, 1)
    steps = grid.steps
    if metric == "euclidean":
        dist = ndimage.distance_transform_edt(padded, sampling=steps)[1:-1, 1:-1, 1:-1]
    else:
        # Chessboard distance counts cells; a non-cubic cell is measured by its longest side.
        cells = ndimage.distance_transform_cdt(padded, metric="chessboard")[1:-1, 1:-1, 1:-1]
        dist = cells.astype(float) * float(steps.max())
    idx = np.unravel_index(int(np.argmax(dist)), dist.shape)
    centre = grid.shape_at(np.array(idx))
    radius = max(float(dist[idx]) - float(steps.max()), 0.0)
    rng = np.random.default_rng(seed)
    half = checks // 2
    dirs = _shell(metric, checks, rng)
    # Half on shells at 1/4 .. 1 of the radius, half spread through the volume.
    fractions = np.concatenate(
        [np.repeat([0.25, 0.5, 0.75, 1.0], int(np.ceil(half / 4)))[:half], rng.uniform(size=checks - half) ** (1 / 3)]
    )
    checked = 0

    def holds(r: float) -> bool:
        nonlocal checked
        pts = np.vstack([centre, centre + (r * fractions)[:, None] * dirs])
        checked += pts.shape[0]
        return bool((union.classify(pts).verdict == CAGING).all())

    if radius > 0 and not holds(radius):
        # Bisect between a radius that held (0: the centre is a caging sample) and one that failed.
        good, bad = 0.0, radius
        while bad - good > float(steps.min()) / 16:
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if holds(mid) else (good, mid)
        radius = good
    return InscribedBall(centre=centre, radius=radius, checked=checked)
